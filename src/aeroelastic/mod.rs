//! Static aeroelasticity per flight point (DESIGN.md §4, Flexible operator; paper Eqs. 3-5 with
//! the steady terms): the coupling of lattice and beam, the flexible operator that maps any
//! downwash and structural load to deformations and pressures, divergence detection, and the
//! control effectiveness of paper Eq. 17. It knows nothing about movables or optimisation.

pub mod aircraft;
pub mod coupling;
pub mod effectiveness;
pub mod operator;

pub use aircraft::{DivergencePressures, FlexibleAircraft};
pub use coupling::Coupling;
pub use effectiveness::{Effectiveness, control_effectiveness};
pub use operator::{FlexibleOperator, Response, divergence_q, pressure_per_displacement};

use crate::aero::AeroError;

/// Flight points above this fraction of the divergence pressure are refused: the flexible
/// operator `(K - q A)^-1` amplifies the rigid response by about `1 / (1 - q/q_D)`, 100 times
/// at 99 %, and the solve would magnify every rounding error as much.
pub const NEAR_DIVERGENCE: f64 = 0.99;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroelasticError {
    #[error(transparent)]
    Aero(#[from] AeroError),
    #[error(
        "the flight point is at or past divergence: q = {q_pa} Pa >= q_D = {q_divergence_pa:.1} Pa at Mach {mach}"
    )]
    Divergence {
        q_pa: f64,
        q_divergence_pa: f64,
        mach: f64,
    },
    #[error(
        "the flight point is within 1 % of divergence: q = {q_pa} Pa against q_D = {q_divergence_pa:.1} Pa at Mach {mach}, so the flexible response is amplified about 1/(1 - q/q_D) = {amplification:.0} times and its numbers cannot be trusted"
    )]
    NearDivergence {
        q_pa: f64,
        q_divergence_pa: f64,
        mach: f64,
        amplification: f64,
    },
    #[error("the structure's stiffness is not positive definite (is the beam clamped?)")]
    Structure,
    #[error("the eigenvalue solver for divergence did not converge")]
    Eigen,
    #[error("the model has no [structure]: the aircraft is rigid")]
    NoStructure,
}

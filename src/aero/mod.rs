//! Steady vortex-lattice aerodynamics (DESIGN.md §4, paper §2.1, Eqs. 1-3).
//!
//! This module owns the lattice (panels with l, j, k points), the horseshoe-vortex influence
//! matrix with Prandtl-Glauert compressibility and symmetric or antisymmetric images, its
//! factorisation (`Qjj = -(D diag(c/2))^-1`, applied, never formed), and the integration of
//! pressures to panel forces, resultants, coefficients and span loads. It knows nothing about the
//! structure or optimisation.
//!
//! Symbols: `w` normalwash (downwash) at the collocation points `j`, positive for flow from below;
//! `dcp` the pressure coefficient jump, positive for a force along the panel normal; `Gamma` the
//! horseshoe circulation, `Gamma = dcp U c / 2`; `D` the normalwash of unit circulations.

pub mod aic;
pub mod analysis;
pub mod condition;
pub mod dlm;
pub mod downwash_csv;
mod lane_math;
pub mod lattice;
pub mod loads;
pub mod steady;
pub mod vortex;

pub use crate::geometry::{Side, Vec3};

/// The parallel tasks of every faer factorisation and solve: a fixed number, not the thread
/// count, so that results are the same to the last bit on one thread or many (faer splits its
/// work, and so its rounding, by the tasks it is given; a pool with fewer threads runs the
/// same tasks in turn).
pub const FAER_TASKS: usize = 8;

/// [`FAER_TASKS`] as faer's parallelism.
pub fn faer_par() -> faer::Par {
    faer::Par::rayon(FAER_TASKS)
}
pub use analysis::{SteadyAnalysis, steady_analysis};
pub use lattice::{Lattice, LatticeModel, NotMirrored, Panel, Strip};
pub use steady::{Influence, SteadyVlm};

/// The end of a singular matrix's message: the panel pair that is the likely cause.
fn closest_pair(closest: &Option<(usize, usize, f64)>) -> String {
    match closest {
        Some((a, b, d)) => format!(
            ": panels {a} and {b} have collocation points {d:.3e} m apart; are two panels coincident?"
        ),
        None => ": are two panels coincident?".to_string(),
    }
}

/// The symmetry of a flow about the aircraft's plane `y = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    /// Mirror-image loads on both halves (pull-up, push-over, angle of attack).
    Symmetric,
    /// Opposite loads on the two halves (roll).
    Antisymmetric,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroError {
    #[error("Mach number {0} is outside the subsonic range 0 <= M < 1 of this VLM")]
    Mach(f64),
    #[error(
        "panel {receiver}'s collocation point lies in the plane of panel {sender} on the extension of its doublet line's end, where the doublet-lattice kernel's integral diverges; align or stagger the two surfaces' strips"
    )]
    OnDoubletEdge { receiver: usize, sender: usize },
    #[error(
        "the influence matrix is singular (a zero pivot at panel {index}, so its condition is infinite){}",
        closest_pair(closest)
    )]
    Singular {
        index: usize,
        /// The two panels with the closest collocation points and their distance [m].
        closest: Option<(usize, usize, f64)>,
    },
    #[error(
        "the influence matrix is near-singular (1-norm condition about {condition:.1e}, above {max:.0e}){}",
        closest_pair(closest),
        max = steady::MAX_CONDITION
    )]
    NearSingular {
        condition: f64,
        /// The two panels with the closest collocation points and their distance [m].
        closest: Option<(usize, usize, f64)>,
    },
}

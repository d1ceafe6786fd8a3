//! Manoeuvres and their linear trim (DESIGN.md §4, Trim; paper Table 5), and the limit-load
//! envelope of the clean aircraft. It knows nothing about B-splines.

pub mod downwash;
pub mod envelope;
pub mod manoeuvre;
pub mod setup;
pub mod solve;

pub use envelope::{EnvelopeStation, limit_loads, limit_loads_at};
pub use manoeuvre::Manoeuvre;
pub use setup::{ExtraOutputs, FlightPointSetup, Outputs, StationLoad, TrimSetup};
pub use solve::{TrimResult, roll_performance, trim, trim_with};

use crate::aero::AeroError;
use crate::aeroelastic::AeroelasticError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error(transparent)]
    Aeroelastic(#[from] AeroelasticError),
    #[error("the model has no flight point {}", .0 + 1)]
    NoFlightPoint(usize),
    #[error("flight point {} has zero speed (Mach 0): a trim needs a flight speed", .0 + 1)]
    ZeroSpeed(usize),
    #[error("the elevator and angle of attack cannot trim this aircraft (singular trim matrix)")]
    Untrimmable,
    #[error("a rolling manoeuvre needs a [[control]] named \"aileron\"")]
    NoAileron,
}

impl From<AeroError> for TrimError {
    fn from(e: AeroError) -> Self {
        Self::Aeroelastic(e.into())
    }
}

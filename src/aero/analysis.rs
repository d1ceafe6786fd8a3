//! The rigid steady analysis behind `downwash aero`: the aircraft at an angle of attack.
//!
//! Downwash sources here: angle of attack, `w = alpha N_z` (linearised `N . V / U`), and the
//! sections' twist, `w = theta` (a nose-up rotation of the panel about its spanwise axis, seen
//! by the free stream). `CL_alpha` is the lift slope from a unit `alpha` alone.

use super::lattice::Lattice;
use super::loads::{Coefficients, StripLoad, coefficients, resultants, span_loads};
use super::steady::SteadyVlm;
use super::{AeroError, Symmetry};
use crate::model::Aircraft;
use serde::Serialize;

/// What `downwash aero` reports.
#[derive(Debug, Clone, Serialize)]
pub struct SteadyAnalysis {
    pub mach: f64,
    pub alpha_deg: f64,
    #[serde(flatten)]
    pub coefficients: Coefficients,
    /// Lift slope per radian.
    #[serde(rename = "CL_alpha")]
    pub cl_alpha: f64,
    pub span_load: Vec<StripLoad>,
    /// Pressure coefficient per panel, in lattice order.
    pub dcp: Vec<f64>,
}

/// `dw / dalpha` per panel.
pub fn alpha_downwash(lattice: &Lattice) -> Vec<f64> {
    lattice.panels.iter().map(|p| p.normal.z).collect()
}

/// The twist (incidence) downwash per panel.
pub fn twist_downwash(lattice: &Lattice) -> Vec<f64> {
    lattice.panels.iter().map(|p| p.twist_rad).collect()
}

/// The lift slope of `lattice` in a factored solver.
pub fn lift_slope(aircraft: &Aircraft, lattice: &Lattice, vlm: &SteadyVlm) -> f64 {
    let dcp = vlm.dcp(&alpha_downwash(lattice));
    let r = resultants(
        lattice,
        &dcp,
        aircraft.reference.moment_point.into(),
        Symmetry::Symmetric,
    );
    coefficients(&r, &aircraft.reference).cl
}

/// Solves the aircraft at `alpha_deg` and Mach `mach` on `lattice`.
pub fn steady_analysis(
    aircraft: &Aircraft,
    lattice: &Lattice,
    mach: f64,
    alpha_deg: f64,
) -> Result<SteadyAnalysis, AeroError> {
    let vlm = SteadyVlm::new(lattice, mach, Symmetry::Symmetric)?;
    let alpha = alpha_deg.to_radians();
    let unit = alpha_downwash(lattice);
    let w: Vec<f64> = unit
        .iter()
        .zip(twist_downwash(lattice))
        .map(|(n, t)| alpha * n + t)
        .collect();
    let dcp = vlm.dcp(&w);
    let reference = &aircraft.reference;
    let r = resultants(
        lattice,
        &dcp,
        reference.moment_point.into(),
        Symmetry::Symmetric,
    );
    Ok(SteadyAnalysis {
        mach,
        alpha_deg,
        coefficients: coefficients(&r, reference),
        cl_alpha: lift_slope(aircraft, lattice, &vlm),
        span_load: span_loads(lattice, &dcp, reference),
        dcp,
    })
}

//! What `downwash aero --reduced-frequency` prints as JSON: the doublet-lattice pressures of
//! a complex downwash ([`crate::aero::dlm`]) with the complex CL and Cm they integrate to
//! ([`crate::aero::loads`]).

use crate::aero::{Lattice, Symmetry, Vec3, loads};
use crate::model::Aircraft;

/// The JSON of the pressures `dcp` at Mach `mach` and reduced frequency `k`, with the real and
/// imaginary parts' coefficients (which the text report shows).
pub fn oscillatory_json(
    aircraft: &Aircraft,
    lattice: &Lattice,
    mach: f64,
    k: f64,
    dcp: &[faer::c64],
) -> (serde_json::Value, loads::Coefficients, loads::Coefficients) {
    let frequency = 2.0 * k / aircraft.reference.chord;
    let moment_point = Vec3::from(aircraft.reference.moment_point);
    let part = |f: fn(&faer::c64) -> f64| {
        let values: Vec<f64> = dcp.iter().map(f).collect();
        loads::coefficients(
            &loads::resultants(lattice, &values, moment_point, Symmetry::Symmetric),
            &aircraft.reference,
        )
    };
    let (re, im) = (part(|c| c.re), part(|c| c.im));
    let value = serde_json::json!({
        "model": lattice.model,
        "n_panels": lattice.len(),
        "mach": mach,
        "reduced_frequency": k,
        "omega_over_u_per_m": frequency,
        "symmetry": "symmetric",
        "CL": {"re": re.cl, "im": im.cl},
        "Cm": {"re": re.cm, "im": im.cm},
        "dcp": dcp.iter().map(|c| serde_json::json!({"re": c.re, "im": c.im})).collect::<Vec<_>>(),
    });
    (value, re, im)
}

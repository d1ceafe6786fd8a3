//! `bench trim`: the reference aircraft's flight point 8 set up (the AIC with its LU, then the
//! rest of the flight point), one trim in each of two manoeuvres, and the limit-load envelope.

use super::{median, time_median};
use crate::model::reference_aircraft;
use crate::trim::{Manoeuvre, TrimSetup, trim};
use std::time::Instant;

/// The trims of one timed batch (a single trim is too short to time alone).
const TRIMS: usize = 1000;

/// `bench trim`'s medians [s], with the model's size.
#[derive(Debug, Clone)]
pub struct TrimTimings {
    /// Panels of the whole aircraft (twice the half model's).
    pub panels: usize,
    pub structural_dofs: usize,
    /// AIC assembly and LU, symmetric and antisymmetric.
    pub aero_s: f64,
    /// The flight point's set-up beyond the AIC.
    pub beyond_s: f64,
    pub pull_up_s: f64,
    pub roll_pull_s: f64,
    /// The limit-load envelope over every flight point and manoeuvre (at most 3 runs).
    pub envelope_s: f64,
}

/// Times `bench trim`'s stages, medians of `repeats`.
pub fn time_trim(repeats: usize) -> anyhow::Result<TrimTimings> {
    let aircraft = reference_aircraft()?;
    let setup = TrimSetup::new(&aircraft, "reference aircraft", false, false)?;
    let point_index = 7; // Table 2's Mach 0.78, q 12.8 kPa
    let aero_s = time_median(repeats, || setup.aerodynamics(point_index).map(|_| ()));
    let mut beyond = Vec::new();
    for _ in 0..repeats {
        let vlms = setup.aerodynamics(point_index)?;
        let start = Instant::now();
        std::hint::black_box(setup.flight_point_with(point_index, vlms)?);
        beyond.push(start.elapsed().as_secs_f64());
    }
    let point = setup.flight_point(point_index)?;
    let per_trim = |m: Manoeuvre| {
        let batch = || {
            for _ in 0..TRIMS {
                std::hint::black_box(trim(&setup, &point, m).map(|r| r.alpha_deg).ok());
            }
        };
        time_median(repeats, batch) / TRIMS as f64
    };
    let pull_up_s = per_trim(Manoeuvre::PullUp);
    let roll_pull_s = per_trim(Manoeuvre::RollAndPull);
    let envelope_s = time_median(repeats.min(3), || {
        crate::trim::limit_loads(&setup, |_, _| {}).map(|e| e.len())
    });
    Ok(TrimTimings {
        panels: 2 * setup.lattice().len(),
        structural_dofs: setup.structure().map_or(0, |s| s.n_dof),
        aero_s,
        beyond_s: median(beyond),
        pull_up_s,
        roll_pull_s,
        envelope_s,
    })
}

//! `bench gust`: the reference aircraft's flight point 8 factored for gusts (modes, DLM tables,
//! transfer functions), then the histories and peaks of the ten CS-25 gradients up and down.

use super::median;
use crate::gust::FlightPointGusts;
use crate::gust::cs25::DiscreteGust;
use crate::gust::envelope::DEFAULT_GRADIENTS_M;
use crate::gust::gaf::DEFAULT_REDUCED_FREQUENCIES;
use crate::gust::modal::Freedom;
use crate::model::reference_aircraft;
use std::time::Instant;

/// `bench gust`'s times [s], with the problem's size.
#[derive(Debug, Clone)]
pub struct GustTimings {
    pub mach: f64,
    pub coordinates: usize,
    pub reduced_frequencies: usize,
    pub frequency_bins: usize,
    /// Factoring the flight point, once.
    pub factor_s: f64,
    /// The gust gradients (each up and down).
    pub gradients: usize,
    /// Every gust's history and peaks, the median of the repeats.
    pub gusts_s: f64,
}

/// Times `bench gust`; the gusts' median over `repeats` (at least 1).
pub fn time_gust(repeats: usize) -> anyhow::Result<GustTimings> {
    let aircraft = reference_aircraft()?;
    let point = aircraft.flight_points[7].clone();
    let mass = aircraft
        .mass
        .clone()
        .expect("the reference aircraft has a mass");
    let flexible = crate::aeroelastic::FlexibleAircraft::new(&aircraft, false)?;
    let start = Instant::now();
    let gusts = FlightPointGusts::new(
        &flexible,
        &mass,
        aircraft.reference.chord,
        &point,
        Freedom::Flexible,
        &DEFAULT_REDUCED_FREQUENCIES,
    )?;
    let factor_s = start.elapsed().as_secs_f64();
    let designs = DEFAULT_GRADIENTS_M
        .iter()
        .map(|&h| DiscreteGust::at(&aircraft, &point, h, 1.0))
        .collect::<Result<Vec<_>, _>>()?;
    let mut cases = Vec::new();
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        for design in &designs {
            let up = gusts
                .transfer
                .history(design.gradient_m, design.design_tas_m_s);
            for sign in [1.0, -1.0] {
                for c in 0..up.channels.len() {
                    let e = up.extremes(c);
                    std::hint::black_box(if sign > 0.0 { e.max } else { -e.min });
                }
            }
        }
        cases.push(start.elapsed().as_secs_f64());
    }
    Ok(GustTimings {
        mach: point.mach,
        coordinates: gusts.modal.len(),
        reduced_frequencies: DEFAULT_REDUCED_FREQUENCIES.len(),
        frequency_bins: gusts.transfer.omega.len(),
        factor_s,
        gradients: designs.len(),
        gusts_s: median(cases),
    })
}

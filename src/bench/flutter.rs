//! `bench flutter`: the reference aircraft's symmetric p-k sweep at flight point 8, 40 speeds
//! from a quarter to twice its speed over the coordinates up to 40 Hz (issue 35 §4): the DLM
//! tables on the flutter grid (once), then the sweep with its crossings (median of the
//! repeats), and the Goland wing's clamped sweep beside it.

use super::median;
use crate::aeroelastic::FlexibleAircraft;
use crate::flutter::{FlutterModel, PkSettings, default_speeds};
use crate::gust::cs25;
use crate::gust::modal::{Freedom, MAX_MODE_FREQUENCY_HZ};
use crate::model::{Aircraft, reference_aircraft};
use std::time::Instant;

/// One model's row: the tables' time and size, the sweep's time.
#[derive(Debug, Clone)]
pub struct FlutterTiming {
    pub name: &'static str,
    pub coordinates: usize,
    pub reduced_frequencies: usize,
    pub tables_s: f64,
    pub sweep_s: f64,
}

fn time_model(
    name: &'static str,
    aircraft: &Aircraft,
    point: usize,
    freedom: Freedom,
    repeats: usize,
) -> anyhow::Result<FlutterTiming> {
    let flexible = FlexibleAircraft::new(aircraft, false)?;
    let point = &aircraft.flight_points[point];
    let speed = point.speed_m_s();
    let speeds = default_speeds(speed);
    let start = Instant::now();
    let model = FlutterModel::for_sweep(
        &flexible,
        aircraft.mass.as_ref(),
        aircraft.reference.chord,
        point.mach,
        freedom,
        MAX_MODE_FREQUENCY_HZ,
        &speeds,
    )?;
    let tables_s = start.elapsed().as_secs_f64();
    let density = cs25::density(point);
    let mut samples = Vec::new();
    for _ in 0..repeats {
        let start = Instant::now();
        std::hint::black_box(model.analyse(&speeds, density, PkSettings::default())?);
        samples.push(start.elapsed().as_secs_f64());
    }
    Ok(FlutterTiming {
        name,
        coordinates: model.modal.len(),
        reduced_frequencies: model.tables.reduced_frequencies.len(),
        tables_s,
        sweep_s: median(samples),
    })
}

/// The reference aircraft's row, then the Goland wing's; sweeps' medians of `repeats`.
pub fn time_flutter(repeats: usize) -> anyhow::Result<[FlutterTiming; 2]> {
    let reference = reference_aircraft()?;
    let goland = Aircraft::from_toml(
        include_str!("../../sweeps/aircraft/goland.toml"),
        "sweeps/aircraft/goland.toml",
    )?;
    Ok([
        time_model(
            "reference aircraft, fp 8, symmetric",
            &reference,
            7,
            Freedom::Flexible,
            repeats,
        )?,
        time_model(
            "Goland wing, clamped",
            &goland,
            0,
            Freedom::Clamped,
            repeats,
        )?,
    ])
}

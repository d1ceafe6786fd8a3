//! The tuned GLA law's aeroelastic stability (issue 35 §3): the flight point's p-k sweep,
//! open loop and with the law closed around the free aircraft ([`crate::flutter`]'s
//! [`ControlLoop::load_factor_law`]: its lag and its load-factor sensor in the state vector,
//! its stations' DLM forces on the coordinates), and the verdict against CS-25.629's 1.15 V_D.
//!
//! **The sweep.** The free aircraft's symmetric coordinates of the gust response (the same
//! modes the law was tuned on, to [`MAX_MODE_FREQUENCY_HZ`]), their DLM tables at the flight
//! point's Mach number on a grid that reaches the sweep's highest `k`, and the flight point's
//! density at every speed (matched in Mach only, as `downwash flutter` at a flight point):
//! [`default_speeds`], a quarter to twice the flight point's speed.
//!
//! **V_D.** A flight point flown at V_D (`design_speed = "dive"`) is its own; one flown at
//! V_C takes V_D = 1.25 V_C, the least CS-25.335(b) allows (V_C no more than 0.8 V_D), so
//! that the clearance, 1.15 V_D, is the least the rules could ask of it.
//!
//! **The verdict.** The law is clear when no root with the law in the loop, the law's own
//! included, turns undamped (flutter or divergence) at or below 1.15 V_D, and none is undamped
//! from the sweep's first speed.

use super::affine::AffineModel;
use super::gla::Stations;
use crate::flutter::{
    ControlLoop, Crossing, FlutterAnalysis, FlutterModel, FlutterModelError, PkSettings,
    default_speeds,
};
use crate::gust::controller::Law;
use crate::gust::cs25;
use crate::gust::modal::{Freedom, MAX_MODE_FREQUENCY_HZ};
use crate::model::DesignSpeed;
use crate::trim::{FlightPointSetup, TrimSetup};

/// V_D over V_C where a flight point is flown at V_C (module docs).
pub const DIVE_OVER_CRUISE: f64 = 1.25;

/// CS-25.629's margin on V_D.
pub const FLUTTER_MARGIN: f64 = 1.15;

/// The lowest instability of one sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instability {
    /// `"flutter"`, `"divergence"`, or `"undamped"` (a root undamped from the first speed).
    pub kind: &'static str,
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    /// The track, from 0: the structure's modes in order of frequency, then the law's root.
    pub mode: usize,
}

/// The law's stability at its flight point (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LawFlutter {
    pub open_loop: Option<Instability>,
    pub closed_loop: Option<Instability>,
    /// 1.15 V_D [m/s].
    pub clearance_m_s: f64,
    /// The sweep's last speed [m/s].
    pub highest_speed_m_s: f64,
    /// The structure's tracks: a closed-loop instability of a higher one is the law's own root.
    pub structural_modes: usize,
    /// Seconds for the tables, then for both sweeps.
    pub tables_s: f64,
    pub sweeps_s: f64,
}

impl LawFlutter {
    /// Whether the law in the loop is free of instability up to 1.15 V_D.
    pub fn clear(&self) -> bool {
        self.closed_loop
            .is_none_or(|i| i.velocity_m_s > self.clearance_m_s)
    }
}

/// The lowest of a sweep's flutter and divergence, or its first speed where a root is undamped
/// from there.
fn lowest(analysis: &FlutterAnalysis) -> Option<Instability> {
    let neutral = PkSettings::default().neutral_g;
    let sweep = &analysis.sweep;
    if let Some(mode) = sweep.undamped_at_first_speed(neutral) {
        return Some(Instability {
            kind: "undamped",
            velocity_m_s: sweep.speeds_m_s[0],
            frequency_hz: sweep.tracks[mode].roots[0].frequency_hz,
            mode,
        });
    }
    let of = |kind, c: Option<Crossing>| {
        c.map(|c| Instability {
            kind,
            velocity_m_s: c.velocity_m_s,
            frequency_hz: c.frequency_hz,
            mode: c.mode,
        })
    };
    [
        of("flutter", analysis.flutter),
        of("divergence", analysis.divergence),
    ]
    .into_iter()
    .flatten()
    .min_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s))
}

/// The flight point's V_D (module docs) [m/s].
pub fn dive_speed_m_s(point: &FlightPointSetup) -> f64 {
    match point.flight.design_speed {
        DesignSpeed::Dive => point.speed_m_s,
        DesignSpeed::Cruise => DIVE_OVER_CRUISE * point.speed_m_s,
    }
}

/// `law` (with its stations' spanwise `shape`) on the region `model`'s `stations` at `point`:
/// the open and closed loops' sweeps and the verdict (module docs).
pub fn law_flutter(
    setup: &TrimSetup,
    point: &FlightPointSetup,
    model: &AffineModel,
    stations: &Stations,
    (law, shape): (Law, &[f64]),
) -> Result<LawFlutter, FlutterModelError> {
    let speeds = default_speeds(point.speed_m_s);
    let clock = std::time::Instant::now();
    let flutter = FlutterModel::for_sweep(
        &setup.flexible,
        Some(&setup.mass),
        setup.aircraft.reference.chord,
        point.flight.mach,
        Freedom::Flexible,
        MAX_MODE_FREQUENCY_HZ,
        &speeds,
    )?;
    let tables_s = clock.elapsed().as_secs_f64();
    let clock = std::time::Instant::now();
    let density = cs25::density(&point.flight);
    let settings = PkSettings::default();
    let open = flutter.analyse(&speeds, density, settings)?;
    let controls = stations.controls(model, setup.flexible.lattice.len());
    let movables = flutter.movables(&controls);
    let control = ControlLoop::load_factor_law(law, shape, &flutter.modal.plunge, &movables);
    let closed = flutter.analyse_with(&speeds, density, settings, Some(&control))?;
    Ok(LawFlutter {
        open_loop: lowest(&open),
        closed_loop: lowest(&closed),
        clearance_m_s: FLUTTER_MARGIN * dive_speed_m_s(point),
        highest_speed_m_s: speeds.last().copied().unwrap_or(0.0),
        structural_modes: open.sweep.tracks.len(),
        tables_s,
        sweeps_s: clock.elapsed().as_secs_f64(),
    })
}

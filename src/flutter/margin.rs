//! CS-25.629's freedom from aeroelastic instability up to a margin over V_D (1.15 V_D: the
//! caller passes the factor, `optimise::gla_flutter::FLUTTER_MARGIN`): at each flight point
//! flown at V_D (`design_speed = "dive"`), the open-loop p-k sweeps of `downwash flutter` at
//! its Mach and density over its default speeds (a quarter to twice V_D), the free aircraft's
//! symmetric modes where `[mass]` gives a pitch inertia (else the clamped wing), and its
//! antisymmetric ones where it gives a roll inertia. The lowest of flutter and divergence is
//! the margin; a root already undamped at the sweep's first speed fails it. `downwash check`
//! prints them.

use super::{Crossing, FlutterAnalysis, FlutterModelError, PkSettings, default_speeds, sweep_at};
use crate::aero::NotMirrored;
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::cs25;
use crate::gust::modal::{Freedom, MAX_MODE_FREQUENCY_HZ};
use crate::model::{Aircraft, DesignSpeed};

/// What one sweep says of the margin.
#[derive(Debug, Clone)]
pub enum Verdict {
    /// Track `mode` (from 0) is undamped from the sweep's first speed, `speed_m_s`.
    UndampedAtFirstSpeed { mode: usize, speed_m_s: f64 },
    /// The lowest crossing, `"flutter"` or `"divergence"`, and whether it lies above the
    /// required speed.
    Lowest {
        name: &'static str,
        crossing: Crossing,
        clear: bool,
    },
    /// Neither flutter nor divergence up to the sweep's last speed [m/s].
    NoneUpTo { speed_m_s: f64 },
    /// Not computed: the point is at Mach 0, so V_D is 0.
    ZeroSpeed,
    /// Not computed: the sweep failed.
    Failed(FlutterModelError),
}

/// The margin of one flight point flown at V_D (counted from 0) and one freedom.
#[derive(Debug, Clone)]
pub struct DiveMargin {
    pub flight_point: usize,
    pub freedom: Freedom,
    pub v_d_m_s: f64,
    /// `factor` times V_D.
    pub required_m_s: f64,
    pub verdict: Verdict,
}

fn verdict(analysis: &FlutterAnalysis, required: f64) -> Verdict {
    let neutral = PkSettings::default().neutral_g;
    if let Some(mode) = analysis.sweep.undamped_at_first_speed(neutral) {
        return Verdict::UndampedAtFirstSpeed {
            mode,
            speed_m_s: analysis.sweep.speeds_m_s[0],
        };
    }
    let lowest = [
        ("flutter", analysis.flutter),
        ("divergence", analysis.divergence),
    ]
    .into_iter()
    .filter_map(|(name, c)| Some((name, c?)))
    .min_by(|a, b| a.1.velocity_m_s.total_cmp(&b.1.velocity_m_s));
    match lowest {
        Some((name, crossing)) => Verdict::Lowest {
            name,
            crossing,
            clear: crossing.velocity_m_s > required,
        },
        None => Verdict::NoneUpTo {
            speed_m_s: analysis.sweep.speeds_m_s.last().copied().unwrap_or(0.0),
        },
    }
}

/// The margins up to `factor` V_D of every flight point flown at V_D, point by point and
/// freedom by freedom; `None` for a rigid aircraft (no structure), empty where no point is
/// flown at V_D.
pub fn dive_margins(
    aircraft: &Aircraft,
    factor: f64,
) -> Result<Option<Vec<DiveMargin>>, NotMirrored> {
    let dives: Vec<usize> = (0..aircraft.flight_points.len())
        .filter(|&i| aircraft.flight_points[i].design_speed == DesignSpeed::Dive)
        .collect();
    if aircraft.structure.is_none() {
        return Ok(None);
    }
    if dives.is_empty() {
        return Ok(Some(Vec::new()));
    }
    let flexible = FlexibleAircraft::new(aircraft, false)?;
    let mass = aircraft.mass.as_ref();
    let mut freedoms = vec![if mass.is_some_and(|m| m.pitch_inertia.is_some()) {
        Freedom::Flexible
    } else {
        Freedom::Clamped
    }];
    if mass.is_some_and(|m| m.roll_inertia.is_some()) {
        freedoms.push(Freedom::Antisymmetric);
    }
    let mut margins = Vec::new();
    for i in dives {
        let point = &aircraft.flight_points[i];
        let v_d = point.speed_m_s();
        let required = factor * v_d;
        for &freedom in &freedoms {
            let verdict = if v_d <= 0.0 {
                Verdict::ZeroSpeed
            } else {
                let found = sweep_at(
                    &flexible,
                    mass,
                    aircraft.reference.chord,
                    point.mach,
                    cs25::density(point),
                    freedom,
                    MAX_MODE_FREQUENCY_HZ,
                    &default_speeds(v_d),
                );
                match found {
                    Ok((_, analysis)) => verdict(&analysis, required),
                    Err(e) => Verdict::Failed(e),
                }
            };
            margins.push(DiveMargin {
                flight_point: i,
                freedom,
                v_d_m_s: v_d,
                required_m_s: required,
                verdict,
            });
        }
    }
    Ok(Some(margins))
}

//! The cases of `downwash gust` at one flight point ([`super::FlightPointGusts`]): for every
//! CS-25 gradient, the up gust and the down gust with their histories over the 1 g trimmed
//! state ([`OneG`]), their peaks, and the critical gust. What `downwash gust` prints as JSON
//! ([`GustJson`]) and writes as CSV and figures (`crate::report::gust`).
//!
//! The down gust's increment is the up gust's negated (the response is linear), so each
//! gradient is computed once. A gust's peak is the extreme of its increment: the largest
//! magnitude, with its sign; `peak_rbm_nm` is the root bending moment at that instant, 1 g
//! included. The critical gust is the one with the largest `|peak_rbm_nm|` (the largest
//! `|peak_dn_z|` for a model without a structure). Histories are kept from the gust's arrival at
//! the foremost panel until [`SETTLE_S`] after it has left the tail.
//!
//! With a control schedule, the region's starboard strips' hinge moments are channels too
//! (issue 34, section 3: the whole unsteady pressure on each strip's movable panels,
//! [`super::response`]); each strip's peak is taken over the samples, of the whole pressure and
//! of the schedule's own (what `downwash gla` counts under `hinge_load = "control"`), and so are
//! the other peaks, as the GLA programs' rows take them.

use super::FlightPointGusts;
use super::cs25::DiscreteGust;
use super::response::{ControlColumns, DN_Z, History, PITCH_DEG, SECTIONS, Schedule, TIP_M};
use crate::aero::Lattice;
use crate::movables::hinge::{StripWeights, starboard_strip_weights};
use crate::movables::{
    BasisMatrix, MovableError, Region, SplineSurface, SurfacePanels, SurfaceSpec,
};
use crate::trim::TrimResult;
use serde::Serialize;

/// Seconds kept after the gust has left the aircraft.
pub const SETTLE_S: f64 = 4.0;

#[derive(Serialize)]
pub struct GustJson {
    pub model: String,
    pub flight_point: usize,
    pub mach: f64,
    pub velocity_m_s: f64,
    pub density_kg_m3: f64,
    pub freedom: &'static str,
    /// The coordinates' frequencies [Hz] (0 for rigid-body ones).
    pub frequencies_hz: Vec<f64>,
    pub reduced_frequencies: Vec<f64>,
    /// How peaks are taken: `"refined"` (a parabola through the samples around each extreme)
    /// or, with a schedule, `"samples"` (the largest sample, as the GLA programs' rows).
    pub peaks: &'static str,
    /// The control schedule applied, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub one_g: Option<OneG>,
    /// With a schedule, the mid-span of each starboard strip of its region [m].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub hinge_strips_y_m: Vec<f64>,
    pub gusts: Vec<GustCase>,
    pub critical: Critical,
}

#[derive(Serialize, Clone)]
pub struct OneG {
    pub rbm_nm: f64,
    pub tip_deflection_m: f64,
    /// The starboard stations' `Fz, Mx, My`, three per station.
    #[serde(skip)]
    pub sections: Vec<f64>,
}

#[derive(Serialize)]
pub struct GustCase {
    pub gradient_m: f64,
    pub sign: f64,
    /// U_ds, true airspeed [m/s] (what the aircraft meets) and equivalent airspeed.
    pub u_ds_m_s: f64,
    pub u_ds_eas_m_s: f64,
    pub peak_dn_z: f64,
    pub peak_pitch_deg: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rbm_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_tip_deflection_m: Option<f64>,
    pub time_s: Vec<f64>,
    pub dn_z: Vec<f64>,
    pub pitch_deg: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_deflection_m: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rbm_nm: Option<Vec<f64>>,
    /// With a schedule, per starboard strip of its region (`hinge_strips_y_m`), the peak
    /// `|M_j|` over the samples, increments over 1 g: from the whole unsteady pressure on the
    /// strip's movable panels, and from the schedule's own (the gust left out) [N m].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub peak_hinge_nm: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub peak_hinge_control_nm: Vec<f64>,
    #[serde(skip)]
    pub history: History,
    #[serde(skip)]
    pub written: usize,
}

#[derive(Serialize)]
pub struct Critical {
    pub gradient_m: f64,
    pub sign: f64,
    pub peak_dn_z: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rbm_nm: Option<f64>,
}

impl OneG {
    /// The 1 g trim's root bending moment, tip deflection and starboard section loads.
    pub fn of_trim(result: &TrimResult) -> Self {
        Self {
            rbm_nm: result.section_loads[0].mx,
            tip_deflection_m: result.tip_deflection_m,
            sections: result
                .section_loads
                .iter()
                .filter(|l| l.side == crate::geometry::Side::Right)
                .flat_map(|l| [l.fz, l.mx, l.my])
                .collect(),
        }
    }
}

/// The largest magnitude of `values` (as the GLA programs' rows take it).
fn largest_magnitude(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// A movable region's control inputs (one per control point: its downwash and rate term,
/// `n_panels x n_ctrl`), its control points `[n_u, n_v]`, and its starboard strips' hinge
/// weights at dynamic pressure `q_pa` ([`crate::movables::hinge`]), on lifting surface `surface`.
pub fn region_controls(
    lattice: &Lattice,
    surface: usize,
    region: Region,
    q_pa: f64,
) -> Result<(ControlColumns, [usize; 2], Vec<StripWeights>), MovableError> {
    let panels = SurfacePanels::new(lattice, surface);
    let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m)?;
    let basis = BasisMatrix::build(&spline, &panels)?;
    let columns = ControlColumns::of_points(&basis, &panels, lattice.len());
    let area: Vec<f64> = lattice.panels.iter().map(|p| p.area).collect();
    let mut strips = starboard_strip_weights(&basis, &panels, 1.0 - region.c_mov, &area);
    for strip in &mut strips {
        strip.weights.iter_mut().for_each(|(_, w)| *w *= q_pa);
    }
    Ok((columns, [spline.n_ctrl_u(), spline.n_ctrl_v()], strips))
}

/// Every gust of `designs`, up and down, at a flight point met at `speed_m_s`: with `schedule`
/// (the controls of `gusts`) applied as it is in both (it is not mirrored with the gust), and
/// `n_hinges` strips' hinge channels.
pub fn gust_cases(
    gusts: &FlightPointGusts,
    designs: &[DiscreteGust],
    speed_m_s: f64,
    schedule: Option<&Schedule>,
    n_hinges: usize,
    one_g: Option<&OneG>,
) -> Vec<GustCase> {
    let n_stations = gusts.transfer.n_stations;
    let hinge_channels: Vec<usize> = (0..n_hinges)
        .map(|j| gusts.transfer.hinge_channel(j))
        .collect();
    let mut cases = Vec::new();
    for design in designs {
        let up = gusts
            .transfer
            .history(design.gradient_m, design.design_tas_m_s);
        let written_s = (gusts.transfer.extent_m + 2.0 * design.gradient_m) / speed_m_s + SETTLE_S;
        for sign in [1.0, -1.0] {
            if let Some(schedule) = schedule {
                let mut history = gusts.transfer.history_with(
                    design.gradient_m,
                    sign * design.design_tas_m_s,
                    Some(schedule),
                );
                // The strips' hinge moments (issue 34, section 3): all of the pressure, and
                // the schedule's own (its history without the gust).
                let own = gusts.transfer.channels_with(
                    design.gradient_m,
                    0.0,
                    Some(schedule),
                    &hinge_channels,
                );
                let all: Vec<Vec<f64>> = history.channels.split_off(SECTIONS + 3 * n_stations);
                let mut gust_case = case(design, sign, history, written_s, one_g, true);
                gust_case.peak_hinge_nm = all.iter().map(|h| largest_magnitude(h)).collect();
                gust_case.peak_hinge_control_nm =
                    own.iter().map(|h| largest_magnitude(h)).collect();
                cases.push(gust_case);
                continue;
            }
            let history = History {
                time_s: up.time_s.clone(),
                channels: up
                    .channels
                    .iter()
                    .map(|c| c.iter().map(|v| sign * v).collect())
                    .collect(),
            };
            cases.push(case(design, sign, history, written_s, one_g, false));
        }
    }
    cases
}

/// The critical gust of `cases` (at least one): the largest `|peak_rbm_nm|`, or the largest
/// `|peak_dn_z|` without sections.
pub fn critical(cases: &[GustCase]) -> Critical {
    cases
        .iter()
        .max_by(|a, b| {
            let key = |c: &GustCase| c.peak_rbm_nm.map_or(c.peak_dn_z.abs(), f64::abs);
            key(a).total_cmp(&key(b))
        })
        .map(|c| Critical {
            gradient_m: c.gradient_m,
            sign: c.sign,
            peak_dn_z: c.peak_dn_z,
            peak_rbm_nm: c.peak_rbm_nm,
        })
        .expect("at least one gust")
}

/// The sample of `channel` of largest magnitude, with its sign (what a GLA program's rows see).
fn sampled(history: &History, channel: usize) -> f64 {
    history.channels[channel]
        .iter()
        .fold(0.0, |m: f64, &v| if v.abs() > m.abs() { v } else { m })
}

/// The refined extreme of `channel` of largest magnitude, with its sign.
fn largest(history: &History, channel: usize) -> f64 {
    let e = history.extremes(channel);
    if e.max.abs() >= e.min.abs() {
        e.max
    } else {
        e.min
    }
}

fn case(
    design: &DiscreteGust,
    sign: f64,
    history: History,
    written_s: f64,
    one_g: Option<&OneG>,
    samples: bool,
) -> GustCase {
    let largest = |history: &History, channel: usize| {
        if samples {
            sampled(history, channel)
        } else {
            largest(history, channel)
        }
    };
    let written = history
        .time_s
        .iter()
        .take_while(|&&t| t <= written_s)
        .count();
    let take = |c: usize| history.channels[c][..written].to_vec();
    let peak_dn_z = largest(&history, DN_Z);
    let peak_pitch_deg = largest(&history, PITCH_DEG);
    let rbm = SECTIONS + 1;
    let sections = one_g.filter(|_| history.channels.len() > rbm);
    // With a schedule, the GLA programs' peak: the largest |increment| over the samples, in
    // the gust's direction (an optimum's increments reach it with both signs).
    let peak_rbm_nm = sections.map(|g| {
        if samples {
            g.rbm_nm + sign * largest_magnitude(&history.channels[rbm])
        } else {
            g.rbm_nm + largest(&history, rbm)
        }
    });
    let peak_tip = sections.map(|g| g.tip_deflection_m + largest(&history, TIP_M));
    // Only the written part is kept (the window holds up to 2^15 samples per channel).
    let kept = History {
        time_s: history.time_s[..written].to_vec(),
        channels: (0..history.channels.len()).map(take).collect(),
    };
    GustCase {
        gradient_m: design.gradient_m,
        sign,
        u_ds_m_s: design.design_tas_m_s,
        u_ds_eas_m_s: design.design_eas_m_s,
        peak_dn_z,
        peak_pitch_deg,
        peak_rbm_nm,
        peak_tip_deflection_m: peak_tip,
        time_s: kept.time_s.clone(),
        dn_z: kept.channels[DN_Z].clone(),
        pitch_deg: kept.channels[PITCH_DEG].clone(),
        tip_deflection_m: sections.map(|g| {
            kept.channels[TIP_M]
                .iter()
                .map(|v| v + g.tip_deflection_m)
                .collect()
        }),
        rbm_nm: sections.map(|g| kept.channels[rbm].iter().map(|v| v + g.rbm_nm).collect()),
        history: kept,
        written,
        peak_hinge_nm: Vec::new(),
        peak_hinge_control_nm: Vec::new(),
    }
}

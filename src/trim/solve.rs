//! The linear trim (DESIGN.md §4, Trim): lift equals `n_z m g` and the pitching moment about the
//! CG is zero, with the pitch rate `q = (n_z - 1) g / U`; unknowns alpha and the elevator eta.
//! Rolling manoeuvres add the antisymmetric steady roll: rolling moment zero, with the aileron
//! xi unknown at a given roll rate, or the roll rate unknown at full aileron (p_max). Everything
//! is linear, so the trim is one 2 x 2 solve on precomputed unit responses.

use super::TrimError;
use super::manoeuvre::{Manoeuvre, Roll};
use super::setup::{
    ALPHA, ELEVATOR, ExtraOutputs, FlightPointSetup, INERTIA, Outputs, PITCH_RATE, StationLoad,
    TWIST, TrimSetup,
};
use crate::model::STANDARD_GRAVITY;
use serde::Serialize;

/// What is left of the trim equations after the solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residuals {
    /// `lift - n_z m g` [N].
    pub lift_n: f64,
    /// Pitching moment about the CG [N m].
    pub pitch_moment_nm: f64,
    /// Rolling moment [N m].
    pub roll_moment_nm: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TrimResult {
    pub manoeuvre: String,
    /// 1-based, in file order.
    pub flight_point: usize,
    pub mach: f64,
    pub q_pa: f64,
    pub speed_m_s: f64,
    pub n_z: f64,
    pub alpha_deg: f64,
    pub eta_deg: f64,
    pub xi_deg: f64,
    /// Roll rate, starboard wing down positive [deg/s].
    pub p_deg_s: f64,
    /// Pitch rate [deg/s].
    pub q_deg_s: f64,
    pub lift_n: f64,
    pub residuals: Residuals,
    pub tip_deflection_m: f64,
    pub tip_twist_deg: f64,
    pub section_loads: Vec<StationLoad>,
    /// Pressures of the symmetric part, and of the antisymmetric part (zero without roll).
    #[serde(skip)]
    pub dcp_symmetric: Vec<f64>,
    #[serde(skip)]
    pub dcp_antisymmetric: Vec<f64>,
    /// Structural displacements of the symmetric and the antisymmetric part (in the half model
    /// the starboard beam's; the port beam's are their sum with the antisymmetric part negated).
    #[serde(skip)]
    pub displacements_symmetric: Vec<f64>,
    #[serde(skip)]
    pub displacements_antisymmetric: Vec<f64>,
}

/// The steady roll rate at the aileron's full deflection [rad/s] and the aileron per unit roll
/// rate, from the unit antisymmetric responses: `L_xi xi + L_p p = 0`; `None` without a
/// reference aileron.
pub fn roll_performance(setup: &TrimSetup, point: &FlightPointSetup) -> Option<(f64, f64)> {
    let xi_max = setup.aileron()?.max_deflection_deg.to_radians();
    let [aileron, rate] = point.antisymmetric.as_ref()?;
    let xi_per_p = -rate.roll_moment_nm / aileron.roll_moment_nm;
    Some((xi_max / xi_per_p.abs(), xi_per_p))
}

pub fn trim(
    setup: &TrimSetup,
    point: &FlightPointSetup,
    manoeuvre: Manoeuvre,
) -> Result<TrimResult, TrimError> {
    trim_with(setup, point, manoeuvre, None)
}

/// The trim with an additional fixed downwash (a movable's). Its symmetric part joins the fixed
/// terms of the pitch trim. Its antisymmetric part rolls the aircraft: in a manoeuvre without a
/// prescribed roll the roll rate is solved from the rolling moment with the reference aileron at
/// zero; with a prescribed roll rate the reference aileron is solved as usual.
pub fn trim_with(
    setup: &TrimSetup,
    point: &FlightPointSetup,
    manoeuvre: Manoeuvre,
    extra: Option<&ExtraOutputs>,
) -> Result<TrimResult, TrimError> {
    let n_z = manoeuvre.load_factor();
    let g = STANDARD_GRAVITY;
    let weight = setup.mass.total * g;
    let q_rate = (n_z - 1.0) * g / point.speed_m_s;
    let s = &point.symmetric;
    // [Fz; My] of alpha and eta against the rest.
    let a = [
        [s[ALPHA].fz_n, s[ELEVATOR].fz_n],
        [s[ALPHA].pitch_moment_nm, s[ELEVATOR].pitch_moment_nm],
    ];
    let mut fixed_terms = vec![
        (q_rate, &s[PITCH_RATE]),
        (1.0, &s[TWIST]),
        (n_z, &s[INERTIA]),
    ];
    if let Some(extra) = extra {
        fixed_terms.push((1.0, &extra.symmetric));
    }
    let fixed = Outputs::combine(&fixed_terms);
    let b = [n_z * weight - fixed.fz_n, -fixed.pitch_moment_nm];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if det == 0.0 || !det.is_finite() {
        return Err(TrimError::Untrimmable);
    }
    let alpha = (b[0] * a[1][1] - a[0][1] * b[1]) / det;
    let eta = (a[0][0] * b[1] - a[1][0] * b[0]) / det;
    let symmetric = Outputs::combine(&[(alpha, &s[ALPHA]), (eta, &s[ELEVATOR]), (1.0, &fixed)]);

    let extra_antisymmetric = extra.and_then(|e| e.antisymmetric.as_ref());
    let (xi, p, antisymmetric) = match (manoeuvre.roll(), extra_antisymmetric) {
        (Roll::None, None) => (0.0, 0.0, None),
        (Roll::None, Some(movable)) => {
            let [_, rate] = point.antisymmetric.as_ref().ok_or(TrimError::NoAileron)?;
            let p = -movable.roll_moment_nm / rate.roll_moment_nm;
            (0.0, p, Some(Outputs::combine(&[(p, rate), (1.0, movable)])))
        }
        (roll, movable) => {
            let anti = point.antisymmetric.as_ref().ok_or(TrimError::NoAileron)?;
            let (p_max, _) = roll_performance(setup, point).ok_or(TrimError::NoAileron)?;
            let p = match roll {
                Roll::FullAileron => p_max,
                Roll::Rate(p) => p,
                Roll::None => unreachable!("handled above"),
            };
            let movable_moment = movable.map_or(0.0, |m| m.roll_moment_nm);
            let xi = -(anti[1].roll_moment_nm * p + movable_moment) / anti[0].roll_moment_nm;
            let mut terms = vec![(xi, &anti[0]), (p, &anti[1])];
            if let Some(m) = movable {
                terms.push((1.0, m));
            }
            (xi, p, Some(Outputs::combine(&terms)))
        }
    };
    let total = match &antisymmetric {
        Some(anti) => Outputs::combine(&[(1.0, &symmetric), (1.0, anti)]),
        None => symmetric.clone(),
    };
    Ok(TrimResult {
        manoeuvre: manoeuvre.id().to_string(),
        flight_point: point.index + 1,
        mach: point.flight.mach,
        q_pa: point.flight.q_pa,
        speed_m_s: point.speed_m_s,
        n_z,
        alpha_deg: alpha.to_degrees(),
        eta_deg: eta.to_degrees(),
        xi_deg: xi.to_degrees(),
        p_deg_s: p.to_degrees(),
        q_deg_s: q_rate.to_degrees(),
        lift_n: symmetric.fz_n,
        residuals: Residuals {
            lift_n: symmetric.fz_n - n_z * weight,
            pitch_moment_nm: total.pitch_moment_nm,
            roll_moment_nm: total.roll_moment_nm,
        },
        tip_deflection_m: total.tip_deflection_m,
        tip_twist_deg: total.tip_twist_rad.to_degrees(),
        section_loads: total.loads,
        dcp_symmetric: symmetric.dcp,
        displacements_symmetric: symmetric.displacements,
        displacements_antisymmetric: antisymmetric
            .as_ref()
            .map(|a| a.displacements.clone())
            .unwrap_or_default(),
        dcp_antisymmetric: antisymmetric.map(|a| a.dcp).unwrap_or_default(),
    })
}

//! The MLA problem of one candidate (region, weighting, flight point) as a screening problem
//! ([`crate::backend::screen::ScreenProblem`]): the same LP as [`super::problem::mla`], with
//! alpha and eta eliminated through the 2 x 2 trim and without epigraph variables, in f32.
//! Rows: each strip's hinge moment over `M_beta,max` (weighted by `w_hinge`), the RBM over
//! `|RBM_clean|` (weighted by `w_rbm`), then alpha, eta and every station's Fz, Mx, My as
//! interval rows; the budgets of Eq. 16 are the box. Rigid chordwise nets have one variable
//! per spanwise station, as in the exact LP.

use super::affine::{AffineModel, Component, FZ, PITCH};
use super::problem::{Chordwise, MlaData};
use crate::backend::DenseF32;
use crate::backend::screen::{RowKind, ScreenProblem};

/// The screening problem, or `None` when the trim matrix is singular.
pub fn mla(model: &AffineModel, data: &MlaData) -> Option<ScreenProblem> {
    let n_ctrl = model.n_ctrl();
    let n_u = model.spline.n_ctrl_u();
    let group = match data.chordwise {
        Chordwise::Free => 1,
        Chordwise::Rigid => n_u,
    };
    let n = n_ctrl / group;
    let s = &model.symmetric;
    let constant = model.constant(data.load_factor);
    // Trim elimination: [alpha; eta] = m^-1 (b - c) - m^-1 S_x x.
    let m = [[s[(FZ, 0)], s[(FZ, 1)]], [s[(PITCH, 0)], s[(PITCH, 1)]]];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let solve = |b0: f64, b1: f64| {
        (
            (b0 * m[1][1] - m[0][1] * b1) / det,
            (m[0][0] * b1 - m[1][0] * b0) / det,
        )
    };
    let (alpha0, eta0) = solve(
        data.load_factor * model.weight_n - constant[FZ],
        -constant[PITCH],
    );
    let column =
        |r: usize, v: usize| -> f64 { (v * group..(v + 1) * group).map(|c| s[(r, 2 + c)]).sum() };
    let sensitivities: Vec<(f64, f64)> = (0..n)
        .map(|v| solve(-column(FZ, v), -column(PITCH, v)))
        .collect();
    // A row of the eliminated model, scaled: (offset, coefficients).
    let row = |r: usize, scale: f64| -> (f64, Vec<f64>) {
        let offset = constant[r] + s[(r, 0)] * alpha0 + s[(r, 1)] * eta0;
        let g: Vec<f64> = (0..n)
            .map(|v| {
                scale
                    * (column(r, v)
                        + s[(r, 0)] * sensitivities[v].0
                        + s[(r, 1)] * sensitivities[v].1)
            })
            .collect();
        (offset * scale, g)
    };
    let bound = |v: usize, side: usize, pick: fn(f64, f64) -> f64, start: f64| {
        (v * group..(v + 1) * group).fold(start, |acc, c| pick(acc, data.budgets[c][side])) as f32
    };
    let mut rows: Vec<(f64, Vec<f64>, RowKind)> = Vec::new();
    for j in 0..model.strips.len() {
        let (d, g) = row(model.strip_row(j), 1.0 / data.hinge_max_nm);
        rows.push((d, g, RowKind::Objective { group: 0 }));
    }
    let (d, g) = row(model.rbm_row(), 1.0 / data.rbm_clean_nm);
    rows.push((d, g, RowKind::Objective { group: 1 }));
    let interval = |lo: f64, hi: f64| RowKind::Interval {
        lo: lo as f32,
        hi: hi as f32,
    };
    let (a, e) = (data.limits.alpha_rad, data.limits.elevator_rad);
    rows.push((
        alpha0,
        sensitivities.iter().map(|s| s.0).collect(),
        interval(-a, a),
    ));
    rows.push((
        eta0,
        sensitivities.iter().map(|s| s.1).collect(),
        interval(-e, e),
    ));
    for (k, station) in data.envelope.iter().enumerate() {
        for (component, bounds) in [
            (Component::Fz, &station.fz),
            (Component::Mx, &station.mx),
            (Component::My, &station.my),
        ] {
            let scale = 1.0 / bounds[0].value.abs().max(bounds[1].value.abs()).max(1.0);
            let (d, g) = row(model.station_row(k, component), scale);
            rows.push((
                d,
                g,
                interval(bounds[0].value * scale, bounds[1].value * scale),
            ));
        }
    }
    let lower: Vec<f64> = (0..n)
        .map(|v| f64::from(bound(v, 0, f64::max, f64::NEG_INFINITY)))
        .collect();
    let upper: Vec<f64> = (0..n)
        .map(|v| f64::from(bound(v, 1, f64::min, f64::INFINITY)))
        .collect();
    // An interval row that no net in the box can violate is dropped: over the box its value
    // ranges over d + sum of min/max of g_c x_c, in closed form.
    let reach = |d: f64, g: &[f64]| -> (f64, f64) {
        g.iter()
            .zip(lower.iter().zip(&upper))
            .fold((d, d), |(lo, hi), (g, (a, b))| {
                (lo + (g * a).min(g * b), hi + (g * a).max(g * b))
            })
    };
    rows.retain(|(d, g, kind)| match kind {
        RowKind::Interval { lo, hi } => {
            let (low, high) = reach(*d, g);
            !(low >= f64::from(*lo) && high <= f64::from(*hi))
        }
        RowKind::Objective { .. } => true,
    });
    let mut k = DenseF32::zeros(rows.len(), n);
    for (r, (_, g, _)) in rows.iter().enumerate() {
        for (v, value) in g.iter().enumerate() {
            k.column_mut(v)[r] = *value as f32;
        }
    }
    Some(ScreenProblem {
        k,
        offset: rows.iter().map(|(d, _, _)| *d as f32).collect(),
        kinds: rows.iter().map(|(_, _, kind)| *kind).collect(),
        lower: (0..n)
            .map(|v| bound(v, 0, f64::max, f64::NEG_INFINITY))
            .collect(),
        upper: (0..n)
            .map(|v| bound(v, 1, f64::min, f64::INFINITY))
            .collect(),
        constant_per_hinge_weight: data.hinge_roll_nm / data.hinge_max_nm,
    })
}

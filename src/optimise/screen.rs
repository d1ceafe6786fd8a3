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

/// A row of the screening problem before it is stored in f32: `(d, g, kind)`.
type Row = (f64, Vec<f64>, RowKind);

/// The affine model with alpha and eta eliminated through the trim at a load factor.
struct Eliminated<'a> {
    model: &'a AffineModel,
    /// Control points per screening variable (1 free, `n_u` rigid).
    group: usize,
    n: usize,
    constant: faer::Col<f64>,
    alpha0: f64,
    eta0: f64,
    /// `(d alpha / d x_v, d eta / d x_v)`.
    sensitivities: Vec<(f64, f64)>,
}

impl<'a> Eliminated<'a> {
    /// `[alpha; eta] = m^-1 (b - c) - m^-1 S_x x`; `None` when `m` is singular.
    fn new(model: &'a AffineModel, data: &MlaData) -> Option<Self> {
        let group = match data.chordwise {
            Chordwise::Free => 1,
            Chordwise::Rigid => model.spline.n_ctrl_u(),
        };
        let s = &model.symmetric;
        let constant = model.constant(data.load_factor);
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
        let mut out = Self {
            model,
            group,
            n: model.n_ctrl() / group,
            constant,
            alpha0,
            eta0,
            sensitivities: Vec::new(),
        };
        out.sensitivities = (0..out.n)
            .map(|v| solve(-out.column(FZ, v), -out.column(PITCH, v)))
            .collect();
        Some(out)
    }

    /// Output row `r`'s coefficient on screening variable `v` before elimination.
    fn column(&self, r: usize, v: usize) -> f64 {
        (v * self.group..(v + 1) * self.group)
            .map(|c| self.model.symmetric[(r, 2 + c)])
            .sum()
    }

    /// Output row `r` of the eliminated model, times `scale`: `(d, g)`.
    fn row(&self, r: usize, scale: f64) -> (f64, Vec<f64>) {
        let s = &self.model.symmetric;
        let offset = self.constant[r] + s[(r, 0)] * self.alpha0 + s[(r, 1)] * self.eta0;
        let g = (0..self.n)
            .map(|v| {
                scale
                    * (self.column(r, v)
                        + s[(r, 0)] * self.sensitivities[v].0
                        + s[(r, 1)] * self.sensitivities[v].1)
            })
            .collect();
        (offset * scale, g)
    }

    /// The box of variable `v`: the tightest budget of its control points.
    fn bounds(&self, v: usize, budgets: &[[f64; 2]]) -> [f64; 2] {
        (v * self.group..(v + 1) * self.group)
            .fold([f64::NEG_INFINITY, f64::INFINITY], |[lo, hi], c| {
                [lo.max(budgets[c][0]), hi.min(budgets[c][1])]
            })
    }
}

fn interval(lo: f64, hi: f64) -> RowKind {
    RowKind::Interval {
        lo: lo as f32,
        hi: hi as f32,
    }
}

/// The interval rows: alpha, eta, and Fz, Mx, My at every station (scaled to unit bounds).
fn interval_rows(e: &Eliminated, data: &MlaData) -> Vec<Row> {
    let (a, el) = (data.limits.alpha_rad, data.limits.elevator_rad);
    let mut rows: Vec<Row> = vec![
        (
            e.alpha0,
            e.sensitivities.iter().map(|s| s.0).collect(),
            interval(-a, a),
        ),
        (
            e.eta0,
            e.sensitivities.iter().map(|s| s.1).collect(),
            interval(-el, el),
        ),
    ];
    for (k, station) in data.envelope.iter().enumerate() {
        for (component, bounds) in [
            (Component::Fz, &station.fz),
            (Component::Mx, &station.mx),
            (Component::My, &station.my),
        ] {
            let scale = 1.0 / bounds[0].value.abs().max(bounds[1].value.abs()).max(1.0);
            let (d, g) = e.row(e.model.station_row(k, component), scale);
            rows.push((
                d,
                g,
                interval(bounds[0].value * scale, bounds[1].value * scale),
            ));
        }
    }
    rows
}

/// Whether some net in the box can take the row outside its interval: over the box its value
/// ranges over `d + sum of min / max of g_v x_v`, in closed form.
fn can_bind((d, g, kind): &Row, boxes: &[[f64; 2]]) -> bool {
    let RowKind::Interval { lo, hi } = kind else {
        return true;
    };
    let (low, high) = g
        .iter()
        .zip(boxes)
        .fold((*d, *d), |(low, high), (g, [a, b])| {
            (low + (g * a).min(g * b), high + (g * a).max(g * b))
        });
    !(low >= f64::from(*lo) && high <= f64::from(*hi))
}

/// The screening problem, or `None` when the trim matrix is singular. Interval rows that no
/// net in the box can violate are dropped.
pub fn mla(model: &AffineModel, data: &MlaData) -> Option<ScreenProblem> {
    let e = Eliminated::new(model, data)?;
    let mut rows: Vec<Row> = (0..model.strips.len())
        .map(|j| {
            let (d, g) = e.row(model.strip_row(j), 1.0 / data.hinge_max_nm);
            (d, g, RowKind::Objective { group: 0 })
        })
        .collect();
    let (d, g) = e.row(model.rbm_row(), 1.0 / data.rbm_clean_nm);
    rows.push((d, g, RowKind::Objective { group: 1 }));
    let boxes: Vec<[f64; 2]> = (0..e.n).map(|v| e.bounds(v, data.budgets)).collect();
    rows.extend(
        interval_rows(&e, data)
            .into_iter()
            .filter(|row| can_bind(row, &boxes)),
    );
    let mut k = DenseF32::zeros(rows.len(), e.n);
    for (r, (_, g, _)) in rows.iter().enumerate() {
        for (v, value) in g.iter().enumerate() {
            k.column_mut(v)[r] = *value as f32;
        }
    }
    Some(ScreenProblem {
        k,
        offset: rows.iter().map(|(d, _, _)| *d as f32).collect(),
        kinds: rows.iter().map(|(_, _, kind)| *kind).collect(),
        lower: boxes.iter().map(|b| b[0] as f32).collect(),
        upper: boxes.iter().map(|b| b[1] as f32).collect(),
        constant_per_hinge_weight: data.hinge_roll_nm / data.hinge_max_nm,
    })
}

//! The MLA problem of one candidate (region, weighting, flight point) as a screening problem
//! ([`crate::backend::screen::ScreenProblem`]): the same LP as [`super::problem::mla`], with
//! alpha and eta eliminated through the 2 x 2 trim and without epigraph variables, in f32.
//! Rows: each strip's hinge moment over `M_beta,max` (weighted by `w_hinge`), the RBM over
//! `|RBM_clean|` (weighted by `w_rbm`), then alpha, eta and every station's Fz, Mx, My as
//! interval rows; the budgets of Eq. 16 are the box. Rigid chordwise nets have one variable
//! per spanwise station, as in the exact LP.

use super::affine::{AffineModel, Component, FZ, PITCH, ROLL};
use super::problem::{Chordwise, HINGE_UNIT_NM, Limits, MLA_WINGS, MlaData};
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
    /// `[alpha; eta] = m^-1 (b - c) - m^-1 S_x x` at load factor `n_z`; `None` when `m` is
    /// singular.
    fn new(model: &'a AffineModel, n_z: f64, chordwise: Chordwise) -> Option<Self> {
        let group = match chordwise {
            Chordwise::Free => 1,
            Chordwise::Rigid => model.spline.n_ctrl_u(),
        };
        let s = &model.symmetric;
        let constant = model.constant(n_z);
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
        let (alpha0, eta0) = solve(n_z * model.weight_n - constant[FZ], -constant[PITCH]);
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

    /// Antisymmetric output row `r`'s coefficient on aileron variable `v`.
    fn anti_column(&self, r: usize, v: usize) -> f64 {
        (v * self.group..(v + 1) * self.group)
            .map(|c| self.model.antisymmetric[(r, 1 + c)])
            .sum()
    }

    /// The roll rate per unit of each aileron variable, from the rolling-moment balance.
    fn roll_rate(&self) -> Option<Vec<f64>> {
        let damping = self.model.antisymmetric[(ROLL, 0)];
        (damping != 0.0).then(|| {
            (0..self.n)
                .map(|v| -self.anti_column(ROLL, v) / damping)
                .collect()
        })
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
    let e = Eliminated::new(model, data.load_factor, data.chordwise)?;
    let mut rows: Vec<Row> = (0..model.strips.len())
        .map(|j| {
            let (d, g) = e.row(model.strip_row(j), MLA_WINGS / data.hinge_max_nm);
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

/// The HQ problem of a flaperon region as a screening problem: variables the flap part then
/// the aileron part (one per control point, or per spanwise station when rigid); objective
/// rows each strip's hinge moment on both wings in units of [`HINGE_UNIT_NM`] (weight group 0);
/// interval rows the roll rate (at least the requirement, the roll balance eliminated), alpha,
/// eta (1 g trim eliminated) and `flap +- aileron` within the flaperon limits; the box the
/// flap and aileron limits. Screen it with weights `[1, 0]`: the score is `M_beta,roll /
/// HINGE_UNIT_NM` plus the violation.
pub fn hq(
    model: &AffineModel,
    limits: &Limits,
    roll_rate_rad_s: f64,
    chordwise: Chordwise,
) -> Option<ScreenProblem> {
    let e = Eliminated::new(model, 1.0, chordwise)?;
    let dp = e.roll_rate()?;
    let n = e.n;
    let a = &model.antisymmetric;
    let mut rows: Vec<Row> = Vec::new();
    for j in 0..model.strips.len() {
        let r = model.strip_row(j);
        let (d, g_flap) = e.row(r, 1.0 / HINGE_UNIT_NM);
        let g_aileron: Vec<f64> = (0..n)
            .map(|v| (e.anti_column(r, v) + a[(r, 0)] * dp[v]) / HINGE_UNIT_NM)
            .collect();
        for parity in [1.0, -1.0] {
            let g = g_flap
                .iter()
                .copied()
                .chain(g_aileron.iter().map(|g| parity * g))
                .collect();
            rows.push((d, g, RowKind::Objective { group: 0 }));
        }
    }
    let zeros = vec![0.0; n];
    let p_row = zeros
        .iter()
        .copied()
        .chain(dp.iter().map(|g| g / roll_rate_rad_s))
        .collect();
    rows.push((0.0, p_row, interval(1.0, f64::INFINITY)));
    let (al, el) = (limits.alpha_rad, limits.elevator_rad);
    let attitude = |d: f64, g: Vec<f64>, limit: f64| -> Row {
        (
            d,
            g.into_iter().chain(zeros.iter().copied()).collect(),
            interval(-limit, limit),
        )
    };
    rows.push(attitude(
        e.alpha0,
        e.sensitivities.iter().map(|s| s.0).collect(),
        al,
    ));
    rows.push(attitude(
        e.eta0,
        e.sensitivities.iter().map(|s| s.1).collect(),
        el,
    ));
    let [lo, hi] = limits.movable.flaperon;
    for v in 0..n {
        for sign in [1.0, -1.0] {
            let mut g = vec![0.0; 2 * n];
            g[v] = 1.0;
            g[n + v] = sign;
            rows.push((0.0, g, interval(lo, hi)));
        }
    }
    let mut k = DenseF32::zeros(rows.len(), 2 * n);
    for (r, (_, g, _)) in rows.iter().enumerate() {
        for (v, value) in g.iter().enumerate() {
            k.column_mut(v)[r] = *value as f32;
        }
    }
    let (flap, aileron) = (limits.movable.flap, limits.movable.aileron);
    Some(ScreenProblem {
        k,
        offset: rows.iter().map(|(d, _, _)| *d as f32).collect(),
        kinds: rows.iter().map(|(_, _, kind)| *kind).collect(),
        lower: (0..2 * n)
            .map(|v| if v < n { flap[0] } else { aileron[0] } as f32)
            .collect(),
        upper: (0..2 * n)
            .map(|v| if v < n { flap[1] } else { aileron[1] } as f32)
            .collect(),
        constant_per_hinge_weight: 0.0,
    })
}

//! The screening problem: one candidate's LP in the saddle form a first-order method needs,
//! with no epigraph variables (DESIGN.md §4, Screening):
//!
//! minimise over `lower <= x <= upper` the sum over objective rows of `w_group |K_r x + d_r|`,
//! subject to `lo_r <= K_r x + d_r <= hi_r` on the interval rows.
//!
//! The objective rows come in two groups, hinge and RBM, whose weights are the candidate's
//! weighting, so all weightings of one candidate share `K`, `d` and the bounds: a batch of
//! weightings is a matrix of dual iterates against one `K`. Everything is f32, as both
//! backends compute it; scores are accumulated in f64.

use super::DenseF32;

/// The PDHG iterations of a screen. The screening accuracy is one figure, the one `downwash
/// bench backends` prints as `quality_within_1pct`: the share of its 20-region x 11-weighting
/// sample whose screened score is within 1 % of clarabel's optimum with a violation <= 1e-3.
/// With this budget it is 96.8 % on the CPU at every SIMD level (which ends a screen early once
/// it stalls, `backend::cpu::pdhg`); the GPU kernel, which runs the whole budget, reaches
/// 98.6 % of the same sample.
pub const ITERATIONS: usize = 1500;

/// The PDHG iterations of an HQ screen (one weighting, smaller problems): 500 bring 20 of 20
/// of the reference aircraft's HQ problems within 1 % of the exact optimum, as 1500 do
/// (`tests/backend_suite.rs`).
pub const HQ_ITERATIONS: usize = 500;

/// What a row of `K` is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowKind {
    /// `|K_r x + d_r|`, weighted by the weight of group 0 (hinge) or 1 (RBM).
    Objective { group: u8 },
    /// `lo <= K_r x + d_r <= hi`.
    Interval { lo: f32, hi: f32 },
}

/// One candidate's screening LP.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenProblem {
    /// Rows x variables, column-major.
    pub k: DenseF32,
    pub offset: Vec<f32>,
    pub kinds: Vec<RowKind>,
    pub lower: Vec<f32>,
    pub upper: Vec<f32>,
    /// Added to every score (the objective's constant part, weighted by group 0).
    pub constant_per_hinge_weight: f64,
}

/// A screened point and what it really achieves.
#[derive(Debug, Clone, PartialEq)]
pub struct Screened {
    pub x: Vec<f32>,
    /// The objective at `x`, constant included.
    pub objective: f64,
    /// The worst interval-row violation at `x`, relative to the row's bound magnitude.
    pub violation: f64,
    /// The backend's penalty of `x` for the rows it leaves, in objective units. PDHG: twice
    /// the estimated multipliers times the rows' excess (`backend::cpu::pdhg::DUAL_PENALTY`),
    /// computed in f32 on the scaled rows before the point is projected onto the box (so near
    /// 0, not exactly 0, where `x` is feasible only after rounding). The simplex: its exact
    /// penalty's weight times the excess past its perturbed bounds (`backend::cpu::simplex`;
    /// 0 where the point is feasible).
    pub penalty: f64,
    /// `objective + penalty + violation`: what a sweep ranks on. Never better than the point,
    /// and, by the Lagrangian bound, not below the problem's optimum where the dual estimate
    /// is good (`tests/backend_suite.rs` measures both).
    pub score: f64,
}

impl ScreenProblem {
    pub fn n_variables(&self) -> usize {
        self.k.columns
    }

    pub fn n_rows(&self) -> usize {
        self.k.rows
    }

    /// The number of leading objective rows.
    pub fn objective_rows(&self) -> usize {
        self.kinds
            .iter()
            .take_while(|k| matches!(k, RowKind::Objective { .. }))
            .count()
    }

    /// Whether every objective row comes before every interval row.
    pub fn has_objective_rows_first(&self) -> bool {
        self.kinds[self.objective_rows()..]
            .iter()
            .all(|k| matches!(k, RowKind::Interval { .. }))
    }

    /// The same problem with its objective rows moved before its interval rows, or `None`
    /// when they already are (scores do not depend on the order of rows).
    pub fn with_objective_rows_first(&self) -> Option<ScreenProblem> {
        if self.has_objective_rows_first() {
            return None;
        }
        let (objective, interval): (Vec<usize>, Vec<usize>) =
            (0..self.n_rows()).partition(|&r| matches!(self.kinds[r], RowKind::Objective { .. }));
        let order: Vec<usize> = objective.into_iter().chain(interval).collect();
        let mut k = DenseF32::zeros(self.n_rows(), self.n_variables());
        for c in 0..self.n_variables() {
            for (to, &from) in order.iter().enumerate() {
                k.column_mut(c)[to] = self.k.get(from, c);
            }
        }
        Some(ScreenProblem {
            k,
            offset: order.iter().map(|&r| self.offset[r]).collect(),
            kinds: order.iter().map(|&r| self.kinds[r]).collect(),
            lower: self.lower.clone(),
            upper: self.upper.clone(),
            constant_per_hinge_weight: self.constant_per_hinge_weight,
        })
    }

    /// `K x + d` in f64.
    pub fn outputs(&self, x: &[f32]) -> Vec<f64> {
        let mut out: Vec<f64> = self.offset.iter().map(|d| f64::from(*d)).collect();
        for (c, xc) in x.iter().enumerate() {
            let xc = f64::from(*xc);
            for (o, k) in out.iter_mut().zip(self.k.column(c)) {
                *o += f64::from(*k) * xc;
            }
        }
        out
    }

    /// The objective, violation and score of `x` (projected onto the box first), with the
    /// dual penalty the backend found for it.
    pub fn evaluate(&self, x: &[f32], weights: [f32; 2], penalty: f64) -> Screened {
        let x: Vec<f32> = x
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
            .collect();
        let outputs = self.outputs(&x);
        let mut objective = f64::from(weights[0]) * self.constant_per_hinge_weight;
        let mut violation = 0.0_f64;
        for (o, kind) in outputs.iter().zip(&self.kinds) {
            match *kind {
                RowKind::Objective { group } => {
                    objective += f64::from(weights[group as usize]) * o.abs()
                }
                RowKind::Interval { lo, hi } => {
                    let (lo, hi) = (f64::from(lo), f64::from(hi));
                    // A one-sided row (an infinite bound) is measured against its finite one.
                    let finite = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
                    let scale = finite(lo).max(finite(hi)).max(1e-30);
                    violation = violation.max((lo - o).max(o - hi).max(0.0) / scale);
                }
            }
        }
        Screened {
            x,
            objective,
            violation,
            penalty,
            score: objective + penalty + violation,
        }
    }
}

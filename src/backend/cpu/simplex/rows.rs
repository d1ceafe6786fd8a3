//! The screening problem's rows in f64 for the simplex: each row's output, its piecewise-linear
//! term (the objective's or the exact penalty's, with the kinks perturbed by
//! [`PERTURBATION`](super::PERTURBATION)) and the planes that can hold a vertex.

use super::{AT_KINK, PERTURBATION};
use crate::backend::screen::{RowKind, ScreenProblem};

/// How an active plane holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Plane {
    /// Coordinate `j` at its lower or upper bound, or free (a start plane, no kink).
    Lower(usize),
    Upper(usize),
    Free(usize),
    /// Row `r` at its `k`-th kink.
    Kink(usize, usize),
}

/// One row's piecewise-linear term: slope `base` below its first kink, rising by `jump[k]` at
/// kink `k` (kinks ascending; one for an objective row, up to two for an interval row).
#[derive(Debug, Clone, Copy)]
pub(super) struct Term {
    pub(super) kinks: [f64; 2],
    pub(super) jumps: [f64; 2],
    pub(super) count: usize,
    base: f64,
}

impl Term {
    pub(super) fn slope(&self, segment: usize) -> f64 {
        self.base + self.jumps[..segment].iter().sum::<f64>()
    }

    /// The segment `y` is in: the kinks it is above (at a kink counts as below it).
    pub(super) fn segment(&self, y: f64) -> usize {
        self.kinks[..self.count]
            .iter()
            .filter(|&&k| y > k + AT_KINK * (1.0 + k.abs()))
            .count()
    }

    pub(super) fn value(&self, y: f64) -> f64 {
        let mut value = self.base * (y - self.kinks[0]);
        for k in 0..self.count {
            value += self.jumps[k] * (y - self.kinks[k]).max(0.0);
        }
        value
    }
}

/// The problem in f64, interval rows divided by their bound magnitude.
pub(super) struct Rows {
    pub(super) n: usize,
    pub(super) m: usize,
    /// Row-major `K`, scaled, and each row's 1-norm.
    pub(super) k: Vec<f64>,
    pub(super) norm: Vec<f64>,
    pub(super) offset: Vec<f64>,
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    /// Objective group of each row, or `None` for an interval row.
    pub(super) group: Vec<Option<usize>>,
    /// Interval rows' scaled finite bounds, ascending, how many, and whether the first is a
    /// lower bound (a row bounded above only has its one kink as an upper bound).
    pub(super) bounds: Vec<([f64; 2], usize, bool)>,
}

impl Rows {
    pub(super) fn new(problem: &ScreenProblem) -> Self {
        let (m, n) = (problem.n_rows(), problem.n_variables());
        let mut k = vec![0.0; m * n];
        let mut offset = vec![0.0; m];
        let mut group = vec![None; m];
        let mut bounds = vec![([0.0; 2], 0, false); m];
        for (r, kind) in problem.kinds.iter().enumerate() {
            let scale = match *kind {
                RowKind::Objective { group: g } => {
                    group[r] = Some(g as usize);
                    1.0
                }
                RowKind::Interval { lo, hi } => {
                    let finite = |v: f32| {
                        if v.is_finite() {
                            f64::from(v).abs()
                        } else {
                            0.0
                        }
                    };
                    // A row bounded at 0 only is measured on its own coefficients instead.
                    let largest = (0..n)
                        .map(|j| f64::from(problem.k.get(r, j)).abs())
                        .fold(0.0, f64::max);
                    let scale = match finite(lo).max(finite(hi)) {
                        s if s > 0.0 => s,
                        _ if largest > 0.0 => largest,
                        _ => 1.0,
                    };
                    let mut count = 0;
                    for v in [lo, hi] {
                        if v.is_finite() {
                            bounds[r].0[count] = f64::from(v) / scale;
                            count += 1;
                        }
                    }
                    bounds[r].1 = count;
                    bounds[r].2 = lo.is_finite();
                    scale
                }
            };
            for j in 0..n {
                k[r * n + j] = f64::from(problem.k.get(r, j)) / scale;
            }
            offset[r] = f64::from(problem.offset[r]) / scale;
        }
        let norm = (0..m)
            .map(|r| k[r * n..(r + 1) * n].iter().map(|v| v.abs()).sum())
            .collect();
        Self {
            n,
            m,
            k,
            norm,
            offset,
            lower: problem.lower.iter().map(|v| f64::from(*v)).collect(),
            upper: problem.upper.iter().map(|v| f64::from(*v)).collect(),
            group,
            bounds,
        }
    }

    pub(super) fn row(&self, r: usize) -> &[f64] {
        &self.k[r * self.n..(r + 1) * self.n]
    }

    pub(super) fn output(&self, r: usize, x: &[f64]) -> f64 {
        self.offset[r] + dot(self.row(r), x)
    }

    pub(super) fn terms(&self, weights: [f32; 2], penalty: f64) -> Vec<Term> {
        (0..self.m)
            .map(|r| match self.group[r] {
                Some(g) => {
                    let w = f64::from(weights[g]);
                    let shift = if r % 2 == 0 { 1.0 } else { -1.0 } * perturbation(r, 0, 0.0);
                    Term {
                        kinks: [shift, 0.0],
                        jumps: [2.0 * w, 0.0],
                        count: 1,
                        base: -w,
                    }
                }
                None => {
                    let (mut kinks, count, from_below) = self.bounds[r];
                    // Each bound moves outwards, so that the problem only widens.
                    for (k, kink) in kinks[..count].iter_mut().enumerate() {
                        let outwards = if k == 0 && from_below { -1.0 } else { 1.0 };
                        *kink += outwards * perturbation(r, k, *kink);
                    }
                    Term {
                        kinks,
                        jumps: [penalty, penalty],
                        count,
                        base: if from_below { -penalty } else { 0.0 },
                    }
                }
            })
            .collect()
    }
}

/// How far kink `k` of row `r` (at `value`) is moved: [`PERTURBATION`] times `1 + |value|`,
/// times a factor in [1, 2) that differs from row to row (golden-ratio steps), so that no two
/// rows' kinks meet at one point by construction of the problem.
pub(super) fn perturbation(r: usize, k: usize, value: f64) -> f64 {
    let step = ((2 * r + k) as f64 * 0.618_033_988_749_895).fract();
    PERTURBATION * (1.0 + value.abs()) * (1.0 + step)
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

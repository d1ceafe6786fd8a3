//! CPU twin of the `pdhg` kernel: a fixed budget of primal-dual hybrid gradient iterations
//! (Chambolle and Pock, 2011) on the saddle form of a screening problem, as PDLP does on GPUs
//! (Applegate et al., 2021; cuPDLP, Lu and Yang, 2023):
//!
//! `min over the box of max over y of  y' K x - phi*(y)`, with `phi` the weighted absolute
//! values of the objective rows and the indicators of the interval rows. Each iteration is one
//! product with `K` and one with `K'`:
//!
//! - `x+ = clamp(x - tau K' y)`;
//! - `v = y + sigma K (2 x+ - x)`; objective rows: `y+ = clamp(v + sigma d, -w, w)`;
//!   interval rows: `y+ = v - sigma proj[lo - d, hi - d](v / sigma)`.
//!
//! Why this method: its work is nothing but products with `K` and `K'`, which batch over the
//! weightings of one candidate (they share `K`; only the clamp bounds `w` differ) and map onto
//! a GPU kernel as they are; an interior-point method would need a factorisation per iteration.
//! Diagonal preconditioning (Ruiz equilibration of `K`) and restarts to the running average
//! (when the average scores better) are what make a fixed budget of iterations enough. The
//! point returned is the best-scoring iterate seen, scored honestly by
//! [`ScreenProblem::evaluate`] on the unscaled problem: objective plus worst violation.

use crate::backend::screen::{RowKind, ScreenProblem, Screened};

/// Iterations between score checks and restart decisions.
const RESTART: usize = 64;

/// The preconditioned problem.
struct Scaled {
    rows: usize,
    columns: usize,
    /// Row-major `K~ = R K C`.
    by_row: Vec<f32>,
    row_scale: Vec<f32>,
    column_scale: Vec<f32>,
    lower: Vec<f32>,
    upper: Vec<f32>,
    offset: Vec<f32>,
    step: f32,
}

fn precondition(problem: &ScreenProblem) -> Scaled {
    let (rows, columns) = (problem.n_rows(), problem.n_variables());
    let mut row_scale = vec![1.0_f32; rows];
    let mut column_scale = vec![1.0_f32; columns];
    let entry = |r: usize, c: usize, rs: &[f32], cs: &[f32]| problem.k.get(r, c) * rs[r] * cs[c];
    for _ in 0..10 {
        let mut row_max = vec![0.0_f32; rows];
        let mut column_max = vec![0.0_f32; columns];
        for (c, column) in column_max.iter_mut().enumerate() {
            for (r, row) in row_max.iter_mut().enumerate() {
                let v = entry(r, c, &row_scale, &column_scale).abs();
                *row = row.max(v);
                *column = column.max(v);
            }
        }
        for (s, m) in row_scale.iter_mut().zip(&row_max) {
            if *m > 0.0 {
                *s /= m.sqrt();
            }
        }
        for (s, m) in column_scale.iter_mut().zip(&column_max) {
            if *m > 0.0 {
                *s /= m.sqrt();
            }
        }
    }
    let mut by_row = vec![0.0_f32; rows * columns];
    for r in 0..rows {
        for c in 0..columns {
            by_row[r * columns + c] = entry(r, c, &row_scale, &column_scale);
        }
    }
    let mut scaled = Scaled {
        rows,
        columns,
        lower: (0..columns)
            .map(|c| problem.lower[c] / column_scale[c])
            .collect(),
        upper: (0..columns)
            .map(|c| problem.upper[c] / column_scale[c])
            .collect(),
        offset: (0..rows)
            .map(|r| problem.offset[r] * row_scale[r])
            .collect(),
        by_row,
        row_scale,
        column_scale,
        step: 0.0,
    };
    scaled.step = 0.9 / scaled.norm();
    scaled
}

impl Scaled {
    fn times(&self, x: &[f32], out: &mut [f32]) {
        for (r, o) in out.iter_mut().enumerate() {
            let row = &self.by_row[r * self.columns..(r + 1) * self.columns];
            *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }

    fn times_transpose(&self, y: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (r, yr) in y.iter().enumerate() {
            let row = &self.by_row[r * self.columns..(r + 1) * self.columns];
            for (o, a) in out.iter_mut().zip(row) {
                *o += a * yr;
            }
        }
    }

    /// `||K~||_2` by power iteration on `K~' K~`.
    fn norm(&self) -> f32 {
        let mut x = vec![1.0_f32; self.columns];
        let mut kx = vec![0.0_f32; self.rows];
        let mut value = 1.0_f32;
        for _ in 0..40 {
            self.times(&x, &mut kx);
            self.times_transpose(&kx, &mut x);
            let norm = x.iter().map(|v| v * v).sum::<f32>().sqrt();
            if norm == 0.0 {
                return 1.0;
            }
            value = norm.sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
        }
        value.max(1e-12)
    }

    fn unscale(&self, x: &[f32]) -> Vec<f32> {
        x.iter()
            .zip(&self.column_scale)
            .map(|(v, s)| v * s)
            .collect()
    }
}

/// Screens one candidate for each weighting `[w_hinge, w_rbm]` with `iterations` PDHG steps.
pub fn pdhg(problem: &ScreenProblem, weights: &[[f32; 2]], iterations: usize) -> Vec<Screened> {
    let scaled = precondition(problem);
    weights
        .iter()
        .map(|w| solve(problem, &scaled, *w, iterations))
        .collect()
}

fn solve(
    problem: &ScreenProblem,
    scaled: &Scaled,
    weights: [f32; 2],
    iterations: usize,
) -> Screened {
    let (rows, columns) = (scaled.rows, scaled.columns);
    let (tau, sigma) = (scaled.step, scaled.step);
    let clamp_bound: Vec<f32> = (0..rows)
        .map(|r| match problem.kinds[r] {
            RowKind::Objective { group } => weights[group as usize] / scaled.row_scale[r],
            RowKind::Interval { .. } => 0.0,
        })
        .collect();
    let interval: Vec<(f32, f32)> = (0..rows)
        .map(|r| match problem.kinds[r] {
            RowKind::Interval { lo, hi } => {
                let s = scaled.row_scale[r];
                (lo * s - scaled.offset[r], hi * s - scaled.offset[r])
            }
            RowKind::Objective { .. } => (0.0, 0.0),
        })
        .collect();
    let mut x: Vec<f32> = (0..columns)
        .map(|c| 0.0_f32.clamp(scaled.lower[c], scaled.upper[c]))
        .collect();
    let mut y = vec![0.0_f32; rows];
    let (mut x_sum, mut y_sum) = (vec![0.0_f32; columns], vec![0.0_f32; rows]);
    let mut averaged = 0usize;
    let (mut kty, mut kx) = (vec![0.0_f32; columns], vec![0.0_f32; rows]);
    let mut x_bar = vec![0.0_f32; columns];
    let mut best = problem.evaluate(&scaled.unscale(&x), weights);
    for k in 1..=iterations {
        scaled.times_transpose(&y, &mut kty);
        for c in 0..columns {
            let next = (x[c] - tau * kty[c]).clamp(scaled.lower[c], scaled.upper[c]);
            x_bar[c] = 2.0 * next - x[c];
            x[c] = next;
        }
        scaled.times(&x_bar, &mut kx);
        for r in 0..rows {
            let v = y[r] + sigma * kx[r];
            y[r] = match problem.kinds[r] {
                RowKind::Objective { .. } => {
                    (v + sigma * scaled.offset[r]).clamp(-clamp_bound[r], clamp_bound[r])
                }
                RowKind::Interval { .. } => {
                    let (lo, hi) = interval[r];
                    v - sigma * (v / sigma).clamp(lo, hi)
                }
            };
        }
        x_sum.iter_mut().zip(&x).for_each(|(s, v)| *s += v);
        y_sum.iter_mut().zip(&y).for_each(|(s, v)| *s += v);
        averaged += 1;
        if k % RESTART == 0 || k == iterations {
            let n = averaged as f32;
            let x_avg: Vec<f32> = x_sum.iter().map(|s| s / n).collect();
            let current = problem.evaluate(&scaled.unscale(&x), weights);
            let average = problem.evaluate(&scaled.unscale(&x_avg), weights);
            if average.score < current.score {
                x = x_avg;
                y = y_sum.iter().map(|s| s / n).collect();
            }
            for candidate in [current, average] {
                if candidate.score < best.score {
                    best = candidate;
                }
            }
            x_sum.iter_mut().for_each(|s| *s = 0.0);
            y_sum.iter_mut().for_each(|s| *s = 0.0);
            averaged = 0;
        }
    }
    best
}

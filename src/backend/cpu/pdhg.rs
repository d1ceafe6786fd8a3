//! CPU twin of the `pdhg` kernel: a budget of primal-dual hybrid gradient iterations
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
//! point returned is the best-ranking iterate seen, scored honestly by
//! [`ScreenProblem::evaluate`] on the unscaled problem: objective plus worst violation plus
//! the dual penalty ([`DUAL_PENALTY`]).
//!
//! **Ranking.** At each restart check the best point so far, the iterate and the running
//! average are ranked under one dual estimate, the current `y`: objective, plus ten times the
//! worst relative violation, plus the dual penalty. The best point is re-ranked each time, so
//! that a point kept early, under a small dual estimate, cannot hold its place once the
//! multipliers are known. Without the dual penalty a row whose multiplier exceeds the
//! violation's weight lets a slightly infeasible point outrank the optimum (issue 19: the HQ
//! roll-rate row); `tests/backend_suite.rs` has the closed-form case.
//!
//! Unlike the kernel, which runs the whole budget (uniform trip counts across a workgroup),
//! the CPU twin ends a problem early once its lanes have stalled ([`Stall`]): per problem, so
//! its results do not depend on the thread count, and per lane where the lanes are problems,
//! so that they do not depend on the problems pooled beside them.
//!
//! **One iteration, two layouts, every SIMD level.** The lanes of a [`Pool`] are either the
//! weightings of one problem (this module: `K` shared, broadcast into every lane) or up to 16
//! problems of one weighting ([`super::pooled`]: `K` interleaved, one entry per lane). Both run
//! the one driver below, whose vector bodies are [`super::simd`]'s, at the [`SimdLevel`] the
//! backend was given. Iterates are compared at each restart check by their rank computed in
//! f32 on the scaled rows (three more products per check); the point kept is scored in f64 on
//! the unscaled problem at the end, with the penalty of its last check.

use super::simd::{
    self, DualInterval, DualObjective, Entry, LANES, Lane, LaneKernel, PerLane, Primal, RankRows,
    SimdLevel, Store,
};
use crate::backend::scaling::{Scaled, precondition};
use crate::backend::screen::{RowKind, ScreenProblem, Screened};
use pulp::Simd;

/// How iterates are compared: the objective, plus the worst relative violation counted ten
/// times, plus the dual penalty (below), so that of two iterates of about the same score the
/// nearly feasible one is kept (the score reported counts the violation once).
pub const RANK_VIOLATION: f32 = 10.0;

/// The dual penalty of a point: this times the sum over interval rows of the dual estimate's
/// `|y_r|` times the row's excess. With the exact multipliers `y*` and any factor >= 1,
/// `objective(x) + sum |y*_r| excess_r(x) >= objective(x) + y*' g(x) >= optimum` for every `x`
/// in the box (the Lagrangian bound), so a point's score cannot fall below the optimum by
/// leaving a constraint whose multiplier is large: the roll-rate row of an HQ screen, whose
/// multiplier is the whole hinge moment per unit roll rate, is the case that needs it (its
/// score had been `J*(1 - v) + v`, below `J*` once `J* > 1`). Twice the estimate leaves room
/// for the estimate's error.
pub const DUAL_PENALTY: f32 = 2.0;

/// Iterations between score checks and restart decisions.
pub(super) const RESTART: usize = 64;

/// A screen ends early once every lane's best rank has improved by less than this (relative)
/// at [`STALLED_CHECKS`] restart checks in a row. Measured on `downwash bench backends
/// --regions 200` (20-region sample against clarabel), on an AVX-512 machine: the fixed 1500
/// iterations gave 98.6 % of the sample within 1 % at 1.1e4 candidates/s; stopping after 6
/// stalled checks, 96.8 % at 1.6e4/s; after 4, 95.9 %; after 2, 92.3 % (the best rank often
/// rests for a few checks before a restart moves it on, so the count matters far more than the
/// tolerance). On a 2-core AVX2 EPYC, 5 checks kept the 96.8 % of 6 and screened 7-9 % more
/// candidates per second on one thread (`--regions 400`, two runs each side by side).
const STALL: f64 = 1e-5;
const STALL_FLOOR: f64 = 1e-2;
const STALLED_CHECKS: usize = 5;

/// Screens one candidate for each weighting `[w_hinge, w_rbm]` with `iterations` PDHG steps at
/// `level`. The weightings share `K`, so they run as the lanes of one iteration: the products
/// become `K X` and `K' Y` with one weighting per column.
pub fn pdhg(
    level: SimdLevel,
    problem: &ScreenProblem,
    weights: &[[f32; 2]],
    iterations: usize,
) -> Vec<Screened> {
    // The iteration takes the objective rows first (as the problems are built).
    let reordered = problem.with_objective_rows_first();
    let problem = reordered.as_ref().unwrap_or(problem);
    let scaled = precondition(problem);
    weights
        .chunks(LANES)
        .flat_map(|chunk| {
            let best = Pool::weightings(problem, &scaled, chunk).iterate(level, iterations);
            chunk
                .iter()
                .enumerate()
                .map(|(l, w)| {
                    let x = scaled.unscale(&lane_of(&best.x, l));
                    problem.evaluate(&x, *w, f64::from(best.penalty[l]))
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Lane `l` of every element.
pub(super) fn lane_of(values: &[Lane], l: usize) -> Vec<f32> {
    values.iter().map(|v| v[l]).collect()
}

/// `K` of a pool, row-major.
pub(super) enum Matrix<'a> {
    /// One matrix for every lane (the weightings of one problem).
    Shared(&'a [f32]),
    /// Entry `(r, c)` holds every lane's own entry `(r, c)` (a pool of problems).
    PerLane(Vec<Lane>),
}

/// Preconditioned screening problems lane by lane: what one PDHG iteration reads. Rows are
/// `objective_rows` objective rows, then interval rows.
pub(super) struct Pool<'a> {
    pub rows: usize,
    pub columns: usize,
    pub objective_rows: usize,
    /// Lanes that carry a problem and weighting (the rest idle at 0).
    pub used: usize,
    pub matrix: Matrix<'a>,
    pub tau: Lane,
    pub sigma: Lane,
    /// The scaled box, per column.
    pub lower: Vec<Lane>,
    pub upper: Vec<Lane>,
    /// The scaled offsets `d`, per row.
    pub offset: Vec<Lane>,
    /// Objective rows: the dual bound, which is also the weight of `|row|` in the objective on
    /// the scaled rows (0 on interval rows).
    pub bound: Vec<Lane>,
    /// Interval rows: `[lo - d, hi - d]` on the scaled rows (0 on objective rows).
    pub lo: Vec<Lane>,
    pub hi: Vec<Lane>,
    /// Interval rows: what turns a scaled row's excess into the relative violation of
    /// [`ScreenProblem::evaluate`].
    pub violation_weight: Vec<Lane>,
    /// The objective's constant part, weighted.
    pub constant: Lane,
    /// Whether each lane stops improving on its own stall (lanes that are separate problems).
    pub freeze: bool,
}

/// One row's values for the lanes, from the problem's row kind: `(bound, lo, hi, violation
/// weight)` on the scaled row, with `weight` the lane's `[w_hinge, w_rbm]`.
pub(super) fn row_data(kind: RowKind, row_scale: f32, offset: f32, weight: [f32; 2]) -> [f32; 4] {
    match kind {
        RowKind::Objective { group } => [weight[group as usize] / row_scale, 0.0, 0.0, 0.0],
        RowKind::Interval { lo, hi } => {
            // A one-sided row (an infinite bound) is measured against its finite one.
            let finite = |v: f32| if v.is_finite() { v.abs() } else { 0.0 };
            let magnitude = finite(lo).max(finite(hi)).max(1e-30);
            [
                0.0,
                lo * row_scale - offset,
                hi * row_scale - offset,
                1.0 / (row_scale * magnitude),
            ]
        }
    }
}

impl<'a> Pool<'a> {
    /// Every lane idle: zero data, unit steps.
    pub(super) fn idle(
        rows: usize,
        columns: usize,
        objective_rows: usize,
        matrix: Matrix<'a>,
    ) -> Self {
        let zero = [0.0; LANES];
        Self {
            rows,
            columns,
            objective_rows,
            used: 0,
            matrix,
            tau: [1.0; LANES],
            sigma: [1.0; LANES],
            lower: vec![zero; columns],
            upper: vec![zero; columns],
            offset: vec![zero; rows],
            bound: vec![zero; rows],
            lo: vec![zero; rows],
            hi: vec![zero; rows],
            violation_weight: vec![zero; rows],
            constant: zero,
            freeze: false,
        }
    }

    /// One problem (objective rows first) for up to 16 weightings.
    fn weightings(problem: &ScreenProblem, scaled: &'a Scaled, weights: &[[f32; 2]]) -> Self {
        debug_assert!(weights.len() <= LANES && problem.has_objective_rows_first());
        let (rows, columns) = (scaled.rows, scaled.columns);
        let mut pool = Self::idle(
            rows,
            columns,
            problem.objective_rows(),
            Matrix::Shared(&scaled.by_row),
        );
        pool.used = weights.len();
        for (l, w) in weights.iter().enumerate() {
            pool.tau[l] = scaled.step;
            pool.sigma[l] = scaled.step;
            pool.constant[l] = (f64::from(w[0]) * problem.constant_per_hinge_weight) as f32;
            for c in 0..columns {
                pool.lower[c][l] = scaled.lower[c];
                pool.upper[c][l] = scaled.upper[c];
            }
            for r in 0..rows {
                let d = scaled.offset[r];
                let [bound, lo, hi, weight] =
                    row_data(problem.kinds[r], scaled.row_scale[r], d, *w);
                pool.offset[r][l] = d;
                pool.bound[r][l] = bound;
                pool.lo[r][l] = lo;
                pool.hi[r][l] = hi;
                pool.violation_weight[r][l] = weight;
            }
        }
        pool
    }

    /// The best point (scaled, per column, lane by lane) of `iterations` PDHG steps at `level`.
    pub(super) fn iterate(&self, level: SimdLevel, iterations: usize) -> Best {
        level.run(Iterate {
            pool: self,
            iterations,
        })
    }
}

struct Iterate<'a> {
    pool: &'a Pool<'a>,
    iterations: usize,
}

impl LaneKernel for Iterate<'_> {
    type Output = Best;

    #[inline(always)]
    fn run<S: Simd, const R: usize, const B: usize>(self, simd: S) -> Best {
        match &self.pool.matrix {
            Matrix::Shared(k) => drive::<S, R, B, f32>(simd, self.pool, k, self.iterations),
            Matrix::PerLane(k) => {
                let k = simd::per_lane::<S, R>(simd, k);
                drive::<S, R, B, PerLane<S, R>>(simd, self.pool, k, self.iterations)
            }
        }
    }
}

/// The vectors of one screen, lane by lane.
struct Iterates {
    x: Vec<Lane>,
    x_bar: Vec<Lane>,
    y: Vec<Lane>,
    x_sum: Vec<Lane>,
    y_sum: Vec<Lane>,
    kx: Vec<Lane>,
    averaged: usize,
    best: Best,
}

/// Each lane's best point, its rank and its dual penalty, all under the dual estimate of the
/// last check the lane took part in.
pub(super) struct Best {
    pub x: Vec<Lane>,
    pub rank: Lane,
    pub penalty: Lane,
}

/// Every lane's rank and penalty at `x` under the dual estimate `y` (the rows `K x` go
/// through `kx`).
#[inline(always)]
fn ranks<S: Simd, const R: usize, const B: usize, E: Entry<S, R>>(
    simd: S,
    k: &[E],
    rank_rows: &RankRows<'_, S, R>,
    x: &[Lane],
    y: &[Lane],
    kx: &mut [Lane],
) -> [Lane; 2] {
    let (rows, columns) = (kx.len(), x.len());
    let mut store = Store(simd::wide_mut(simd, kx));
    simd::forward::<S, R, B, E, _>(simd, k, columns, simd::wide(simd, x), 0..rows, &mut store);
    let ranked = simd::rank(simd, rank_rows, simd::wide(simd, kx), simd::wide(simd, y));
    let mut out = [[0.0; LANES]; 2];
    simd::wide_mut(simd, &mut out).copy_from_slice(&ranked);
    out
}

#[inline(always)]
fn drive<S: Simd, const R: usize, const B: usize, E: Entry<S, R>>(
    simd: S,
    pool: &Pool<'_>,
    k: &[E],
    iterations: usize,
) -> Best {
    let (rows, columns) = (pool.rows, pool.columns);
    let zero = [0.0_f32; LANES];
    let start: Vec<Lane> = (0..columns)
        .map(|c| std::array::from_fn(|l| 0.0_f32.max(pool.lower[c][l]).min(pool.upper[c][l])))
        .collect();
    let inverse_sigma: Lane = pool.sigma.map(|s| 1.0 / s);
    let rank_rows = RankRows::<S, R> {
        objective_rows: pool.objective_rows,
        offset: simd::wide(simd, &pool.offset),
        bound: simd::wide(simd, &pool.bound),
        lo: simd::wide(simd, &pool.lo),
        hi: simd::wide(simd, &pool.hi),
        violation_weight: simd::wide(simd, &pool.violation_weight),
        constant: simd::lane::<S, R>(simd, &pool.constant),
        violation_factor: RANK_VIOLATION,
        dual_factor: DUAL_PENALTY,
    };
    let tau = simd::lane::<S, R>(simd, &pool.tau);
    let sigma = simd::lane::<S, R>(simd, &pool.sigma);
    let inverse_sigma = simd::lane::<S, R>(simd, &inverse_sigma);
    let m = pool.objective_rows;
    let mut kx = vec![zero; rows];
    let y = vec![zero; rows];
    let [rank, penalty] = ranks::<S, R, B, E>(simd, k, &rank_rows, &start, &y, &mut kx);
    let mut it = Iterates {
        x: start.clone(),
        x_bar: start.clone(),
        y,
        x_sum: vec![zero; columns],
        y_sum: vec![zero; rows],
        kx,
        averaged: 0,
        best: Best {
            x: start,
            rank,
            penalty,
        },
    };
    let mut stall = Stall::new(pool.used, pool.freeze);
    for step in 1..=iterations {
        let mut primal = Primal::<S, R> {
            tau,
            lower: simd::wide(simd, &pool.lower),
            upper: simd::wide(simd, &pool.upper),
            x: simd::wide_mut(simd, &mut it.x),
            x_bar: simd::wide_mut(simd, &mut it.x_bar),
            sum: simd::wide_mut(simd, &mut it.x_sum),
        };
        simd::transpose::<S, R, B, E, _>(simd, k, columns, simd::wide(simd, &it.y), &mut primal);
        let x_bar = simd::wide(simd, &it.x_bar);
        let (y, y_sum) = (
            simd::wide_mut(simd, &mut it.y),
            simd::wide_mut(simd, &mut it.y_sum),
        );
        let mut objective = DualObjective::<S, R> {
            sigma,
            offset: simd::wide(simd, &pool.offset),
            bound: simd::wide(simd, &pool.bound),
            y,
            sum: y_sum,
        };
        simd::forward::<S, R, B, E, _>(simd, k, columns, x_bar, 0..m, &mut objective);
        let mut interval = DualInterval::<S, R> {
            sigma,
            inverse_sigma,
            lo: simd::wide(simd, &pool.lo),
            hi: simd::wide(simd, &pool.hi),
            y: objective.y,
            sum: objective.sum,
        };
        simd::forward::<S, R, B, E, _>(simd, k, columns, x_bar, m..rows, &mut interval);
        it.averaged += 1;
        if step % RESTART == 0 || step == iterations {
            // The best point, the iterate and the running average, ranked under one dual
            // estimate: the current iterate's.
            let n = it.averaged as f32;
            let x_avg: Vec<Lane> = it.x_sum.iter().map(|s| s.map(|v| v / n)).collect();
            let best = ranks::<S, R, B, E>(simd, k, &rank_rows, &it.best.x, &it.y, &mut it.kx);
            let current = ranks::<S, R, B, E>(simd, k, &rank_rows, &it.x, &it.y, &mut it.kx);
            let average = ranks::<S, R, B, E>(simd, k, &rank_rows, &x_avg, &it.y, &mut it.kx);
            it.check(&stall.frozen, &x_avg, [best, current, average]);
            if stall.ended(&it.best.rank) {
                break;
            }
        }
    }
    it.best
}

impl Iterates {
    /// Every lane not yet frozen: keep the best of the best point so far, the iterate and the
    /// running average, each `[rank, penalty]`. Every lane: restart from the average when it
    /// ranks better than the iterate. Clears the sums.
    fn check(&mut self, frozen: &[bool], x_avg: &[Lane], [best, current, average]: [[Lane; 2]; 3]) {
        let n = self.averaged as f32;
        for (l, &frozen) in frozen.iter().enumerate() {
            if !frozen {
                self.best.rank[l] = best[0][l];
                self.best.penalty[l] = best[1][l];
                for (candidate, ranked) in [(self.x.as_slice(), current), (x_avg, average)] {
                    if ranked[0][l] < self.best.rank[l] {
                        self.best.rank[l] = ranked[0][l];
                        self.best.penalty[l] = ranked[1][l];
                        self.best
                            .x
                            .iter_mut()
                            .zip(candidate)
                            .for_each(|(b, v)| b[l] = v[l]);
                    }
                }
            }
            if average[0][l] < current[0][l] {
                self.x.iter_mut().zip(x_avg).for_each(|(x, v)| x[l] = v[l]);
                self.y
                    .iter_mut()
                    .zip(&self.y_sum)
                    .for_each(|(y, s)| y[l] = s[l] / n);
            }
        }
        let zero = [0.0; LANES];
        self.x_sum
            .iter_mut()
            .chain(self.y_sum.iter_mut())
            .for_each(|s| *s = zero);
        self.averaged = 0;
    }
}

/// The early end of a screen. A lane stalls when its best rank has improved by no more than
/// [`STALL`] (relative) at [`STALLED_CHECKS`] restart checks in a row; the screen ends once
/// every lane has stalled.
///
/// With `freeze` (a pool of problems), a lane that stalls is frozen: its best point and
/// penalty are kept as they are, so that what a problem returns depends on it alone, never on
/// the problems pooled beside it. Without (the weightings of one problem), every lane improves
/// until the last one stalls: on `downwash bench backends`' sample the weightings, frozen each
/// on its own, came within 1 % of clarabel at 86 % against 97 % (`tests/backend_suite.rs`),
/// and one problem's weightings are the same in every shard of a sweep.
struct Stall {
    freeze: bool,
    previous: Vec<f32>,
    checks: Vec<usize>,
    frozen: Vec<bool>,
}

impl Stall {
    fn new(used: usize, freeze: bool) -> Self {
        Self {
            freeze,
            previous: vec![f32::INFINITY; used],
            checks: vec![0; used],
            frozen: vec![false; used],
        }
    }

    /// Records the best ranks of a check; true once every lane has stalled.
    fn ended(&mut self, ranks: &Lane) -> bool {
        let lanes = self
            .frozen
            .iter_mut()
            .zip(self.checks.iter_mut())
            .zip(self.previous.iter_mut().zip(ranks));
        for ((frozen, checks), (previous, &rank)) in lanes {
            if *frozen {
                continue;
            }
            let (p, n) = (f64::from(*previous), f64::from(rank));
            let stalled = p - n <= STALL * (n.abs() + STALL_FLOOR);
            *checks = if stalled { *checks + 1 } else { 0 };
            *previous = rank;
            *frozen = self.freeze && *checks >= STALLED_CHECKS;
        }
        self.checks.iter().all(|&c| c >= STALLED_CHECKS)
    }
}

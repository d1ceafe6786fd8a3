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
//! point returned is the best-scoring iterate seen, scored honestly by
//! [`ScreenProblem::evaluate`] on the unscaled problem: objective plus worst violation.
//!
//! Unlike the kernel, which runs the whole budget (uniform trip counts across a workgroup),
//! the CPU twin ends a problem early when no lane's best score has moved for
//! [`STALLED_CHECKS`] restart checks: per problem, so its results do not depend on the
//! thread count.

use crate::backend::scaling::{Scaled, precondition};
use crate::backend::screen::{RowKind, ScreenProblem, Screened};

// `f32::clamp` asserts its bounds, which keeps the lane loops from vectorising: the loops
// below use `max(lo).min(hi)`, the same for ordered bounds.

/// How iterates are compared: the score with the violation counted ten times, so that of two
/// iterates of about the same score the nearly feasible one is kept (the score reported is
/// still the objective plus the violation once).
pub(super) fn rank(point: &Screened) -> f64 {
    point.objective + RANK_VIOLATION * point.violation
}

pub(super) const RANK_VIOLATION: f64 = 10.0;

/// Iterations between score checks and restart decisions.
pub(super) const RESTART: usize = 64;

/// A screen ends early once every lane's best rank has improved by less than this (relative)
/// at [`STALLED_CHECKS`] restart checks in a row. Measured on `downwash bench backends
/// --regions 200` (20-region sample against clarabel): the fixed 1500 iterations gave 98.6 %
/// of the sample within 1 % at 1.1e4 candidates/s; stopping after 6 stalled checks, 96.8 % at
/// 1.6e4/s; after 4, 95.9 %; after 2, 92.3 % (the best rank often rests for a few checks
/// before a restart moves it on, so the count matters far more than the tolerance).
const STALL: f64 = 1e-5;
const STALL_FLOOR: f64 = 1e-2;
const STALLED_CHECKS: usize = 6;

/// Weightings iterated together: one f32 lane each, 16 to an AVX-512 register.
const LANES: usize = 16;
type Lane = [f32; LANES];

/// Screens one candidate for each weighting `[w_hinge, w_rbm]` with `iterations` PDHG steps.
/// The weightings share `K`, so they run as the lanes of one iteration: the products become
/// `K X` and `K' Y` with one weighting per column.
pub fn pdhg(problem: &ScreenProblem, weights: &[[f32; 2]], iterations: usize) -> Vec<Screened> {
    screen_with(problem, weights, iterations, false)
}

/// [`pdhg`] on the portable loops only (what a CPU without AVX-512 runs); for tests.
pub fn pdhg_portable(
    problem: &ScreenProblem,
    weights: &[[f32; 2]],
    iterations: usize,
) -> Vec<Screened> {
    screen_with(problem, weights, iterations, true)
}

fn screen_with(
    problem: &ScreenProblem,
    weights: &[[f32; 2]],
    iterations: usize,
    portable: bool,
) -> Vec<Screened> {
    // The iteration takes the objective rows first (as the problems are built).
    let reordered = problem.with_objective_rows_first();
    let problem = reordered.as_ref().unwrap_or(problem);
    let scaled = precondition(problem);
    weights
        .chunks(LANES)
        .flat_map(|chunk| {
            if portable {
                iterate(problem, &scaled, chunk, iterations, &Products::portable())
            } else {
                solve(problem, &scaled, chunk, iterations)
            }
        })
        .collect()
}

fn lane_of(values: &[Lane], lane: usize) -> Vec<f32> {
    values.iter().map(|v| v[lane]).collect()
}

/// `(x, x_bar, K'y, tau, lower, upper, x_sum)`.
type PrimalStep = fn(&mut [Lane], &mut [Lane], &[Lane], f32, &[f32], &[f32], &mut [Lane]);
/// `(y, K x_bar, sigma, d, w, y_sum)`.
type ObjectiveStep = fn(&mut [Lane], &[Lane], f32, &[f32], &[Lane], &mut [Lane]);
/// `(y, K x_bar, sigma, [lo - d, hi - d], y_sum)`.
type IntervalStep = fn(&mut [Lane], &[Lane], f32, &[(f32, f32)], &mut [Lane]);

/// `K' Y` and `K X` over lanes, `K` row-major, and the elementwise steps of an iteration.
struct Products {
    transpose: fn(&[f32], usize, &[Lane], &mut [Lane]),
    forward: fn(&[f32], usize, &[Lane], &mut [Lane]),
    /// `x+ = clamp(x - tau K'y)`, `x_bar = 2 x+ - x`, `x_sum += x+`.
    primal: PrimalStep,
    /// Objective rows: `y+ = clamp(y + sigma (K x_bar + d), -w, w)`, `y_sum += y+`.
    dual_objective: ObjectiveStep,
    /// Interval rows: `v = y + sigma K x_bar`, `y+ = v - sigma clamp(v / sigma, lo - d, hi - d)`,
    /// `y_sum += y+`.
    dual_interval: IntervalStep,
}

impl Products {
    fn for_this_cpu() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Self {
                transpose: |k, n, y, out| {
                    // SAFETY: the CPU has AVX-512F, checked just above.
                    unsafe { avx512::transpose(k, n, y, out) }
                },
                forward: |k, n, x, out| {
                    // SAFETY: as above.
                    unsafe { avx512::forward(k, n, x, out) }
                },
                primal: |x, x_bar, kty, tau, lower, upper, sum| {
                    // SAFETY: as above.
                    unsafe { avx512::primal(x, x_bar, kty, tau, lower, upper, sum) }
                },
                dual_objective: |y, kx, sigma, offset, bound, sum| {
                    // SAFETY: as above.
                    unsafe { avx512::dual_objective(y, kx, sigma, offset, bound, sum) }
                },
                dual_interval: |y, kx, sigma, interval, sum| {
                    // SAFETY: as above.
                    unsafe { avx512::dual_interval(y, kx, sigma, interval, sum) }
                },
            };
        }
        Self::portable()
    }

    fn portable() -> Self {
        Self {
            transpose: portable_transpose,
            forward: portable_forward,
            primal: portable_primal,
            dual_objective: portable_dual_objective,
            dual_interval: portable_dual_interval,
        }
    }
}

fn portable_primal(
    x: &mut [Lane],
    x_bar: &mut [Lane],
    kty: &[Lane],
    tau: f32,
    lower: &[f32],
    upper: &[f32],
    sum: &mut [Lane],
) {
    for c in 0..x.len() {
        for l in 0..LANES {
            let next = (-tau)
                .mul_add(kty[c][l], x[c][l])
                .max(lower[c])
                .min(upper[c]);
            x_bar[c][l] = 2.0 * next - x[c][l];
            x[c][l] = next;
            sum[c][l] += next;
        }
    }
}

fn portable_dual_objective(
    y: &mut [Lane],
    kx: &[Lane],
    sigma: f32,
    offset: &[f32],
    bound: &[Lane],
    sum: &mut [Lane],
) {
    for r in 0..y.len() {
        for l in 0..LANES {
            let v = y[r][l] + sigma * (kx[r][l] + offset[r]);
            y[r][l] = v.max(-bound[r][l]).min(bound[r][l]);
            sum[r][l] += y[r][l];
        }
    }
}

fn portable_dual_interval(
    y: &mut [Lane],
    kx: &[Lane],
    sigma: f32,
    interval: &[(f32, f32)],
    sum: &mut [Lane],
) {
    for r in 0..y.len() {
        let (lo, hi) = interval[r];
        for l in 0..LANES {
            let v = y[r][l] + sigma * kx[r][l];
            y[r][l] = v - sigma * (v / sigma).max(lo).min(hi);
            sum[r][l] += y[r][l];
        }
    }
}

fn portable_transpose(k: &[f32], columns: usize, y: &[Lane], out: &mut [Lane]) {
    out.iter_mut().for_each(|v| *v = [0.0; LANES]);
    for (r, yr) in y.iter().enumerate() {
        for (o, &a) in out.iter_mut().zip(&k[r * columns..(r + 1) * columns]) {
            for l in 0..LANES {
                o[l] = a.mul_add(yr[l], o[l]);
            }
        }
    }
}

fn portable_forward(k: &[f32], columns: usize, x: &[Lane], out: &mut [Lane]) {
    for (r, o) in out.iter_mut().enumerate() {
        let mut acc = [0.0_f32; LANES];
        for (&a, xc) in k[r * columns..(r + 1) * columns].iter().zip(x) {
            for l in 0..LANES {
                acc[l] = a.mul_add(xc[l], acc[l]);
            }
        }
        *o = acc;
    }
}

/// The products with one 16-lane register per row or column: left to itself, LLVM vectorises
/// these loops across rows with scatters instead.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{LANES, Lane};
    use std::arch::x86_64::{
        __m512, _mm512_add_ps, _mm512_fmadd_ps, _mm512_fnmadd_ps, _mm512_loadu_ps, _mm512_max_ps,
        _mm512_min_ps, _mm512_mul_ps, _mm512_set1_ps, _mm512_setzero_ps, _mm512_storeu_ps,
        _mm512_sub_ps,
    };

    #[inline(always)]
    unsafe fn load(v: &Lane) -> __m512 {
        // SAFETY: `v` is 16 f32s.
        unsafe { _mm512_loadu_ps(v.as_ptr()) }
    }

    #[inline(always)]
    unsafe fn store(v: &mut Lane, x: __m512) {
        // SAFETY: `v` is 16 f32s.
        unsafe { _mm512_storeu_ps(v.as_mut_ptr(), x) }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn primal(
        x: &mut [Lane],
        x_bar: &mut [Lane],
        kty: &[Lane],
        tau: f32,
        lower: &[f32],
        upper: &[f32],
        sum: &mut [Lane],
    ) {
        let t = _mm512_set1_ps(tau);
        for c in 0..x.len() {
            // SAFETY: every element is 16 f32s.
            unsafe {
                let old = load(&x[c]);
                let next = _mm512_fnmadd_ps(t, load(&kty[c]), old);
                let next = _mm512_min_ps(
                    _mm512_max_ps(next, _mm512_set1_ps(lower[c])),
                    _mm512_set1_ps(upper[c]),
                );
                store(&mut x_bar[c], _mm512_sub_ps(_mm512_add_ps(next, next), old));
                store(&mut x[c], next);
                let total = _mm512_add_ps(load(&sum[c]), next);
                store(&mut sum[c], total);
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn dual_objective(
        y: &mut [Lane],
        kx: &[Lane],
        sigma: f32,
        offset: &[f32],
        bound: &[Lane],
        sum: &mut [Lane],
    ) {
        let s = _mm512_set1_ps(sigma);
        for r in 0..y.len() {
            // SAFETY: every element is 16 f32s.
            unsafe {
                let v = _mm512_fmadd_ps(
                    s,
                    _mm512_add_ps(load(&kx[r]), _mm512_set1_ps(offset[r])),
                    load(&y[r]),
                );
                let b = load(&bound[r]);
                let negative = _mm512_sub_ps(_mm512_setzero_ps(), b);
                let next = _mm512_min_ps(_mm512_max_ps(v, negative), b);
                store(&mut y[r], next);
                let total = _mm512_add_ps(load(&sum[r]), next);
                store(&mut sum[r], total);
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn dual_interval(
        y: &mut [Lane],
        kx: &[Lane],
        sigma: f32,
        interval: &[(f32, f32)],
        sum: &mut [Lane],
    ) {
        let (s, inverse) = (_mm512_set1_ps(sigma), _mm512_set1_ps(1.0 / sigma));
        for r in 0..y.len() {
            let (lo, hi) = interval[r];
            // SAFETY: every element is 16 f32s.
            unsafe {
                let v = _mm512_fmadd_ps(s, load(&kx[r]), load(&y[r]));
                let p = _mm512_min_ps(
                    _mm512_max_ps(_mm512_mul_ps(v, inverse), _mm512_set1_ps(lo)),
                    _mm512_set1_ps(hi),
                );
                let next = _mm512_fnmadd_ps(s, p, v);
                store(&mut y[r], next);
                let total = _mm512_add_ps(load(&sum[r]), next);
                store(&mut sum[r], total);
            }
        }
    }

    /// `out[c..c + N] = sum over r of K[r, c..c + N] y[r]`: N independent accumulators, so
    /// that the FMAs do not wait on each other's latency.
    #[target_feature(enable = "avx512f")]
    unsafe fn transpose_block<const N: usize>(
        k: &[f32],
        columns: usize,
        y: &[Lane],
        out: &mut [Lane],
        c: usize,
    ) {
        let mut acc = [_mm512_setzero_ps(); N];
        for (r, yr) in y.iter().enumerate() {
            let row = &k[r * columns + c..r * columns + c + N];
            // SAFETY: `yr` is 16 f32s.
            let yv = unsafe { load(yr) };
            for j in 0..N {
                acc[j] = _mm512_fmadd_ps(_mm512_set1_ps(row[j]), yv, acc[j]);
            }
        }
        for j in 0..N {
            // SAFETY: every element is 16 f32s.
            unsafe { store(&mut out[c + j], acc[j]) };
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn transpose(k: &[f32], columns: usize, y: &[Lane], out: &mut [Lane]) {
        const _: () = assert!(LANES == 16);
        let mut c = 0;
        // SAFETY (all three): the CPU has AVX-512F, as the caller checked.
        while c + 8 <= columns {
            unsafe { transpose_block::<8>(k, columns, y, out, c) };
            c += 8;
        }
        if c + 4 <= columns {
            unsafe { transpose_block::<4>(k, columns, y, out, c) };
            c += 4;
        }
        while c < columns {
            unsafe { transpose_block::<1>(k, columns, y, out, c) };
            c += 1;
        }
    }

    /// `out[r..r + N] = K[r..r + N, :] x`, N independent accumulators.
    #[target_feature(enable = "avx512f")]
    unsafe fn forward_block<const N: usize>(
        k: &[f32],
        columns: usize,
        x: &[Lane],
        out: &mut [Lane],
        r: usize,
    ) {
        let block = &k[r * columns..(r + N) * columns];
        let mut acc = [_mm512_setzero_ps(); N];
        for (c, xc) in x.iter().enumerate().take(columns) {
            // SAFETY: `xc` is 16 f32s.
            let xv = unsafe { load(xc) };
            for (i, acc) in acc.iter_mut().enumerate() {
                // SAFETY: i < N and c < columns, so the index is below `block.len()`.
                let a = unsafe { *block.get_unchecked(i * columns + c) };
                *acc = _mm512_fmadd_ps(_mm512_set1_ps(a), xv, *acc);
            }
        }
        for i in 0..N {
            // SAFETY: every element is 16 f32s.
            unsafe { store(&mut out[r + i], acc[i]) };
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn forward(k: &[f32], columns: usize, x: &[Lane], out: &mut [Lane]) {
        let rows = out.len();
        let mut r = 0;
        // SAFETY (all three): the CPU has AVX-512F, as the caller checked.
        while r + 8 <= rows {
            unsafe { forward_block::<8>(k, columns, x, out, r) };
            r += 8;
        }
        if r + 4 <= rows {
            unsafe { forward_block::<4>(k, columns, x, out, r) };
            r += 4;
        }
        while r < rows {
            unsafe { forward_block::<1>(k, columns, x, out, r) };
            r += 1;
        }
    }
}

/// What a restart check reads.
struct Scope<'a> {
    problem: &'a ScreenProblem,
    scaled: &'a Scaled,
    weights: &'a [[f32; 2]],
}

impl Scope<'_> {
    fn evaluate(&self, x: &[Lane], l: usize) -> Screened {
        self.problem
            .evaluate(&self.scaled.unscale(&lane_of(x, l)), self.weights[l])
    }

    /// The rank of every lane's point at once, in f64, as [`ScreenProblem::evaluate`] and
    /// [`rank`] compute it one lane at a time (the same operations in the same order), with
    /// no allocation per lane.
    fn ranks(&self, x: &[Lane]) -> [f64; LANES] {
        let p = self.problem;
        let point: Vec<[f64; LANES]> = x
            .iter()
            .enumerate()
            .map(|(c, xc)| {
                let s = self.scaled.column_scale[c];
                xc.map(|v| f64::from((v * s).clamp(p.lower[c], p.upper[c])))
            })
            .collect();
        let weight =
            |l: usize, group: usize| self.weights.get(l).map_or(0.0, |w| f64::from(w[group]));
        let mut objective: [f64; LANES] =
            std::array::from_fn(|l| weight(l, 0) * p.constant_per_hinge_weight);
        let mut violation = [0.0_f64; LANES];
        for (r, kind) in p.kinds.iter().enumerate() {
            let mut out = [f64::from(p.offset[r]); LANES];
            for (c, xc) in point.iter().enumerate() {
                let k = f64::from(p.k.get(r, c));
                for l in 0..LANES {
                    out[l] += k * xc[l];
                }
            }
            match *kind {
                RowKind::Objective { group } => {
                    for l in 0..LANES {
                        objective[l] += weight(l, group as usize) * out[l].abs();
                    }
                }
                RowKind::Interval { lo, hi } => {
                    let (lo, hi) = (f64::from(lo), f64::from(hi));
                    let finite = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
                    let scale = finite(lo).max(finite(hi)).max(1e-30);
                    for l in 0..LANES {
                        let excess = (lo - out[l]).max(out[l] - hi).max(0.0) / scale;
                        violation[l] = violation[l].max(excess);
                    }
                }
            }
        }
        std::array::from_fn(|l| objective[l] + RANK_VIOLATION * violation[l])
    }

    /// Every lane: rank the iterate and the running average of `averaged` iterates (`sums`),
    /// restart from the average when it ranks better, and keep the best seen.
    fn restart(
        &self,
        x: &mut [Lane],
        y: &mut [Lane],
        [x_sum, y_sum]: [&[Lane]; 2],
        averaged: usize,
        best: &mut [Screened],
    ) {
        let n = averaged as f32;
        let x_avg: Vec<Lane> = x_sum.iter().map(|s| s.map(|v| v / n)).collect();
        let (current, average) = (self.ranks(x), self.ranks(&x_avg));
        for (l, best) in best.iter_mut().enumerate() {
            // Scored in full only when they beat the best, in the order the ranks compare.
            if current[l] < rank(best) {
                *best = self.evaluate(x, l);
            }
            if average[l] < rank(best) {
                *best = self.evaluate(&x_avg, l);
            }
            if average[l] < current[l] {
                for (xc, xa) in x.iter_mut().zip(&x_avg) {
                    xc[l] = xa[l];
                }
                for (yr, ys) in y.iter_mut().zip(y_sum) {
                    yr[l] = ys[l] / n;
                }
            }
        }
    }
}

fn solve(
    problem: &ScreenProblem,
    scaled: &Scaled,
    weights: &[[f32; 2]],
    iterations: usize,
) -> Vec<Screened> {
    iterate(
        problem,
        scaled,
        weights,
        iterations,
        &Products::for_this_cpu(),
    )
}

/// Per row, the dual clamp bound of each lane (objective rows: the lane's weight, scaled) and
/// the projection interval `[lo - d, hi - d]` (interval rows), on the scaled problem.
fn dual_bounds(
    problem: &ScreenProblem,
    scaled: &Scaled,
    weights: &[[f32; 2]],
) -> (Vec<Lane>, Vec<(f32, f32)>) {
    let rows = scaled.rows;
    let clamp_bound: Vec<Lane> = (0..rows)
        .map(|r| {
            std::array::from_fn(|l| match (problem.kinds[r], weights.get(l)) {
                (RowKind::Objective { group }, Some(w)) => w[group as usize] / scaled.row_scale[r],
                _ => 0.0,
            })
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
    (clamp_bound, interval)
}

fn iterate(
    problem: &ScreenProblem,
    scaled: &Scaled,
    weights: &[[f32; 2]],
    iterations: usize,
    products: &Products,
) -> Vec<Screened> {
    let (rows, columns) = (scaled.rows, scaled.columns);
    let used = weights.len();
    // Per-lane steps, all `0.9 / ||K~||`: PDLP's primal-weight updates made the screens
    // worse here (84-91 % of a sample within 1 % against 93 % without).
    let (tau, sigma) = (scaled.step, scaled.step);
    let objective_rows = problem.objective_rows();
    let (clamp_bound, interval) = dual_bounds(problem, scaled, weights);
    let start: Vec<Lane> = (0..columns)
        .map(|c| [0.0_f32.clamp(scaled.lower[c], scaled.upper[c]); LANES])
        .collect();
    let mut x = start.clone();
    let mut y = vec![[0.0_f32; LANES]; rows];
    let (mut x_sum, mut y_sum) = (
        vec![[0.0_f32; LANES]; columns],
        vec![[0.0_f32; LANES]; rows],
    );
    let mut averaged = 0usize;
    let (mut kty, mut kx, mut x_bar) = (
        vec![[0.0_f32; LANES]; columns],
        vec![[0.0_f32; LANES]; rows],
        start,
    );
    let mut best: Vec<Screened> = {
        let scope = Scope {
            problem,
            scaled,
            weights,
        };
        (0..used).map(|l| scope.evaluate(&x, l)).collect()
    };
    let mut stall = Stall::default();
    for k in 1..=iterations {
        (products.transpose)(&scaled.by_row, columns, &y, &mut kty);
        (products.primal)(
            &mut x,
            &mut x_bar,
            &kty,
            tau,
            &scaled.lower,
            &scaled.upper,
            &mut x_sum,
        );
        (products.forward)(&scaled.by_row, columns, &x_bar, &mut kx);
        // Objective rows come first (as `ScreenProblem`s are built).
        let (y_objective, y_interval) = y.split_at_mut(objective_rows);
        let (kx_objective, kx_interval) = kx.split_at_mut(objective_rows);
        let (sum_objective, sum_interval) = y_sum.split_at_mut(objective_rows);
        (products.dual_objective)(
            y_objective,
            kx_objective,
            sigma,
            &scaled.offset,
            &clamp_bound,
            sum_objective,
        );
        (products.dual_interval)(
            y_interval,
            kx_interval,
            sigma,
            &interval[objective_rows..],
            sum_interval,
        );
        averaged += 1;
        if k % RESTART == 0 || k == iterations {
            let scope = Scope {
                problem,
                scaled,
                weights,
            };
            scope.restart(&mut x, &mut y, [&x_sum, &y_sum], averaged, &mut best);
            x_sum
                .iter_mut()
                .chain(y_sum.iter_mut())
                .for_each(|s| *s = [0.0; LANES]);
            averaged = 0;
            if stall.ended(best.iter().map(rank).collect()) {
                break;
            }
        }
    }
    best
}

/// The early end of a screen: counts the restart checks in a row at which no lane's best
/// rank improved by more than [`STALL`] (relative).
#[derive(Default)]
pub(super) struct Stall {
    previous: Vec<f64>,
    checks: usize,
}

impl Stall {
    /// Records the best ranks of a check; true once [`STALLED_CHECKS`] in a row have stalled.
    pub(super) fn ended(&mut self, ranks: Vec<f64>) -> bool {
        let stalled = self.previous.len() == ranks.len()
            && self
                .previous
                .iter()
                .zip(&ranks)
                .all(|(p, n)| p - n <= STALL * (n.abs() + STALL_FLOOR));
        self.checks = if stalled { self.checks + 1 } else { 0 };
        self.previous = ranks;
        self.checks >= STALLED_CHECKS
    }
}

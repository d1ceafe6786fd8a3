//! PDHG with one problem per lane: [`super::pdhg`]'s iteration for problems screened with a
//! single weighting (the HQ screens), where the weightings-as-lanes layout would leave 15 of
//! 16 lanes idle. Up to 16 problems are padded to a common shape and interleaved, so that
//! entry `(r, c)` of the pooled `K` holds the 16 problems' entries `(r, c)`; the products
//! become lane-wise FMAs with a loaded, not broadcast, `K`, and every step size, bound and
//! offset is a lane of its own.
//!
//! Padding never moves: a padded column has the box `[0, 0]` and a zero column of `K`, a
//! padded objective row a zero dual bound, a padded interval row the interval `[0, 0]` and a
//! zero row of `K`, so their primal and dual values stay at 0. Objective rows come first in
//! every problem; the pool aligns the objective blocks and the interval blocks separately.
//! Per lane, the iteration is the one of [`super::pdhg`]: the same steps, restarts to the
//! average, and an early end when no lane's best has moved. The iterates are compared by their
//! rank computed in f32 on the pooled rows (one more product per check, where scoring 32
//! points in f64 per check cost more than the iterations); the point kept is scored in f64 on
//! the unscaled problem at the end, so its score is as honest as [`super::pdhg`]'s.

use super::pdhg::{RANK_VIOLATION, RESTART, Stall};
use crate::backend::scaling::{Scaled, precondition};
use crate::backend::screen::{RowKind, ScreenProblem, Screened};

const LANES: usize = 16;
type Lane = [f32; LANES];

/// Problems interleaved lane by lane, on their preconditioned (scaled) form.
struct Pool<'a> {
    problems: Vec<&'a ScreenProblem>,
    scaled: Vec<Scaled>,
    rows: usize,
    columns: usize,
    objective_rows: usize,
    /// Row-major, `rows x columns` lanes.
    k: Vec<Lane>,
    tau: Lane,
    sigma: Lane,
    lower: Vec<Lane>,
    upper: Vec<Lane>,
    offset: Vec<Lane>,
    /// Objective rows: the dual bound, which is also the weight of `|row|` in the objective
    /// on the scaled rows; interval rows: `[lo - d, hi - d]` as two lanes.
    bound: Vec<Lane>,
    interval: Vec<(Lane, Lane)>,
    /// Interval rows: what turns a scaled row's excess into the relative violation of
    /// [`ScreenProblem::evaluate`].
    violation_weight: Vec<Lane>,
    /// The objective's constant part, weighted.
    constant: Lane,
}

impl<'a> Pool<'a> {
    fn new(problems: Vec<&'a ScreenProblem>, weight: [f32; 2]) -> Self {
        let scaled: Vec<Scaled> = problems.iter().map(|p| precondition(p)).collect();
        let objective: Vec<usize> = problems.iter().map(|p| p.objective_rows()).collect();
        let objective_rows = objective.iter().copied().max().unwrap_or(0);
        let interval_rows = problems
            .iter()
            .zip(&objective)
            .map(|(p, o)| p.n_rows() - o)
            .max()
            .unwrap_or(0);
        let rows = objective_rows + interval_rows;
        let columns = problems.iter().map(|p| p.n_variables()).max().unwrap_or(0);
        let total: Vec<usize> = problems.iter().map(|p| p.n_rows()).collect();
        // The problem's own row behind pooled row `r` of lane `l`.
        let own_row = |l: usize, r: usize| -> Option<usize> {
            if r < objective_rows {
                (r < objective[l]).then_some(r)
            } else {
                let i = r - objective_rows;
                (objective[l] + i < total[l]).then_some(objective[l] + i)
            }
        };
        let mut pool = Self {
            rows,
            columns,
            objective_rows,
            k: vec![[0.0; LANES]; rows * columns],
            // Unused lanes step by 1 on all-zero data and stay at 0.
            tau: [1.0; LANES],
            sigma: [1.0; LANES],
            lower: vec![[0.0; LANES]; columns],
            upper: vec![[0.0; LANES]; columns],
            offset: vec![[0.0; LANES]; rows],
            bound: vec![[0.0; LANES]; rows],
            interval: vec![([0.0; LANES], [0.0; LANES]); rows],
            violation_weight: vec![[0.0; LANES]; rows],
            constant: [0.0; LANES],
            problems,
            scaled,
        };
        for l in 0..pool.problems.len() {
            let (problem, s) = (pool.problems[l], &pool.scaled[l]);
            pool.tau[l] = s.step;
            pool.sigma[l] = s.step;
            pool.constant[l] = (f64::from(weight[0]) * problem.constant_per_hinge_weight) as f32;
            for c in 0..s.columns {
                pool.lower[c][l] = s.lower[c];
                pool.upper[c][l] = s.upper[c];
            }
            for r in 0..rows {
                let Some(own) = own_row(l, r) else {
                    continue;
                };
                for c in 0..s.columns {
                    pool.k[r * columns + c][l] = s.by_row[own * s.columns + c];
                }
                pool.offset[r][l] = s.offset[own];
                match problem.kinds[own] {
                    RowKind::Objective { group } => {
                        pool.bound[r][l] = weight[group as usize] / s.row_scale[own];
                    }
                    RowKind::Interval { lo, hi } => {
                        let scale = s.row_scale[own];
                        pool.interval[r].0[l] = lo * scale - s.offset[own];
                        pool.interval[r].1[l] = hi * scale - s.offset[own];
                        let finite = |v: f32| if v.is_finite() { v.abs() } else { 0.0 };
                        let magnitude = finite(lo).max(finite(hi)).max(1e-30);
                        pool.violation_weight[r][l] = 1.0 / (scale * magnitude);
                    }
                }
            }
        }
        pool
    }

    /// Lane `l`'s point, unscaled and cut to its problem's variables, scored in f64.
    fn evaluate(&self, x: &[f32], l: usize, weight: [f32; 2]) -> Screened {
        let s = &self.scaled[l];
        let point: Vec<f32> = (0..s.columns).map(|c| x[c] * s.column_scale[c]).collect();
        self.problems[l].evaluate(&point, weight)
    }

    /// Every lane's rank at `x` in f32 on the scaled rows: what [`rank`] gives in f64 up to
    /// rounding, for choosing between iterates; the point kept is scored in f64 at the end.
    fn ranks(&self, x: &[Lane], kx: &mut [Lane], steps: &Steps) -> Lane {
        (steps.forward)(&self.k, self.columns, x, kx);
        let mut objective = self.constant;
        let mut violation = [0.0_f32; LANES];
        for (r, out) in kx.iter().enumerate() {
            if r < self.objective_rows {
                let (d, b) = (&self.offset[r], &self.bound[r]);
                for l in 0..LANES {
                    objective[l] += b[l] * (out[l] + d[l]).abs();
                }
            } else {
                let ((lo, hi), v) = (&self.interval[r], &self.violation_weight[r]);
                for l in 0..LANES {
                    let excess = (lo[l] - out[l]).max(out[l] - hi[l]).max(0.0) * v[l];
                    violation[l] = violation[l].max(excess);
                }
            }
        }
        let weight = RANK_VIOLATION as f32;
        std::array::from_fn(|l| objective[l] + weight * violation[l])
    }
}

/// `(K, columns, v, out)`: `out = K v` or `K' v`, lane-wise.
type Product = fn(&[Lane], usize, &[Lane], &mut [Lane]);
/// `(pool, K'y, x, x_bar, x_sum)`.
type PrimalStep = fn(&Pool, &[Lane], &mut [Lane], &mut [Lane], &mut [Lane]);
/// `(pool, K x_bar, y, y_sum)`.
type DualStep = fn(&Pool, &[Lane], &mut [Lane], &mut [Lane]);

/// The products and steps of an iteration, portable or AVX-512.
struct Steps {
    transpose: Product,
    forward: Product,
    primal: PrimalStep,
    dual: DualStep,
}

impl Steps {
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
                primal: |pool, kty, x, x_bar, sum| {
                    // SAFETY: as above.
                    unsafe { avx512::primal(pool, kty, x, x_bar, sum) }
                },
                dual: |pool, kx, y, sum| {
                    // SAFETY: as above.
                    unsafe { avx512::dual(pool, kx, y, sum) }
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
            dual: portable_dual,
        }
    }
}

fn portable_transpose(k: &[Lane], columns: usize, y: &[Lane], out: &mut [Lane]) {
    out.iter_mut().for_each(|v| *v = [0.0; LANES]);
    for (r, yr) in y.iter().enumerate() {
        for (o, a) in out.iter_mut().zip(&k[r * columns..(r + 1) * columns]) {
            for l in 0..LANES {
                o[l] = a[l].mul_add(yr[l], o[l]);
            }
        }
    }
}

fn portable_forward(k: &[Lane], columns: usize, x: &[Lane], out: &mut [Lane]) {
    for (r, o) in out.iter_mut().enumerate() {
        let mut acc = [0.0_f32; LANES];
        for (a, xc) in k[r * columns..(r + 1) * columns].iter().zip(x) {
            for l in 0..LANES {
                acc[l] = a[l].mul_add(xc[l], acc[l]);
            }
        }
        *o = acc;
    }
}

fn portable_primal(
    pool: &Pool,
    kty: &[Lane],
    x: &mut [Lane],
    x_bar: &mut [Lane],
    sum: &mut [Lane],
) {
    for c in 0..x.len() {
        for l in 0..LANES {
            let next = (-pool.tau[l])
                .mul_add(kty[c][l], x[c][l])
                .max(pool.lower[c][l])
                .min(pool.upper[c][l]);
            x_bar[c][l] = 2.0 * next - x[c][l];
            x[c][l] = next;
            sum[c][l] += next;
        }
    }
}

fn portable_dual(pool: &Pool, kx: &[Lane], y: &mut [Lane], sum: &mut [Lane]) {
    let sigma = &pool.sigma;
    for r in 0..y.len() {
        if r < pool.objective_rows {
            let (d, b) = (&pool.offset[r], &pool.bound[r]);
            for l in 0..LANES {
                let v = sigma[l].mul_add(kx[r][l] + d[l], y[r][l]);
                y[r][l] = v.max(-b[l]).min(b[l]);
            }
        } else {
            let (lo, hi) = &pool.interval[r];
            for l in 0..LANES {
                let v = sigma[l].mul_add(kx[r][l], y[r][l]);
                let p = (v / sigma[l]).max(lo[l]).min(hi[l]);
                y[r][l] = (-sigma[l]).mul_add(p, v);
            }
        }
        for l in 0..LANES {
            sum[r][l] += y[r][l];
        }
    }
}

/// The steps with one register per lane vector: left to itself, LLVM vectorises the lane
/// loops across columns with gathers instead.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{LANES, Lane, Pool};
    use std::arch::x86_64::{
        __m512, _mm512_add_ps, _mm512_div_ps, _mm512_fmadd_ps, _mm512_fnmadd_ps, _mm512_loadu_ps,
        _mm512_max_ps, _mm512_min_ps, _mm512_setzero_ps, _mm512_storeu_ps, _mm512_sub_ps,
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

    /// `out[c..c + N] = sum over r of K[r, c..c + N] * y[r]`, lane-wise, N accumulators.
    #[target_feature(enable = "avx512f")]
    unsafe fn transpose_block<const N: usize>(
        k: &[Lane],
        columns: usize,
        y: &[Lane],
        out: &mut [Lane],
        c: usize,
    ) {
        const _: () = assert!(LANES == 16);
        let mut acc = [_mm512_setzero_ps(); N];
        for (r, yr) in y.iter().enumerate() {
            let row = &k[r * columns + c..r * columns + c + N];
            // SAFETY: every element is 16 f32s.
            unsafe {
                let yv = load(yr);
                for j in 0..N {
                    acc[j] = _mm512_fmadd_ps(load(&row[j]), yv, acc[j]);
                }
            }
        }
        for j in 0..N {
            // SAFETY: every element is 16 f32s.
            unsafe { store(&mut out[c + j], acc[j]) };
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn transpose(k: &[Lane], columns: usize, y: &[Lane], out: &mut [Lane]) {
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

    /// `out[r] = sum over c of K[r, c] * x[c]`, lane-wise, four accumulators per row.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn forward(k: &[Lane], columns: usize, x: &[Lane], out: &mut [Lane]) {
        for (r, o) in out.iter_mut().enumerate() {
            let row = &k[r * columns..(r + 1) * columns];
            let mut acc = [_mm512_setzero_ps(); 4];
            // SAFETY: every element is 16 f32s.
            unsafe {
                for (c, (a, xc)) in row.iter().zip(x).enumerate() {
                    acc[c % 4] = _mm512_fmadd_ps(load(a), load(xc), acc[c % 4]);
                }
                let sum =
                    _mm512_add_ps(_mm512_add_ps(acc[0], acc[1]), _mm512_add_ps(acc[2], acc[3]));
                store(o, sum);
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn primal(
        pool: &Pool,
        kty: &[Lane],
        x: &mut [Lane],
        x_bar: &mut [Lane],
        sum: &mut [Lane],
    ) {
        // SAFETY: every element is 16 f32s.
        unsafe {
            let tau = load(&pool.tau);
            for c in 0..x.len() {
                let old = load(&x[c]);
                let next = _mm512_fnmadd_ps(tau, load(&kty[c]), old);
                let next = _mm512_min_ps(
                    _mm512_max_ps(next, load(&pool.lower[c])),
                    load(&pool.upper[c]),
                );
                store(&mut x_bar[c], _mm512_sub_ps(_mm512_add_ps(next, next), old));
                store(&mut x[c], next);
                let total = _mm512_add_ps(load(&sum[c]), next);
                store(&mut sum[c], total);
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn dual(pool: &Pool, kx: &[Lane], y: &mut [Lane], sum: &mut [Lane]) {
        // SAFETY: every element is 16 f32s.
        unsafe {
            let sigma = load(&pool.sigma);
            for r in 0..y.len() {
                let next = if r < pool.objective_rows {
                    let v = _mm512_fmadd_ps(
                        sigma,
                        _mm512_add_ps(load(&kx[r]), load(&pool.offset[r])),
                        load(&y[r]),
                    );
                    let b = load(&pool.bound[r]);
                    _mm512_min_ps(_mm512_max_ps(v, _mm512_sub_ps(_mm512_setzero_ps(), b)), b)
                } else {
                    let (lo, hi) = &pool.interval[r];
                    let v = _mm512_fmadd_ps(sigma, load(&kx[r]), load(&y[r]));
                    let p =
                        _mm512_min_ps(_mm512_max_ps(_mm512_div_ps(v, sigma), load(lo)), load(hi));
                    _mm512_fnmadd_ps(sigma, p, v)
                };
                store(&mut y[r], next);
                let total = _mm512_add_ps(load(&sum[r]), next);
                store(&mut sum[r], total);
            }
        }
    }
}

/// Screens each problem (objective rows first) for the one weighting `weight`, 16 at a time.
pub fn pdhg_pooled(
    problems: &[&ScreenProblem],
    weight: [f32; 2],
    iterations: usize,
) -> Vec<Screened> {
    screen_with(problems, weight, iterations, &Steps::for_this_cpu())
}

/// [`pdhg_pooled`] on the portable loops only (what a CPU without AVX-512 runs); for tests.
pub fn pdhg_pooled_portable(
    problems: &[&ScreenProblem],
    weight: [f32; 2],
    iterations: usize,
) -> Vec<Screened> {
    screen_with(problems, weight, iterations, &Steps::portable())
}

fn screen_with(
    problems: &[&ScreenProblem],
    weight: [f32; 2],
    iterations: usize,
    steps: &Steps,
) -> Vec<Screened> {
    problems
        .chunks(LANES)
        .flat_map(|chunk| {
            let pool = Pool::new(chunk.to_vec(), weight);
            iterate(&pool, weight, iterations, steps)
        })
        .collect()
}

fn iterate(pool: &Pool, weight: [f32; 2], iterations: usize, steps: &Steps) -> Vec<Screened> {
    let (rows, columns, used) = (pool.rows, pool.columns, pool.problems.len());
    let zero = [0.0_f32; LANES];
    let start: Vec<Lane> = (0..columns)
        .map(|c| std::array::from_fn(|l| 0.0_f32.max(pool.lower[c][l]).min(pool.upper[c][l])))
        .collect();
    let mut x = start.clone();
    let mut x_bar = start;
    let mut y = vec![zero; rows];
    let (mut x_sum, mut y_sum) = (vec![zero; columns], vec![zero; rows]);
    let (mut kty, mut kx) = (vec![zero; columns], vec![zero; rows]);
    let mut averaged = 0usize;
    // Per lane, the best point seen (scaled) and its f32 rank.
    let mut best_rank = pool.ranks(&x, &mut kx, steps);
    let mut best_x = x.clone();
    let mut stall = Stall::default();
    for k in 1..=iterations {
        (steps.transpose)(&pool.k, columns, &y, &mut kty);
        (steps.primal)(pool, &kty, &mut x, &mut x_bar, &mut x_sum);
        (steps.forward)(&pool.k, columns, &x_bar, &mut kx);
        (steps.dual)(pool, &kx, &mut y, &mut y_sum);
        averaged += 1;
        if k % RESTART == 0 || k == iterations {
            let n = averaged as f32;
            let x_avg: Vec<Lane> = x_sum.iter().map(|s| s.map(|v| v / n)).collect();
            let current = pool.ranks(&x, &mut kx, steps);
            let average = pool.ranks(&x_avg, &mut kx, steps);
            for l in 0..used {
                if current[l] < best_rank[l] {
                    best_rank[l] = current[l];
                    best_x.iter_mut().zip(&x).for_each(|(b, v)| b[l] = v[l]);
                }
                if average[l] < best_rank[l] {
                    best_rank[l] = average[l];
                    best_x.iter_mut().zip(&x_avg).for_each(|(b, v)| b[l] = v[l]);
                }
                if average[l] < current[l] {
                    x.iter_mut().zip(&x_avg).for_each(|(xc, v)| xc[l] = v[l]);
                    y.iter_mut()
                        .zip(&y_sum)
                        .for_each(|(yr, s)| yr[l] = s[l] / n);
                }
            }
            x_sum
                .iter_mut()
                .chain(y_sum.iter_mut())
                .for_each(|s| *s = zero);
            averaged = 0;
            if stall.ended(best_rank[..used].iter().map(|&r| f64::from(r)).collect()) {
                break;
            }
        }
    }
    (0..used)
        .map(|l| {
            let point: Vec<f32> = best_x.iter().map(|v| v[l]).collect();
            pool.evaluate(&point, l, weight)
        })
        .collect()
}

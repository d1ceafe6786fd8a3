//! `cargo bench --bench screen_simplex`: three ways to screen the sweep's LPs, side by side on
//! one thread (issue 18, item 7), printed as a table: the PDHG twin of the GPU kernel, the
//! CPU's warm-started simplex (`backend::cpu::simplex`, the CPU's screen), and a general
//! simplex solved cold for every weighting.
//!
//! The problems are those `downwash bench backends` screens (the reference aircraft at flight
//! point 8, `sample_regions`, 11 weightings that differ only in the objective), each the f32
//! `ScreenProblem` itself, so every method solves one LP. The reference optimum, and the
//! cold simplex, is `microlp` 0.7 (a revised simplex with a sparse LU; the test suite's
//! independent solver) on the epigraph form: `min sum_r w_g t_r` over `lower <= x <= upper`,
//! `t >= 0`, `-t_r <= K_r x + d_r <= t_r` on the objective rows and `lo_r <= K_r x + d_r <= hi_r`
//! on the interval rows. Each method's "within 1 %" and worst gap are against it.
//!
//! For the cold simplex the table also bounds what a warm start could save, from the two optima
//! alone: every pivot swaps one non-basic constraint, the `dim = n + m_obj` non-basic
//! constraints of a vertex are tight there, so a path from the optimum of weighting `k - 1` to
//! that of `k` needs at least `dim - |tight(k - 1) ∩ tight(k)|` pivots; that bound times its
//! measured time per pivot is the least a warm-started weighting could cost with it.

use downwash::backend::Backend;
use downwash::backend::cpu::{CpuBackend, SimdLevel, simplex};
use downwash::backend::screen::{ITERATIONS, RowKind, ScreenProblem};
use downwash::bench::backends::{sample_problems, weightings};
use microlp::{ComparisonOp, OptimizationDirection, Problem, SolveOutcome};
use std::time::Instant;

/// Regions in the sample (the quality sample of `bench backends` is its first 20).
const REGIONS: usize = 40;

/// A row is tight when its slack is below this, relative to `1 + |bound|`.
const TIGHT: f64 = 1e-7;

struct Vertex {
    objective: f64,
    pivots: u64,
    seconds: f64,
    /// Which constraints are tight, in a fixed order: the variables' bounds (lower, upper),
    /// then each row's two sides.
    tight: Vec<bool>,
    dim: usize,
}

fn solve_simplex(p: &ScreenProblem, w: [f32; 2]) -> Vertex {
    let (rows, n) = (p.n_rows(), p.n_variables());
    let mut lp = Problem::new(OptimizationDirection::Minimize);
    let x: Vec<_> = (0..n)
        .map(|j| lp.add_var(0.0, (f64::from(p.lower[j]), f64::from(p.upper[j]))))
        .collect();
    let mut t = vec![None; rows];
    for (r, kind) in p.kinds.iter().enumerate() {
        if let RowKind::Objective { group } = *kind {
            t[r] = Some(lp.add_var(f64::from(w[group as usize]), (0.0, f64::INFINITY)));
        }
    }
    let row = |r: usize| -> Vec<(microlp::Variable, f64)> {
        (0..n).map(|j| (x[j], f64::from(p.k.get(r, j)))).collect()
    };
    let mut sides = Vec::with_capacity(2 * rows);
    for (r, kind) in p.kinds.iter().enumerate() {
        let d = f64::from(p.offset[r]);
        match *kind {
            RowKind::Objective { .. } => {
                let t = t[r].expect("an objective row has its epigraph variable");
                let mut upper = row(r);
                upper.push((t, -1.0));
                lp.add_constraint(upper.as_slice(), ComparisonOp::Le, -d);
                let mut lower = row(r);
                lower.push((t, 1.0));
                lp.add_constraint(lower.as_slice(), ComparisonOp::Ge, -d);
                sides.push((r, f64::NEG_INFINITY, f64::INFINITY));
            }
            RowKind::Interval { lo, hi } => {
                let (lo, hi) = (f64::from(lo), f64::from(hi));
                if hi.is_finite() {
                    lp.add_constraint(row(r).as_slice(), ComparisonOp::Le, hi - d);
                }
                if lo.is_finite() {
                    lp.add_constraint(row(r).as_slice(), ComparisonOp::Ge, lo - d);
                }
                sides.push((r, lo, hi));
            }
        }
    }
    let start = Instant::now();
    let outcome = lp
        .solve()
        .expect("every sample problem is feasible and bounded");
    let seconds = start.elapsed().as_secs_f64();
    let SolveOutcome::Solution(solution) = outcome else {
        panic!("microlp was interrupted");
    };
    let xs: Vec<f64> = x.iter().map(|v| solution.var_value(*v)).collect();
    let near = |a: f64, b: f64| (a - b).abs() <= TIGHT * (1.0 + b.abs());
    let mut tight = Vec::new();
    for (j, &xj) in xs.iter().enumerate() {
        tight.push(near(xj, f64::from(p.lower[j])));
        tight.push(near(xj, f64::from(p.upper[j])));
    }
    for &(r, lo, hi) in &sides {
        let y = f64::from(p.offset[r])
            + (0..n)
                .map(|j| f64::from(p.k.get(r, j)) * xs[j])
                .sum::<f64>();
        match t[r] {
            Some(t) => {
                let t = solution.var_value(t);
                tight.push(near(t, 0.0));
                tight.push(near(y, -t));
                tight.push(near(y, t));
            }
            None => {
                tight.push(lo.is_finite() && near(y, lo));
                tight.push(hi.is_finite() && near(y, hi));
            }
        }
    }
    Vertex {
        objective: solution.objective() + f64::from(w[0]) * p.constant_per_hinge_weight,
        pivots: solution.stats().lp_iterations,
        seconds,
        tight,
        dim: n + t.iter().flatten().count(),
    }
}

fn main() {
    let problems = sample_problems(REGIONS).expect("the reference aircraft sets up");
    let weights = weightings();
    let simd = SimdLevel::best();
    let cpu = CpuBackend::pdhg(simd);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    // One untimed pass, then the median of five, as `bench backends` times the screen.
    let screened = pool
        .install(|| cpu.screen(&problems, &weights, ITERATIONS))
        .unwrap();
    let mut pdhg_s: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            pool.install(|| cpu.screen(&problems, &weights, ITERATIONS))
                .unwrap();
            start.elapsed().as_secs_f64()
        })
        .collect();
    pdhg_s.sort_by(f64::total_cmp);
    let lps = (problems.len() * weights.len()) as f64;
    let pdhg_us = 1e6 * pdhg_s[2] / lps;

    // The warm-started simplex of `backend::cpu::simplex`, the same way.
    let (ours, work) = pool.install(|| {
        let (mut all, mut work) = (Vec::new(), simplex::Work::default());
        for p in &problems {
            let (s, w) = simplex::simplex_counted(p, &weights);
            all.push(s);
            work.pivots += w.pivots;
            work.capped += w.capped;
        }
        (all, work)
    });
    let mut ours_s: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            pool.install(|| {
                for p in &problems {
                    std::hint::black_box(simplex::simplex(p, &weights));
                }
            });
            start.elapsed().as_secs_f64()
        })
        .collect();
    ours_s.sort_by(f64::total_cmp);
    let ours_us = 1e6 * ours_s[2] / lps;
    let (mut ours_within, mut ours_worst) = (0usize, 0.0_f64);

    let (mut cold_s, mut cold_pivots, mut warm_bound, mut warm_pairs) = (0.0, 0u64, 0usize, 0);
    let (mut within, mut worst_gap) = (0usize, 0.0_f64);
    let (mut rows, mut columns) = (0, 0);
    for ((p, results), exact) in problems.iter().zip(&screened).zip(&ours) {
        rows += p.n_rows();
        columns += p.n_variables();
        let mut previous: Option<Vertex> = None;
        for ((w, s), e) in weights.iter().zip(results).zip(exact) {
            let v = solve_simplex(p, *w);
            let gap = (e.score - v.objective) / v.objective.abs().max(1e-3);
            ours_worst = ours_worst.max(gap.abs());
            if gap.abs() <= 0.01 && e.violation <= 1e-3 {
                ours_within += 1;
            }
            cold_s += v.seconds;
            cold_pivots += v.pivots;
            let gap = (s.score - v.objective) / v.objective.abs().max(1e-3);
            worst_gap = worst_gap.max(gap.abs());
            if gap.abs() <= 0.01 && s.violation <= 1e-3 {
                within += 1;
            }
            if let Some(a) = &previous {
                let shared = a
                    .tight
                    .iter()
                    .zip(&v.tight)
                    .filter(|(a, b)| **a && **b)
                    .count();
                warm_bound += v.dim.saturating_sub(shared);
                warm_pairs += 1;
            }
            previous = Some(v);
        }
    }
    let cold_us = 1e6 * cold_s / lps;
    let us_per_pivot = 1e6 * cold_s / cold_pivots as f64;
    let pivots_cold = cold_pivots as f64 / lps;
    let pivots_warm = warm_bound as f64 / warm_pairs as f64;
    let n = problems.len() as f64;
    println!(
        "screen_simplex: {} problems x {} weightings (mean {:.0} rows x {:.1} variables), 1 thread",
        problems.len(),
        weights.len(),
        rows as f64 / n,
        columns as f64 / n
    );
    println!("  method                                 us per (problem, weighting)");
    println!(
        "  PDHG screen, {:<6} {ITERATIONS:>5} iterations {pdhg_us:>12.1}   ({:.1} % within 1 % of the simplex's optimum, worst score gap {:.2e})",
        simd.name(),
        100.0 * within as f64 / lps,
        worst_gap
    );
    println!(
        "  simplex, warm-started (downwash)      {ours_us:>12.1}   ({:.1} % within 1 %, worst score gap {ours_worst:.2e}; {:.1} pivots, {} capped)",
        100.0 * ours_within as f64 / lps,
        work.pivots as f64 / lps,
        work.capped
    );
    println!(
        "  simplex, cold (microlp 0.7)           {cold_us:>12.1}   ({pivots_cold:.0} pivots, {us_per_pivot:.2} us per pivot)"
    );
    println!(
        "  microlp, if warm-started (lower bound) {:>11.1}   (>= {pivots_warm:.1} pivots from the last weighting's optimum, at its cost per pivot)",
        pivots_warm * us_per_pivot
    );
}

//! PDHG with one problem per lane: [`super::pdhg`]'s iteration for problems screened with a
//! single weighting (the HQ screens), where the weightings-as-lanes layout would leave 15 of
//! 16 lanes idle. Up to 16 problems are padded to a common shape and interleaved, so that
//! entry `(r, c)` of the pooled `K` holds the 16 problems' entries `(r, c)`; the products
//! become lane-wise FMAs with a loaded, not broadcast, `K`, and every step size, bound and
//! offset is a lane of its own. The iteration is [`super::pdhg`]'s driver, the same code for
//! both layouts.
//!
//! Padding never moves: a padded column has the box `[0, 0]` and a zero column of `K`, a
//! padded objective row a zero dual bound, a padded interval row the interval `[0, 0]` and a
//! zero row of `K`, so their primal and dual values stay at 0. Objective rows come first in
//! every problem; the pool aligns the objective blocks and the interval blocks separately.
//!
//! **A problem's result does not depend on its pool-mates** (so that shards and the whole run,
//! which pool different problems, agree to the bit). Lanes are independent in the arithmetic,
//! padding adds exact zeros, and each lane stops improving its best point on its own stall
//! ([`super::pdhg`]). One thing would still couple them: `K' y` sums the rows of its last,
//! narrower block of columns in interleaved partial sums, so the rounding of a column's sum
//! would depend on the pool's width. Pools are therefore padded to whole blocks of
//! [`COLUMN_BLOCK`] columns, where every column's rows are summed in order.

use super::pdhg::{Matrix, Pool, lane_of, row_data};
use super::simd::{LANES, SimdLevel};
use crate::backend::scaling::{Scaled, precondition};
use crate::backend::screen::{ScreenProblem, Screened};

/// Columns of a pool come in whole multiples of this: the widest block of `K' y` at any SIMD
/// level (AVX-512's 8), so that no column is summed as a remainder.
pub const COLUMN_BLOCK: usize = 8;

/// Up to 16 problems (objective rows first), interleaved lane by lane on their preconditioned
/// form, for one weighting.
fn pool<'a>(problems: &[&ScreenProblem], scaled: &[Scaled], weight: [f32; 2]) -> Pool<'a> {
    debug_assert!(problems.len() <= LANES);
    let objective: Vec<usize> = problems.iter().map(|p| p.objective_rows()).collect();
    let objective_rows = objective.iter().copied().max().unwrap_or(0);
    let interval_rows = problems
        .iter()
        .zip(&objective)
        .map(|(p, o)| p.n_rows() - o)
        .max()
        .unwrap_or(0);
    let rows = objective_rows + interval_rows;
    let columns = problems
        .iter()
        .map(|p| p.n_variables())
        .max()
        .unwrap_or(0)
        .next_multiple_of(COLUMN_BLOCK);
    let mut k = vec![[0.0; LANES]; rows * columns];
    let mut pool = Pool::idle(rows, columns, objective_rows, Matrix::PerLane(Vec::new()));
    pool.used = problems.len();
    pool.freeze = true;
    for (l, (problem, s)) in problems.iter().zip(scaled).enumerate() {
        pool.tau[l] = s.step;
        pool.sigma[l] = s.step;
        pool.constant[l] = (f64::from(weight[0]) * problem.constant_per_hinge_weight) as f32;
        for c in 0..s.columns {
            pool.lower[c][l] = s.lower[c];
            pool.upper[c][l] = s.upper[c];
        }
        // Pooled row `r` of lane `l` is the problem's own row `own`.
        let own_rows = (0..objective[l]).map(|own| (own, own)).chain(
            (objective[l]..problem.n_rows()).map(|own| (objective_rows + own - objective[l], own)),
        );
        for (r, own) in own_rows {
            for c in 0..s.columns {
                k[r * columns + c][l] = s.by_row[own * s.columns + c];
            }
            let d = s.offset[own];
            let [bound, lo, hi, violation] =
                row_data(problem.kinds[own], s.row_scale[own], d, weight);
            pool.offset[r][l] = d;
            pool.bound[r][l] = bound;
            pool.lo[r][l] = lo;
            pool.hi[r][l] = hi;
            pool.violation_weight[r][l] = violation;
        }
    }
    pool.matrix = Matrix::PerLane(k);
    pool
}

/// Screens each problem (objective rows first) for the one weighting `weight`, 16 at a time,
/// at `level`.
pub fn pdhg_pooled(
    level: SimdLevel,
    problems: &[&ScreenProblem],
    weight: [f32; 2],
    iterations: usize,
) -> Vec<Screened> {
    problems
        .chunks(LANES)
        .flat_map(|chunk| {
            let scaled: Vec<Scaled> = chunk.iter().map(|p| precondition(p)).collect();
            let best = pool(chunk, &scaled, weight).iterate(level, iterations);
            chunk
                .iter()
                .zip(&scaled)
                .enumerate()
                .map(|(l, (problem, s))| {
                    let point = lane_of(&best.x, l);
                    let penalty = f64::from(best.penalty[l]);
                    problem.evaluate(&s.unscale(&point[..s.columns]), weight, penalty)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

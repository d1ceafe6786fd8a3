//! The CPU's exact screen: a primal simplex on the screening problem's own form, warm-started
//! from one weighting to the next (issue 18, item 7; `benches/screen_simplex.rs` measures it
//! against the PDHG screen on the same problems).
//!
//! **The form.** The screening objective `sum w_g |K_r x + d_r|` is convex and piecewise
//! linear in `x`, so no epigraph variables are needed: the method works in `x`'s own space
//! (6-60 variables, where the epigraph form would have 60-400). The interval rows enter as an
//! exact penalty, `M` times each row's excess relative to its bound (the measure of
//! [`ScreenProblem::evaluate`]), and the box stays a hard wall. The function `F` is then
//! convex and piecewise linear over the box, with kinks on the hyperplanes `K_r x + d_r = 0`
//! (objective rows) and `= lo_r, hi_r` (interval rows). Its minimum is at a vertex: `n` linearly
//! independent active hyperplanes (kinks, box faces, or, before the first steps, "free"
//! coordinate planes through the start that carry no kink). The method keeps the inverse of
//! the active planes' matrix `A` (rank-one updates, refactored every [`REFACTOR`] pivots):
//!
//! - **Pricing.** With `g` the gradient of `F`'s linear part on the inactive rows and
//!   `lambda = A^-T g`, leaving active plane `i` in direction `delta = +-1` (along column `i` of
//!   `A^-1`) changes `F` at the rate `delta lambda_i + phi_i(delta)`, `phi_i` the plane's own
//!   one-sided slope. The steepest descending edge (rate over the edge's length) is taken.
//! - **Long step.** Along the edge `F` is convex and piecewise linear; its breakpoints are the
//!   crossings of the inactive rows' kinks, each raising the slope by its jump times the row's
//!   rate. The step goes to the first breakpoint where the slope turns non-negative, or to the
//!   first box face in the way, whose plane enters in place of plane `i`.
//! - **Optimality.** No edge descends: the vertex minimises `F`. If a row is still violated
//!   (relative excess above [`FEASIBLE`]), `M` grows a hundredfold and the method continues
//!   from the same vertex; an exact penalty with `M` above every multiplier has the LP's own
//!   minimiser, so this ends either feasible or with `M` at [`PENALTY_MAX`] on an infeasible
//!   problem, whose score then carries `M` times its excess. A descent the iteration cap ends
//!   (none on the bench's sample or the test suite's) is charged at [`PENALTY_MAX`] too.
//! - **Warm start.** Weightings differ only in the slopes of the objective rows, so each
//!   starts from the previous one's vertex: measured on the bench's sample, consecutive
//!   weightings' optima share all but about one active plane.
//! - **Degeneracy.** The problems are degenerate by construction: at `x = 0` every load row
//!   of the flight point that sets the envelope sits exactly on its bound, and the two wings'
//!   hinge rows coincide. Zero-length pivots among such planes cycled (measured: 2 of 3 sample
//!   problems). So every kink is moved by a tiny, row-dependent amount ([`perturbation`],
//!   1e-7 relative, bounds outwards): no two planes then meet by construction, and a
//!   zero-length pivot can only come from round-off. Prices below the round-off of the
//!   gradient count as zero, so flat faces (equal weights) end the descent. An iteration cap
//!   is the last guard; whatever point it leaves is scored honestly.
//!
//! Everything is f64 on the f32 problem, so the vertex is the screening LP's optimum up to the
//! 1e-7 perturbation; the point returned is rounded to f32 and scored by
//! [`ScreenProblem::evaluate`] like every backend's, with the exact penalty's own term as its
//! penalty. The box must be finite (the budgets of `C_defl` make it so).

use crate::backend::screen::{ScreenProblem, Screened};

mod rows;
mod vertex;

use rows::Rows;
use vertex::{End, Vertex};

/// The relative excess below which an interval row counts as met (above the perturbation).
pub const FEASIBLE: f64 = 1e-6;
/// The kinks' perturbation, relative to `1 + |kink|` (see [`perturbation`]).
const PERTURBATION: f64 = 1e-7;
/// The first exact-penalty weight, times the largest objective weight.
const PENALTY_START: f64 = 1e2;
/// The largest exact-penalty weight, times the largest objective weight.
pub const PENALTY_MAX: f64 = 1e10;
/// Pivots between refactorisations of the active planes' inverse.
const REFACTOR: usize = 32;
/// A value this close to a kink (relative to `1 + |kink|`) is at it.
const AT_KINK: f64 = 1e-11;
/// A rate below this (relative to the terms it is made of) is zero.
const ZERO_RATE: f64 = 1e-11;
/// A row or box face whose rate along an edge is below this (relative to the row's 1-norm
/// times the edge's length) is parallel to it: it neither blocks nor enters.
const PIVOT: f64 = 1e-9;

/// What a screen did, for the bench's counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Work {
    pub pivots: usize,
    /// Descents the iteration cap ended.
    pub capped: usize,
}

/// Screens one problem for each weighting, in order, each from the previous one's vertex.
pub fn simplex(problem: &ScreenProblem, weights: &[[f32; 2]]) -> Vec<Screened> {
    simplex_counted(problem, weights).0
}

/// [`simplex`], with the pivots it took.
pub fn simplex_counted(problem: &ScreenProblem, weights: &[[f32; 2]]) -> (Vec<Screened>, Work) {
    let rows = Rows::new(problem);
    let mut vertex = Vertex::start(&rows);
    let mut work = Work::default();
    let cap = 50 * (rows.n + rows.m) + 100;
    let largest = weights
        .iter()
        .flat_map(|w| w.iter())
        .fold(0.0_f64, |a, w| a.max(f64::from(*w)))
        .max(1e-30);
    let mut penalty = PENALTY_START * largest;
    let screened = weights
        .iter()
        .map(|&w| {
            let reported = loop {
                let terms = rows.terms(w, penalty);
                let (end, pivots) = vertex.descend(&rows, &terms, cap);
                work.pivots += pivots;
                if end == End::Capped {
                    // An unfinished descent proves nothing about the rows it leaves violated:
                    // they are charged at the largest weight, so the score cannot undercut
                    // the optimum.
                    work.capped += 1;
                    break PENALTY_MAX * largest;
                }
                if excess(&rows, &vertex.x) <= FEASIBLE || penalty >= PENALTY_MAX * largest {
                    break penalty;
                }
                penalty *= 100.0;
            };
            let x: Vec<f32> = vertex.x.iter().map(|v| *v as f32).collect();
            let terms = rows.terms(w, reported);
            let exact_penalty: f64 = (0..rows.m)
                .filter(|&r| rows.group[r].is_none())
                .map(|r| terms[r].value(rows.output(r, &vertex.x)))
                .sum();
            problem.evaluate(&x, w, exact_penalty)
        })
        .collect();
    (screened, work)
}

/// The worst relative excess of the interval rows at `x`.
fn excess(rows: &Rows, x: &[f64]) -> f64 {
    (0..rows.m)
        .filter(|&r| rows.group[r].is_none())
        .map(|r| {
            let y = rows.output(r, x);
            let (bounds, count, from_below) = rows.bounds[r];
            let below = if from_below { bounds[0] - y } else { 0.0 };
            let above = match (count, from_below) {
                (2, _) | (1, false) => y - bounds[count - 1],
                _ => 0.0,
            };
            below.max(above).max(0.0)
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::DenseF32;
    use crate::backend::screen::RowKind;

    /// A problem from rows `(coefficients, offset, kind)` over the box `[lower, upper]`.
    fn problem(rows: &[(&[f32], f32, RowKind)], lower: &[f32], upper: &[f32]) -> ScreenProblem {
        let n = lower.len();
        let mut k = DenseF32::zeros(rows.len(), n);
        for (r, (a, _, _)) in rows.iter().enumerate() {
            for (c, v) in a.iter().enumerate() {
                k.column_mut(c)[r] = *v;
            }
        }
        ScreenProblem {
            k,
            offset: rows.iter().map(|r| r.1).collect(),
            kinds: rows.iter().map(|r| r.2).collect(),
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            constant_per_hinge_weight: 0.0,
        }
    }

    const HINGE: RowKind = RowKind::Objective { group: 0 };
    const RBM: RowKind = RowKind::Objective { group: 1 };

    fn interval(lo: f32, hi: f32) -> RowKind {
        RowKind::Interval { lo, hi }
    }

    /// `min 3 |x0 - 1| + |x1 + 2|` over `[-1, 1]^2` subject to `x0 + x1 = 0.5` (an equality row,
    /// two coinciding kinks) and a duplicate of it: by hand, x1 = 0.5 - x0 with cost
    /// `3 (1 - x0) + (2.5 - x0)`, falling in x0, so x0 = 1, x1 = -0.5, optimum 1.5.
    #[test]
    fn an_equality_row_and_its_duplicate() {
        let p = problem(
            &[
                (&[1.0, 0.0], -1.0, HINGE),
                (&[0.0, 1.0], 2.0, RBM),
                (&[1.0, 1.0], 0.0, interval(0.5, 0.5)),
                (&[1.0, 1.0], 0.0, interval(0.5, 0.5)),
            ],
            &[-1.0, -1.0],
            &[1.0, 1.0],
        );
        let s = &simplex(&p, &[[3.0, 1.0]])[0];
        assert!((s.objective - 1.5).abs() < 1e-5, "{s:?}");
        assert!(s.violation < 1e-6, "{s:?}");
        assert!(
            (s.x[0] - 1.0).abs() < 1e-5 && (s.x[1] + 0.5).abs() < 1e-5,
            "{s:?}"
        );
    }

    /// One-sided rows both ways: `min |x0 + x1 - 3|` over `[0, 2]^2` with `x0 <= 0.5` (bounded
    /// above only) and `x1 >= 1.2` (below only): the sum can reach 2.5, so the optimum is 0.5.
    /// With the rows' bounds reversed to `x0 >= 1.5` and `x1 <= 0.2` the sum reaches 2.2: 0.8.
    #[test]
    fn one_sided_rows_bound_from_their_side_only() {
        let inf = f32::INFINITY;
        let solve = |r0: RowKind, r1: RowKind| {
            let p = problem(
                &[
                    (&[1.0, 1.0], -3.0, HINGE),
                    (&[1.0, 0.0], 0.0, r0),
                    (&[0.0, 1.0], 0.0, r1),
                ],
                &[0.0, 0.0],
                &[2.0, 2.0],
            );
            simplex(&p, &[[1.0, 0.0]])[0].clone()
        };
        let above = solve(interval(-inf, 0.5), interval(1.2, inf));
        assert!((above.objective - 0.5).abs() < 1e-5, "{above:?}");
        assert!(above.violation < 1e-6);
        let below = solve(interval(1.5, inf), interval(-inf, 0.2));
        assert!((below.objective - 0.8).abs() < 1e-5, "{below:?}");
        assert!(below.violation < 1e-6);
    }

    /// Warm starts change nothing: each weighting of a sequence scores what it scores alone,
    /// and the front's ends are the closed forms. `min w0 |x0 - x1| + w1 |x0 + x1 - 1|` over
    /// `[0, 1]^2`, with `x0 <= 0.3`: hinge-heavy weightings take x0 = x1 (cost `w1 |2 x0 - 1|`,
    /// least at the row, `0.4 w1`); rbm-heavy ones `x0 + x1 = 1` (cost `w0 |2 x0 - 1|`, `0.4 w0`).
    #[test]
    fn warm_starts_equal_cold_starts() {
        let p = problem(
            &[
                (&[1.0, -1.0], 0.0, HINGE),
                (&[1.0, 1.0], -1.0, RBM),
                (&[1.0, 0.0], 0.0, interval(-1.0, 0.3)),
            ],
            &[0.0, 0.0],
            &[1.0, 1.0],
        );
        let weights: Vec<[f32; 2]> = (0..11)
            .map(|k| [1.05 - k as f32 / 10.0, 0.05 + k as f32 / 10.0])
            .collect();
        let warm = simplex(&p, &weights);
        for (w, s) in weights.iter().zip(&warm) {
            let alone = &simplex(&p, &[*w])[0];
            assert!((s.objective - alone.objective).abs() < 1e-6, "{w:?}");
            let closed = 0.4 * f64::from(w[0].min(w[1]));
            assert!((s.objective - closed).abs() < 1e-5, "{w:?}: {s:?}");
        }
    }

    /// An infeasible problem (`x0 >= 2` on `[0, 1]`) ends at the least excess, with the exact
    /// penalty's largest weight on it, so that its score cannot rank with feasible ones.
    #[test]
    fn an_infeasible_problem_carries_its_penalty() {
        let p = problem(
            &[
                (&[1.0], 0.0, HINGE),
                (&[1.0], 0.0, interval(2.0, f32::INFINITY)),
            ],
            &[0.0],
            &[1.0],
        );
        let s = &simplex(&p, &[[1.0, 0.0]])[0];
        assert!((s.x[0] - 1.0).abs() < 1e-6, "{s:?}");
        assert!((s.violation - 0.5).abs() < 1e-6, "{s:?}");
        assert!(s.penalty >= 0.4 * PENALTY_MAX, "{s:?}");
    }
}

//! The vertices of a program: the point on which given rows hold as equalities, with the
//! least-squares multipliers that make it stationary ([`Vertex`]), from an SVD of those rows
//! that a moved program's vertex reuses ([`Lp::vertex_from`]), and the polish of an
//! interior-point optimum to its vertex ([`Lp::polish`]). Also each row's relative violation
//! ([`Lp::violation`]), on the scale the accepted optimum's primal residual uses.

use super::{Lp, Sense};
use std::sync::Arc;

/// The largest relative row violation ([`Lp::violation`]) of a point that counts as feasible
/// where a vertex is concerned: far above a vertex's rounding (1e-14), far below an accepted
/// solve's tolerance ([`ACCEPT`](super::ACCEPT)).
pub const FEASIBLE: f64 = 1e-9;

/// Passes of [`Lp::vertex`]'s projection, each on the residual the last left.
const VERTEX_PASSES: usize = 3;

/// The multiplier over slack above which a row of an interior-point optimum is active at
/// its vertex ([`Lp::polish`]).
pub const CLEAR: f64 = 100.0;

/// Passes of [`Lp::vertex_from`] with a moved program's rows, and the residual that counts
/// as converged.
const NEAR_PASSES: usize = 4;
const NEAR_RESIDUAL: f64 = 1e-13;

/// Rounds of taking broken rows into a polished vertex's active set ([`Lp::polish`]).
const POLISH_ROUNDS: usize = 12;

/// Singular values below this fraction of the largest count as zero in
/// [`Lp::through_active`]: far above rounding, far below the conditioning of a vertex.
const PSEUDO_INVERSE_CUT: f64 = 1e-10;

/// A point on which given rows of an [`Lp`] hold as equalities ([`Lp::vertex`]), and the
/// least-squares multipliers `y` of those rows, scaled to unit largest coefficient, that make
/// it stationary: `c + sum_r y_r a_r / |a_r|_max = 0` to `stationarity` (the largest entry
/// of that residual over the largest cost). At an optimum whose active set is these rows
/// the multipliers of its inequalities are non-negative and `stationarity` is at rounding;
/// a multiplier that turns negative as the program's data move says that a row leaves the
/// active set (the optimum's vertex switches).
#[derive(Debug, Clone)]
pub struct Vertex {
    pub x: Vec<f64>,
    pub multipliers: Vec<f64>,
    pub stationarity: f64,
    /// The SVD the vertex came from, for the vertices of the same rows in moved programs
    /// ([`Lp::vertex_from`]).
    factors: Arc<Factors>,
}

/// The SVD of a vertex's active rows (rows and columns scaled), with the singular triplets
/// above the cut.
#[derive(Debug)]
struct Factors {
    active: Vec<usize>,
    columns: Vec<f64>,
    u: faer::Mat<f64>,
    /// The kept singular values, in the order of `kept`.
    s: Vec<f64>,
    v: faer::Mat<f64>,
    kept: Vec<usize>,
}

impl Lp {
    /// The rows active at the optimum `x` with multipliers `duals`: the equalities, and the
    /// inequalities whose multiplier outweighs their slack once both are scaled by the row's
    /// largest coefficient. An interior-point optimum is strictly complementary, so the two
    /// sets lie orders of magnitude apart.
    pub fn active_rows(&self, x: &[f64], duals: &[f64]) -> Vec<usize> {
        self.rows
            .iter()
            .zip(duals)
            .enumerate()
            .filter(|(_, (row, y))| {
                if row.sense == Sense::Equal {
                    return true;
                }
                let scale = row.scale();
                let slack = (row.rhs - row.times(x)) / scale;
                **y * scale > slack.abs()
            })
            .map(|(i, _)| i)
            .collect()
    }

    /// The point nearest `x` at which the rows `active` hold as equalities,
    /// `x + A^+ (b - A x)` with `A^+` the pseudo-inverse of those rows scaled to unit largest
    /// coefficient: the vertex of a unique, non-degenerate optimum, to rounding, from an
    /// interior-point solution near it; and, with the data of a moved program, where that
    /// vertex has moved to while its active set holds. Directions the rows leave free (a
    /// degenerate or non-unique optimum) keep `x`'s values. `None` if the SVD fails.
    pub fn through_active(&self, active: &[usize], x: &[f64]) -> Option<Vec<f64>> {
        self.vertex(active, x).map(|v| v.x)
    }

    /// [`Self::through_active`], with the multipliers that make the point stationary on the
    /// active rows for this program's objective (see [`Vertex`]), from the same SVD.
    pub fn vertex(&self, active: &[usize], x: &[f64]) -> Option<Vertex> {
        let factors = Arc::new(self.factor(active, x.len())?);
        Some(self.vertex_with(active, x, factors, VERTEX_PASSES))
    }

    /// [`Self::vertex`] of this program's rows `active`, started from `near`, the vertex of the
    /// same rows in a program whose data differ a little (a moved region's): `near`'s SVD
    /// serves as the pseudo-inverse of these rows, each pass of the projection on the residual
    /// the last left, until the rows hold to rounding. A fresh SVD where that does not
    /// converge.
    pub fn vertex_from(&self, active: &[usize], near: &Vertex) -> Option<Vertex> {
        if near.factors.active == active {
            let vertex = self.vertex_with(active, &near.x, near.factors.clone(), NEAR_PASSES);
            let worst = active
                .iter()
                .map(|&i| self.residual(i, &vertex.x))
                .fold(0.0, f64::max);
            if worst <= NEAR_RESIDUAL {
                return Some(vertex);
            }
        }
        self.vertex(active, &near.x)
    }

    /// `|a'x - b|` of row `i`, relative as [`Self::violation`] is.
    fn residual(&self, i: usize, x: &[f64]) -> f64 {
        self.relative_excess(i, x).abs()
    }

    /// `a'x - b` of row `i` over `1 + |b| + sum_j |a_j x_j|` in units of its largest
    /// coefficient.
    fn relative_excess(&self, i: usize, x: &[f64]) -> f64 {
        let row = &self.rows[i];
        let size: f64 = row
            .coefficients
            .iter()
            .map(|&(j, a)| (a * x[j]).abs())
            .sum();
        (row.times(x) - row.rhs) / (row.scale() + row.rhs.abs() + size)
    }

    /// The SVD of the rows `active`, each at unit largest coefficient, and the columns too (the
    /// variables' units differ by orders of magnitude, which would otherwise set the
    /// conditioning).
    fn factor(&self, active: &[usize], n: usize) -> Option<Factors> {
        use faer::Mat;
        let m = active.len();
        let mut columns = vec![0.0_f64; n];
        for &i in active {
            let scale = self.rows[i].scale();
            for &(j, c) in &self.rows[i].coefficients {
                columns[j] = columns[j].max((c / scale).abs());
            }
        }
        let columns: Vec<f64> = columns
            .into_iter()
            .map(|c| if c > 0.0 { c } else { 1.0 })
            .collect();
        let mut a = Mat::<f64>::zeros(m, n);
        for (r, &i) in active.iter().enumerate() {
            let scale = self.rows[i].scale();
            for &(j, c) in &self.rows[i].coefficients {
                a[(r, j)] += c / scale / columns[j];
            }
        }
        let svd = a.thin_svd().ok()?;
        let s = svd.S().column_vector();
        let largest = (0..s.nrows()).fold(0.0_f64, |l, k| l.max(s[k]));
        let kept: Vec<usize> = (0..s.nrows())
            .filter(|&k| s[k] > PSEUDO_INVERSE_CUT * largest)
            .collect();
        Some(Factors {
            active: active.to_vec(),
            columns,
            u: svd.U().to_owned(),
            s: kept.iter().map(|&k| s[k]).collect(),
            v: svd.V().to_owned(),
            kept,
        })
    }

    /// The vertex from `x` by `passes` of the projection with `factors` (see [`Self::vertex`]).
    fn vertex_with(
        &self,
        active: &[usize],
        x: &[f64],
        factors: Arc<Factors>,
        passes: usize,
    ) -> Vertex {
        let (m, n) = (active.len(), x.len());
        let Factors {
            columns,
            u,
            s,
            v,
            kept,
            ..
        } = &*factors;
        let scales: Vec<f64> = active.iter().map(|&i| self.rows[i].scale()).collect();
        // `x + A^+ (b - A x)`, refined on its own residual: the pseudo-inverse of an
        // ill-conditioned set of rows is accurate to the rounding times its condition number,
        // and each pass multiplies the residual by that again.
        let mut moved = x.to_vec();
        for _ in 0..passes {
            let residual: Vec<f64> = active
                .iter()
                .zip(&scales)
                .map(|(&i, scale)| (self.rows[i].rhs - self.rows[i].times(&moved)) / scale)
                .collect();
            for (&k, s) in kept.iter().zip(s) {
                let along = (0..m).map(|r| u[(r, k)] * residual[r]).sum::<f64>() / s;
                for (j, x) in moved.iter_mut().enumerate() {
                    *x += along * v[(j, k)] / columns[j];
                }
            }
        }
        // `A' y = -c` in least squares: `y = -U S^-1 V' c`, over the same singular triplets
        // (in the scaled columns, `c` scales with them), refined on its own residual too.
        let mut multipliers = vec![0.0; m];
        let mut gradient = self.objective.clone();
        for _ in 0..passes.min(2) {
            for (&k, s) in kept.iter().zip(s) {
                let cost = (0..n)
                    .map(|j| v[(j, k)] * gradient[j] / columns[j])
                    .sum::<f64>()
                    / s;
                for (r, y) in multipliers.iter_mut().enumerate() {
                    *y -= cost * u[(r, k)];
                }
            }
            gradient.clone_from(&self.objective);
            for (r, (&i, scale)) in active.iter().zip(&scales).enumerate() {
                for &(j, c) in &self.rows[i].coefficients {
                    gradient[j] += multipliers[r] * c / scale;
                }
            }
        }
        let size = self.objective.iter().fold(1.0_f64, |m, c| m.max(c.abs()));
        let stationarity = gradient.iter().fold(0.0_f64, |m, g| m.max(g.abs())) / size;
        Vertex {
            x: moved,
            multipliers,
            stationarity,
            factors,
        }
    }

    /// The violation of row `i` at `x`, relative to its own scale (as an accepted optimum's
    /// primal residual is measured): `(a'x - b)+` for an inequality, `|a'x - b|` for an
    /// equality, over `1 + |b| + sum_j |a_j x_j|` in units of the row's largest coefficient.
    pub fn violation(&self, i: usize, x: &[f64]) -> f64 {
        let excess = self.relative_excess(i, x);
        match self.rows[i].sense {
            Sense::Equal => excess.abs(),
            Sense::AtMost => excess.max(0.0),
        }
    }

    /// The largest [`Self::violation`] of any row at `x`.
    pub fn largest_violation(&self, x: &[f64]) -> f64 {
        (0..self.rows.len())
            .map(|i| self.violation(i, x))
            .fold(0.0, f64::max)
    }

    /// The vertex of an optimum `x` with multipliers `duals`: the point nearest `x` on which
    /// the rows it is clearly active on hold as equalities ([`Self::vertex`]), with every row
    /// that point would break taken in. An interior point's multiplier over its slack tells
    /// an active row (orders of magnitude above 1) from an inactive one (below); near a
    /// degenerate vertex some rows have both a multiplier and a slack at the square root of
    /// the solver's tolerance, and counting them active would ask rows to hold at once that
    /// cannot (the point would then break some by up to 1e-7). So only rows above [`CLEAR`]
    /// start active; rows the point breaks by more than [`FEASIBLE`] are taken in, and where
    /// the active rows cannot all hold at once, the least clearly active is let go, for a few
    /// rounds. Directions the active rows leave free keep `x`'s values (on a face of optima,
    /// the point is the one nearest `x`). Returns the active rows and the vertex of the round
    /// that broke its rows least: at worst (rows that cannot all hold) a least-squares point
    /// of them, as accurate as the solve itself. `None` if an SVD fails.
    pub fn polish(&self, x: &[f64], duals: &[f64]) -> Option<(Vec<usize>, Vertex)> {
        let clearness = |i: usize| -> f64 {
            let row = &self.rows[i];
            if row.sense == Sense::Equal {
                return f64::INFINITY;
            }
            let scale = row.scale();
            let slack = ((row.rhs - row.times(x)) / scale).abs();
            duals.get(i).map_or(0.0, |y| y * scale) / slack.max(f64::MIN_POSITIVE)
        };
        let mut active: Vec<usize> = (0..self.rows.len())
            .filter(|&i| clearness(i) > CLEAR)
            .collect();
        let mut best: Option<(f64, Vec<usize>, Vertex)> = None;
        for _ in 0..POLISH_ROUNDS {
            let vertex = self.vertex(&active, x)?;
            let broken: Vec<usize> = (0..self.rows.len())
                .filter(|&i| self.violation(i, &vertex.x) > FEASIBLE)
                .collect();
            let worst = broken
                .iter()
                .map(|&i| self.violation(i, &vertex.x))
                .fold(0.0, f64::max);
            let (held, left_out): (Vec<usize>, Vec<usize>) =
                broken.into_iter().partition(|i| active.contains(i));
            let next = if !left_out.is_empty() {
                let mut next = active.clone();
                next.extend(left_out);
                next.sort_unstable();
                Some(next)
            } else if !held.is_empty() {
                let weakest = active
                    .iter()
                    .copied()
                    .filter(|&i| self.rows[i].sense == Sense::AtMost)
                    .min_by(|&a, &b| clearness(a).total_cmp(&clearness(b)));
                weakest.map(|w| active.iter().copied().filter(|&i| i != w).collect())
            } else {
                None
            };
            if best.as_ref().is_none_or(|(b, _, _)| worst < *b) {
                best = Some((worst, active.clone(), vertex));
            }
            match next {
                Some(next) => active = next,
                None => break,
            }
        }
        best.map(|(_, active, vertex)| (active, vertex))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimise::lp::Family;

    /// `n` variables, `m` rows through the point `at` (a degenerate vertex where `m > n`).
    fn through(at: &[f64], m: usize, seed: u64) -> Lp {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut lp = Lp::default();
        for j in 0..at.len() {
            lp.variable(format!("x{j}"), next());
        }
        for i in 0..m {
            let coefficients: Vec<(usize, f64)> = (0..at.len())
                .map(|j| (j, next() * 10f64.powi((j % 4) as i32)))
                .collect();
            let rhs = coefficients.iter().map(|&(j, a)| a * at[j]).sum();
            lp.push(
                Sense::AtMost,
                coefficients,
                rhs,
                Family::Loads,
                format!("row {i}"),
            );
        }
        lp
    }

    #[test]
    fn a_vertex_of_consistent_rows_satisfies_them_to_rounding() {
        let at = [0.3, -1.2, 2.0, 0.7, 0.01];
        for (m, seed) in [(5, 1), (9, 2), (3, 3)] {
            let lp = through(&at, m, seed);
            let active: Vec<usize> = (0..m).collect();
            let start = [1.0, 1.0, 1.0, 1.0, 1.0];
            let vertex = lp.vertex(&active, &start).expect("an SVD");
            let worst = (0..m)
                .map(|i| lp.violation(i, &vertex.x))
                .fold(0.0, f64::max);
            assert!(worst < 1e-13, "m = {m}: {worst:e}");
            if m >= 5 {
                for (x, e) in vertex.x.iter().zip(at) {
                    assert!((x - e).abs() < 1e-10, "{:?}", vertex.x);
                }
            }
        }
    }
}

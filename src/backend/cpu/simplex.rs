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

use crate::backend::screen::{RowKind, ScreenProblem, Screened};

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

/// How an active plane holds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Plane {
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
struct Term {
    kinks: [f64; 2],
    jumps: [f64; 2],
    count: usize,
    base: f64,
}

impl Term {
    fn slope(&self, segment: usize) -> f64 {
        self.base + self.jumps[..segment].iter().sum::<f64>()
    }

    /// The segment `y` is in: the kinks it is above (at a kink counts as below it).
    fn segment(&self, y: f64) -> usize {
        self.kinks[..self.count]
            .iter()
            .filter(|&&k| y > k + AT_KINK * (1.0 + k.abs()))
            .count()
    }

    fn value(&self, y: f64) -> f64 {
        let mut value = self.base * (y - self.kinks[0]);
        for k in 0..self.count {
            value += self.jumps[k] * (y - self.kinks[k]).max(0.0);
        }
        value
    }
}

/// The problem in f64, interval rows divided by their bound magnitude.
struct Rows {
    n: usize,
    m: usize,
    /// Row-major `K`, scaled, and each row's 1-norm.
    k: Vec<f64>,
    norm: Vec<f64>,
    offset: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Objective group of each row, or `None` for an interval row.
    group: Vec<Option<usize>>,
    /// Interval rows' scaled finite bounds, ascending, how many, and whether the first is a
    /// lower bound (a row bounded above only has its one kink as an upper bound).
    bounds: Vec<([f64; 2], usize, bool)>,
}

impl Rows {
    fn new(problem: &ScreenProblem) -> Self {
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

    fn row(&self, r: usize) -> &[f64] {
        &self.k[r * self.n..(r + 1) * self.n]
    }

    fn output(&self, r: usize, x: &[f64]) -> f64 {
        self.offset[r] + dot(self.row(r), x)
    }

    fn terms(&self, weights: [f32; 2], penalty: f64) -> Vec<Term> {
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
fn perturbation(r: usize, k: usize, value: f64) -> f64 {
    let step = ((2 * r + k) as f64 * 0.618_033_988_749_895).fract();
    PERTURBATION * (1.0 + value.abs()) * (1.0 + step)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// The simplex's state between weightings: the vertex, its planes and their inverse.
struct Vertex {
    x: Vec<f64>,
    planes: Vec<Plane>,
    /// `A^-1`, column-major: column `i` is the edge that leaves plane `i`.
    inverse: Vec<f64>,
    since_refactor: usize,
}

/// What ended a descent.
#[derive(Debug, Clone, Copy, PartialEq)]
enum End {
    Optimal,
    Capped,
}

impl Vertex {
    /// The box's point nearest 0, held by its coordinate planes.
    fn start(rows: &Rows) -> Self {
        let n = rows.n;
        let x: Vec<f64> = (0..n)
            .map(|j| 0.0_f64.max(rows.lower[j]).min(rows.upper[j]))
            .collect();
        let planes = (0..n)
            .map(|j| {
                if x[j] == rows.lower[j] {
                    Plane::Lower(j)
                } else if x[j] == rows.upper[j] {
                    Plane::Upper(j)
                } else {
                    Plane::Free(j)
                }
            })
            .collect();
        let mut inverse = vec![0.0; n * n];
        for j in 0..n {
            inverse[j * n + j] = 1.0;
        }
        Self {
            x,
            planes,
            inverse,
            since_refactor: 0,
        }
    }

    fn edge(&self, n: usize, i: usize) -> &[f64] {
        &self.inverse[i * n..(i + 1) * n]
    }

    /// The normal of an active plane.
    fn normal(rows: &Rows, plane: Plane) -> Vec<f64> {
        match plane {
            Plane::Lower(j) | Plane::Upper(j) | Plane::Free(j) => {
                let mut e = vec![0.0; rows.n];
                e[j] = 1.0;
                e
            }
            Plane::Kink(r, _) => rows.row(r).to_vec(),
        }
    }

    /// Recomputes `A^-1` by Gauss-Jordan with partial pivoting; `false` if `A` is singular.
    fn refactor(&mut self, rows: &Rows) -> bool {
        let n = rows.n;
        // Row i of A is plane i's normal; work on [A | I] row-major.
        let mut a: Vec<f64> = self
            .planes
            .iter()
            .flat_map(|p| Self::normal(rows, *p))
            .collect();
        let mut inv = vec![0.0; n * n];
        for i in 0..n {
            inv[i * n + i] = 1.0;
        }
        for c in 0..n {
            let pivot = (c..n)
                .max_by(|&p, &q| a[p * n + c].abs().total_cmp(&a[q * n + c].abs()))
                .unwrap_or(c);
            if a[pivot * n + c].abs() < 1e-300 {
                return false;
            }
            for j in 0..n {
                a.swap(c * n + j, pivot * n + j);
                inv.swap(c * n + j, pivot * n + j);
            }
            let p = a[c * n + c];
            for j in 0..n {
                a[c * n + j] /= p;
                inv[c * n + j] /= p;
            }
            for r in 0..n {
                if r != c {
                    let f = a[r * n + c];
                    if f != 0.0 {
                        for j in 0..n {
                            a[r * n + j] -= f * a[c * n + j];
                            inv[r * n + j] -= f * inv[c * n + j];
                        }
                    }
                }
            }
        }
        // inv is A^-1 row-major; the edges are its columns.
        for i in 0..n {
            for j in 0..n {
                self.inverse[i * n + j] = inv[j * n + i];
            }
        }
        self.since_refactor = 0;
        true
    }

    /// Plane `i` leaves for `entering`, whose normal's product with edge `i` is `pivot`;
    /// `false` where the refactorisation finds the planes dependent (round-off).
    fn exchange(&mut self, rows: &Rows, i: usize, entering: Plane, pivot: f64) -> bool {
        let n = rows.n;
        let normal = Self::normal(rows, entering);
        let edge: Vec<f64> = self.edge(n, i).iter().map(|v| v / pivot).collect();
        for c in 0..n {
            if c != i {
                let f = dot(&normal, self.edge(n, c));
                if f != 0.0 {
                    for (v, e) in self.inverse[c * n..(c + 1) * n].iter_mut().zip(&edge) {
                        *v -= f * e;
                    }
                }
            }
        }
        self.inverse[i * n..(i + 1) * n].copy_from_slice(&edge);
        self.planes[i] = entering;
        self.since_refactor += 1;
        self.since_refactor < REFACTOR || self.refactor(rows)
    }

    /// Descends `F` (the `terms`) from this vertex to a vertex that minimises it, or until
    /// `cap` pivots; returns why it ended and the pivots taken.
    fn descend(&mut self, rows: &Rows, terms: &[Term], cap: usize) -> (End, usize) {
        let (n, m) = (rows.n, rows.m);
        let mut active_row = vec![usize::MAX; m];
        let mut y = vec![0.0; m];
        let mut rate = vec![0.0; m];
        let mut breakpoints: Vec<(f64, f64, usize, usize)> = Vec::new();
        for pivots in 0..cap {
            active_row.fill(usize::MAX);
            for (i, p) in self.planes.iter().enumerate() {
                if let Plane::Kink(r, _) = p {
                    active_row[*r] = i;
                }
            }
            for (r, yr) in y.iter_mut().enumerate() {
                *yr = rows.output(r, &self.x);
            }
            // The gradient of the inactive rows' terms, and each plane's price. A price is
            // zero below the round-off of the sum it comes from (`scale` times the edge's
            // length), so that flat faces (equal weights, coinciding rows) end the descent.
            let mut gradient = vec![0.0; n];
            let mut scale = 0.0;
            for r in 0..m {
                if active_row[r] == usize::MAX {
                    let slope = terms[r].slope(terms[r].segment(y[r]));
                    if slope != 0.0 {
                        for (g, k) in gradient.iter_mut().zip(rows.row(r)) {
                            *g += slope * k;
                        }
                        scale += slope.abs() * rows.norm[r];
                    }
                }
            }
            let mut chosen: Option<(usize, f64, f64)> = None;
            let mut best = 0.0;
            for i in 0..n {
                let edge = self.edge(n, i);
                let price = dot(&gradient, edge);
                let directions: &[f64] = match self.planes[i] {
                    Plane::Lower(j) if rows.lower[j] < rows.upper[j] => &[1.0],
                    Plane::Upper(j) if rows.lower[j] < rows.upper[j] => &[-1.0],
                    Plane::Lower(_) | Plane::Upper(_) => &[],
                    Plane::Free(_) | Plane::Kink(..) => &[1.0, -1.0],
                };
                for &delta in directions {
                    let own = match self.planes[i] {
                        Plane::Kink(r, k) if delta > 0.0 => terms[r].slope(k + 1),
                        Plane::Kink(r, k) => -terms[r].slope(k),
                        _ => 0.0,
                    };
                    let derivative = delta * price + own;
                    let length = dot(edge, edge).sqrt();
                    if derivative >= -ZERO_RATE * (price.abs() + own.abs() + scale * length) {
                        continue;
                    }
                    let steepness = derivative / length;
                    if steepness < best {
                        best = steepness;
                        chosen = Some((i, delta, derivative));
                    }
                }
            }
            let Some((leaving, delta, derivative)) = chosen else {
                return (End::Optimal, pivots);
            };
            let direction: Vec<f64> = self.edge(n, leaving).iter().map(|v| delta * v).collect();
            let size = dot(&direction, &direction).sqrt();
            // The first box face in the way, of the coordinates no other plane holds.
            let mut held = vec![false; n];
            for (i, plane) in self.planes.iter().enumerate() {
                if let (Plane::Lower(j) | Plane::Upper(j) | Plane::Free(j), true) =
                    (*plane, i != leaving)
                {
                    held[j] = true;
                }
            }
            let mut block = (f64::INFINITY, None);
            for (j, &d) in direction.iter().enumerate() {
                if held[j] || d.abs() <= PIVOT * size {
                    continue;
                }
                let (to, plane) = if d > 0.0 {
                    (rows.upper[j], Plane::Upper(j))
                } else {
                    (rows.lower[j], Plane::Lower(j))
                };
                let t = ((to - self.x[j]) / d).max(0.0);
                if t < block.0 {
                    block = (t, Some((plane, d)));
                }
            }
            // The kinks crossed before it, in order.
            breakpoints.clear();
            let leaving_row = match self.planes[leaving] {
                Plane::Kink(r, k) => Some((r, k)),
                _ => None,
            };
            for r in 0..m {
                let held = active_row[r];
                if held != usize::MAX && held != leaving {
                    continue;
                }
                rate[r] = dot(rows.row(r), &direction);
                if rate[r].abs() <= PIVOT * rows.norm[r] * size {
                    continue;
                }
                let term = &terms[r];
                let segment = match leaving_row {
                    Some((lr, k)) if lr == r => k + usize::from(rate[r] > 0.0),
                    _ => term.segment(y[r]),
                };
                // The kinks ahead in the direction of travel, nearest first (at most two).
                let (forward, backward) = (segment..term.count, (0..segment).rev());
                let ahead: &mut dyn Iterator<Item = usize> = if rate[r] > 0.0 {
                    &mut forward.into_iter()
                } else {
                    &mut backward.into_iter()
                };
                for k in ahead {
                    let t = ((term.kinks[k] - y[r]) / rate[r]).max(0.0);
                    if t > block.0 {
                        break;
                    }
                    breakpoints.push((t, term.jumps[k] * rate[r].abs(), r, k));
                }
            }
            breakpoints.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
            let mut slope = derivative;
            let mut entering = None;
            for &(t, jump, r, k) in &breakpoints {
                slope += jump;
                if slope >= -ZERO_RATE * jump {
                    entering = Some((t, Plane::Kink(r, k), rate[r] * delta));
                    break;
                }
            }
            let (t, plane, pivot) = match (entering, block) {
                (Some(e), _) => e,
                (None, (t, Some((plane, d)))) => (t, plane, d * delta),
                // Only an infinite box lets an edge run without end.
                (None, (_, None)) => return (End::Capped, pivots),
            };
            for (x, d) in self.x.iter_mut().zip(&direction) {
                *x += t * d;
            }
            if let Plane::Lower(j) | Plane::Upper(j) = plane {
                self.x[j] = if matches!(plane, Plane::Lower(_)) {
                    rows.lower[j]
                } else {
                    rows.upper[j]
                };
            }
            if !self.exchange(rows, leaving, plane, pivot) {
                return (End::Capped, pivots + 1);
            }
        }
        (End::Capped, cap)
    }
}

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

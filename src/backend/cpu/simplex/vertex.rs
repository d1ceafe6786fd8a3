//! The simplex's vertex and its descent (module docs of [`super`]): the active planes and
//! their inverse, refactored every [`REFACTOR`](super::REFACTOR) exchanges, and the descent
//! along the steepest edge to the first kink or box face where the slope turns.

use super::rows::{Plane, Rows, Term, dot};
use super::{PIVOT, REFACTOR, ZERO_RATE};

/// The simplex's state between weightings: the vertex, its planes and their inverse.
pub(super) struct Vertex {
    pub(super) x: Vec<f64>,
    pub(super) planes: Vec<Plane>,
    /// `A^-1`, column-major: column `i` is the edge that leaves plane `i`.
    pub(super) inverse: Vec<f64>,
    since_refactor: usize,
}

/// What ended a descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    Optimal,
    Capped,
}

impl Vertex {
    /// The box's point nearest 0, held by its coordinate planes.
    pub(super) fn start(rows: &Rows) -> Self {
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

    pub(super) fn edge(&self, n: usize, i: usize) -> &[f64] {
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
    pub(super) fn descend(&mut self, rows: &Rows, terms: &[Term], cap: usize) -> (End, usize) {
        let (n, m) = (rows.n, rows.m);
        let mut scratch = Scratch {
            active_row: vec![usize::MAX; m],
            y: vec![0.0; m],
            rate: vec![0.0; m],
            breakpoints: Vec::new(),
        };
        for pivots in 0..cap {
            scratch.active_row.fill(usize::MAX);
            for (i, p) in self.planes.iter().enumerate() {
                if let Plane::Kink(r, _) = p {
                    scratch.active_row[*r] = i;
                }
            }
            for (r, yr) in scratch.y.iter_mut().enumerate() {
                *yr = rows.output(r, &self.x);
            }
            let (gradient, scale) = inactive_gradient(rows, terms, &scratch);
            let Some((leaving, delta, derivative)) =
                self.steepest_edge(rows, terms, &gradient, scale)
            else {
                return (End::Optimal, pivots);
            };
            let direction: Vec<f64> = self.edge(n, leaving).iter().map(|v| delta * v).collect();
            let size = dot(&direction, &direction).sqrt();
            let edge = Edge {
                leaving,
                direction,
                size,
            };
            let block = self.first_box_face(rows, &edge);
            self.kinks_ahead(rows, terms, &mut scratch, &edge, block.0);
            let mut slope = derivative;
            let mut entering = None;
            for &(t, jump, r, k) in &scratch.breakpoints {
                slope += jump;
                if slope >= -ZERO_RATE * jump {
                    entering = Some((t, Plane::Kink(r, k), scratch.rate[r] * delta));
                    break;
                }
            }
            let (t, plane, pivot) = match (entering, block) {
                (Some(e), _) => e,
                (None, (t, Some((plane, d)))) => (t, plane, d * delta),
                // Only an infinite box lets an edge run without end.
                (None, (_, None)) => return (End::Capped, pivots),
            };
            for (x, d) in self.x.iter_mut().zip(&edge.direction) {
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

    /// The edge of steepest descent, as `(plane leaving, direction's sign, derivative)`: of
    /// every plane's edges the way it may leave (both ways for a free or kink plane), the one
    /// whose derivative (the inactive rows' `gradient` along it, plus a kink's own slope)
    /// over its length is the most negative; `None` where none descends beyond round-off.
    fn steepest_edge(
        &self,
        rows: &Rows,
        terms: &[Term],
        gradient: &[f64],
        scale: f64,
    ) -> Option<(usize, f64, f64)> {
        let n = rows.n;
        let mut chosen: Option<(usize, f64, f64)> = None;
        let mut best = 0.0;
        for i in 0..n {
            let edge = self.edge(n, i);
            let price = dot(gradient, edge);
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
        chosen
    }

    /// The first box face in the way along `edge`, of the coordinates no other plane holds:
    /// its step, and the plane with the direction's component across it.
    fn first_box_face(&self, rows: &Rows, edge: &Edge) -> (f64, Option<(Plane, f64)>) {
        let mut held = vec![false; rows.n];
        for (i, plane) in self.planes.iter().enumerate() {
            if let (Plane::Lower(j) | Plane::Upper(j) | Plane::Free(j), true) =
                (*plane, i != edge.leaving)
            {
                held[j] = true;
            }
        }
        let mut block = (f64::INFINITY, None);
        for (j, &d) in edge.direction.iter().enumerate() {
            if held[j] || d.abs() <= PIVOT * edge.size {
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
        block
    }

    /// The kinks `edge` crosses before the step `block`, in order, into
    /// `scratch.breakpoints` as `(step, jump in the slope, row, kink)`, with the rows' rates
    /// along it in `scratch.rate`.
    fn kinks_ahead(
        &self,
        rows: &Rows,
        terms: &[Term],
        scratch: &mut Scratch,
        edge: &Edge,
        block: f64,
    ) {
        let Scratch {
            active_row,
            y,
            rate,
            breakpoints,
        } = scratch;
        breakpoints.clear();
        let leaving_row = match self.planes[edge.leaving] {
            Plane::Kink(r, k) => Some((r, k)),
            _ => None,
        };
        for r in 0..rows.m {
            let held = active_row[r];
            if held != usize::MAX && held != edge.leaving {
                continue;
            }
            rate[r] = dot(rows.row(r), &edge.direction);
            if rate[r].abs() <= PIVOT * rows.norm[r] * edge.size {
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
                if t > block {
                    break;
                }
                breakpoints.push((t, term.jumps[k] * rate[r].abs(), r, k));
            }
        }
        breakpoints.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    }
}

/// A descent's buffers, kept across its pivots: each row's active plane (or `usize::MAX`),
/// output and rate along the edge, and the kinks crossed.
struct Scratch {
    active_row: Vec<usize>,
    y: Vec<f64>,
    rate: Vec<f64>,
    breakpoints: Vec<(f64, f64, usize, usize)>,
}

/// The edge a descent takes: the plane that leaves, and the direction (the sign applied).
struct Edge {
    leaving: usize,
    direction: Vec<f64>,
    size: f64,
}

/// The gradient of the inactive rows' terms at `scratch.y`, and the scale of its round-off.
/// A price is zero below the round-off of the sum it comes from (`scale` times the edge's
/// length), so that flat faces (equal weights, coinciding rows) end the descent.
fn inactive_gradient(rows: &Rows, terms: &[Term], scratch: &Scratch) -> (Vec<f64>, f64) {
    let mut gradient = vec![0.0; rows.n];
    let mut scale = 0.0;
    for (r, term) in terms.iter().enumerate().take(rows.m) {
        if scratch.active_row[r] == usize::MAX {
            let slope = term.slope(term.segment(scratch.y[r]));
            if slope != 0.0 {
                for (g, k) in gradient.iter_mut().zip(rows.row(r)) {
                    *g += slope * k;
                }
                scale += slope.abs() * rows.norm[r];
            }
        }
    }
    (gradient, scale)
}

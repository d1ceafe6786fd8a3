//! The exact LP engine: a simplex method in the variables' own space that keeps its basis
//! between solves (issue 33, item 1).
//!
//! **Why this form.** Every program of the optimiser has few variables and many rows: the
//! paper study's HQ program 180 x 778, MLA 86 x 360, a GLA bound 293 x 4156 with dense load
//! rows. A vertex of `min c'x` subject to `a_i'x <= b_i` (and equalities) is `n` active rows
//! whose matrix `B` (`n x n`) is regular; the method keeps `B^-1` dense and updates it by a
//! rank-one change per pivot (refactored every [`REFACTOR`] pivots by faer's LU), so a pivot
//! costs `O(n^2 + nnz(A))` and no `m`-sized basis is ever formed. This is the dual simplex of
//! the standard form written on the rows (Goldfarb and Idnani's view of the active set).
//! For `c + B'y = 0`:
//!
//! - **Dual phase** (`y >= 0` on the active inequalities: dual feasible): the violated row
//!   `r` of the largest `violation^2 / w_r` enters, `w_r = 1 + |B^-T a_r|^2` the dual
//!   steepest-edge weight (Forrest and Goldfarb's recurrence keeps every row's weight at
//!   `O(nnz(A) + n^2)` a pivot; with the violation over the row's norm instead, GLA's first
//!   round took 70,000-117,000 pivots, with the weights 9,200). With `d = B^-T a_r` the
//!   multipliers move as `y - t d`, and the slot `q` of the smallest `y_q / d_q` over
//!   `d_q > 0` leaves (Harris' two-pass test, the largest `d_q` among the near-ties). No
//!   candidate: the dual is unbounded, so the program is infeasible.
//! - **Primal phase** (every row met: primal feasible): the active inequality of the most
//!   negative `y_q` (over the edge's length) leaves, the point moves along the edge
//!   `-B^-1 e_q` to the first row in the way, which enters.
//!
//! Both phases end in the same replacement of a slot, whose effect on `B^-1`, `x` and `y` is
//! one formula (`replace`). An equality row enters when violated and never leaves: its
//! multiplier is free.
//!
//! **Starts.** A cold start puts each variable on one of its own bound rows (C_defl's budgets
//! bound every downwash), the side its cost pulls it to, or where it has none on an artificial
//! box face `|x_j| <= M` ([`BOX`] times the problem's scale): a dual-feasible diagonal basis.
//! A box face still active with a positive multiplier at the end means the program is
//! unbounded within the box: `M` grows a thousandfold up to [`BOX_MAX`], then the program is
//! reported unbounded. [`Simplex::start_from`] instead takes a basis from an interior-point
//! optimum (a crossover). Warm starts keep the basis:
//! - new rows (GLA's cutting planes) and new bounds (the epsilon constraint) leave it dual
//!   feasible: the dual phase continues from it;
//! - new costs (the front's next weighting, HQ's tie-break) leave it primal feasible: the
//!   primal phase continues from it;
//! - where neither holds (new costs and bounds at once, or a crossover's basis), the shift
//!   below makes it dual feasible and both phases run.
//!
//! **Degeneracy.** The programs are degenerate by construction (every load row of the
//! envelope's flight point is on its bound at zero downwash; the two wings' hinge rows
//! coincide; most GLA variables carry no cost). The dual phase therefore runs on multipliers
//! raised to a small random positive amount ([`PERTURBATION`] of the costs' scale, the same as
//! a shift of the costs that keeps the basis), so that no multiplier is zero by construction;
//! the true costs are then restored and the primal phase removes what the shift moved.
//! After [`DEGENERATE_RUN`] pivots in a row that do not move, the primal phase takes Bland's
//! smallest-index rule, which cannot cycle.
//!
//! **Checks.** At the end `x` and `y` are recomputed from `B^-1` (refactored by faer's LU when
//! due or when the basis rows' residual shows drift); a violation or a negative multiplier
//! that appears then sends the method round again. What it returns is a vertex and its active
//! set, with the multiplier of every row; [`super::lp::LpSolver`] checks it like clarabel's
//! optimum and falls back to clarabel where this engine fails.
//!
//! The engine holds its own copy of the rows (scaled to unit largest coefficient), so that it
//! depends on nothing above it.

mod basis;
mod phases;
mod start;

/// Pivots between refactorisations of `B^-1`.
const REFACTOR: usize = 64;
/// The artificial box's half-width, times the problem's scale (its largest bound, at least 1).
const BOX: f64 = 1e6;
/// The largest half-width before the program counts as unbounded, times its scale.
const BOX_MAX: f64 = 1e15;
/// A row counts as met when its violation is at most this, relative to `1 + |b|` (rows of
/// unit largest coefficient).
const PRIMAL_TOLERANCE: f64 = 1e-10;
/// A multiplier counts as non-negative above minus this times the costs' scale.
const DUAL_TOLERANCE: f64 = 1e-10;
/// The dual phase's multiplier shift, times the costs' scale.
const PERTURBATION: f64 = 1e-7;
/// The smallest pivot element (of `d` in the dual phase, of a row's rate in the primal phase)
/// relative to the largest candidate's.
const PIVOT_TOLERANCE: f64 = 1e-9;
/// The relative slack up to which a row without multiplier is a candidate for the basis of a
/// crossover ([`Simplex::start_from`]).
const CROSSOVER_SLACK: f64 = 1e-6;
/// The residual of the basis rows (relative to `1 + |h|`) above which `B^-1` is refactored
/// before a solve's end.
const DRIFT: f64 = 1e-12;
/// Pivots in a row without progress after which the primal phase takes Bland's rule.
const DEGENERATE_RUN: usize = 50;
/// An LU pivot of `B` below this fraction of the largest makes the basis singular.
const SINGULAR: f64 = 1e-13;

/// One of the constraints a basis slot can hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Constraint {
    /// Row `i` of the program.
    Row(usize),
    /// Variable `j`'s artificial box face.
    Box(usize),
}

/// An active constraint: `sign a'x <= sign b` (an equality's orientation is the side it was
/// violated on when it entered).
#[derive(Debug, Clone, Copy)]
struct Slot {
    constraint: Constraint,
    sign: f64,
}

/// A program row scaled to unit largest coefficient.
#[derive(Debug, Clone)]
struct ScaledRow {
    coefficients: Vec<(usize, f64)>,
    rhs: f64,
    equal: bool,
    /// The factor the program's row was divided by.
    scale: f64,
}

/// One row as the caller holds it: `a'x = b` (`equal`) or `a'x <= b`.
#[derive(Debug, Clone, Copy)]
pub struct RowRef<'a> {
    pub coefficients: &'a [(usize, f64)],
    pub rhs: f64,
    pub equal: bool,
}

impl ScaledRow {
    fn new(row: RowRef) -> Self {
        let scale = row
            .coefficients
            .iter()
            .fold(0.0_f64, |m, (_, a)| m.max(a.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let coefficients: Vec<(usize, f64)> = row
            .coefficients
            .iter()
            .map(|&(j, a)| (j, a / scale))
            .collect();
        Self {
            coefficients,
            rhs: row.rhs / scale,
            equal: row.equal,
            scale,
        }
    }

    fn times(&self, x: &[f64]) -> f64 {
        self.coefficients.iter().map(|&(j, a)| a * x[j]).sum()
    }
}

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    Optimal,
    Infeasible,
    Unbounded,
    /// The engine gave up: a singular basis, or the pivot cap.
    Failed(String),
}

/// The vertex a solve ended at.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub ending: Ending,
    pub x: Vec<f64>,
    /// The multiplier of every program row in its own units (`y_i >= 0` for `AtMost`):
    /// `c + sum_i y_i a_i = 0`.
    pub duals: Vec<f64>,
    /// Pivots of this solve (both phases).
    pub pivots: usize,
    /// Whether the solve started from the basis of the last.
    pub warm: bool,
}

/// The engine's state: the program, scaled, and the basis it ended at.
#[derive(Debug, Clone)]
pub struct Simplex {
    n: usize,
    rows: Vec<ScaledRow>,
    cost: Vec<f64>,
    /// The costs the multipliers `y` belong to (the true costs or the dual phase's shifted
    /// ones).
    working_cost: Vec<f64>,
    half_width: f64,
    scale: f64,
    slots: Vec<Slot>,
    /// `B^-1`, row-major: `inverse[j * n + s]` is variable `j`'s entry for slot `s`.
    inverse: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// `a_i'x` of every scaled row.
    activity: Vec<f64>,
    /// The slot each row holds, if any.
    slot_of_row: Vec<Option<usize>>,
    /// Whether each variable's box face is in the basis.
    boxed: Vec<bool>,
    /// Dual steepest-edge weights of the rows outside the basis: `1 + |B^-T a_r|^2`, the
    /// squared length of the multipliers' edge when row `r` enters (updated per pivot by
    /// Forrest and Goldfarb's recurrence).
    weights: Vec<f64>,
    since_refactor: usize,
    has_basis: bool,
    random: u64,
}

impl Simplex {
    /// The program `min cost'x` over `rows`.
    pub fn new<'a>(cost: &[f64], rows: impl IntoIterator<Item = RowRef<'a>>) -> Self {
        let n = cost.len();
        let mut simplex = Self {
            n,
            rows: Vec::new(),
            cost: cost.to_vec(),
            working_cost: cost.to_vec(),
            half_width: 0.0,
            scale: 1.0,
            slots: Vec::new(),
            inverse: Vec::new(),
            x: vec![0.0; n],
            y: vec![0.0; n],
            activity: Vec::new(),
            slot_of_row: Vec::new(),
            boxed: vec![false; n],
            weights: Vec::new(),
            since_refactor: 0,
            has_basis: false,
            random: 0x9e37_79b9_7f4a_7c15,
        };
        simplex.add_rows(rows);
        simplex
    }

    /// Appends rows (the program's next rows, in order).
    pub fn add_rows<'a>(&mut self, rows: impl IntoIterator<Item = RowRef<'a>>) {
        for row in rows {
            let scaled = ScaledRow::new(row);
            self.scale = self.scale.max(scaled.rhs.abs());
            self.activity.push(scaled.times(&self.x));
            let weight = if self.has_basis {
                1.0 + self
                    .transformed(&scaled.coefficients)
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
            } else {
                1.0
            };
            self.weights.push(weight);
            self.rows.push(scaled);
            self.slot_of_row.push(None);
        }
    }

    /// Replaces the costs; the basis stays (primal feasible if it was).
    pub fn set_objective(&mut self, cost: &[f64]) {
        self.cost.copy_from_slice(cost);
        self.working_cost.copy_from_slice(cost);
        if self.has_basis {
            self.recompute_multipliers();
        }
    }

    /// Replaces the bound of row `i` (in the program's units); the basis stays (dual feasible
    /// if it was).
    pub fn set_rhs(&mut self, i: usize, rhs: f64) {
        let row = &mut self.rows[i];
        row.rhs = rhs / row.scale;
        self.scale = self.scale.max(row.rhs.abs());
        if self.has_basis && self.slot_of_row[i].is_some() {
            // The vertex moves with the bound.
            self.recompute_point();
        }
    }

    fn next_random(&mut self) -> f64 {
        self.random ^= self.random << 13;
        self.random ^= self.random >> 7;
        self.random ^= self.random << 17;
        (self.random >> 11) as f64 / (1u64 << 53) as f64
    }

    fn cost_scale(&self) -> f64 {
        self.cost.iter().fold(1e-300_f64, |m, c| m.max(c.abs()))
    }

    /// Whether the engine holds a basis to start from.
    pub fn has_basis(&self) -> bool {
        self.has_basis
    }

    /// Solves from the basis of the last solve (or cold), to at most `cap` pivots.
    pub fn solve(&mut self) -> Outcome {
        let cap = 50 * (self.n + self.rows.len()) + 1000;
        let mut pivots = 0;
        let warm = self.has_basis;
        if !warm || !self.settle() {
            self.cold_start();
        }
        let ending = self.run(&mut pivots, cap);
        let mut duals = vec![0.0; self.rows.len()];
        for (s, slot) in self.slots.iter().enumerate() {
            if let Constraint::Row(i) = slot.constraint {
                duals[i] = slot.sign * self.y[s] / self.rows[i].scale;
            }
        }
        if ending != Ending::Optimal {
            // A failed or infeasible end leaves no basis worth keeping.
            self.has_basis = false;
        }
        Outcome {
            ending,
            x: self.x.clone(),
            duals,
            pivots,
            warm,
        }
    }

    fn run(&mut self, pivots: &mut usize, cap: usize) -> Ending {
        // A basis neither primal nor dual feasible (new costs and new bounds at once) needs no
        // cold start: `perturb` raises its negative multipliers to small positive ones, which
        // is a shift of the costs, the dual phase meets every row under the shifted costs, and
        // the primal phase removes the shift.
        for _ in 0..8 {
            let step = if self.most_violated().is_some() {
                self.perturb();
                let met = self.dual_phase(pivots, cap);
                self.restore_costs();
                match met {
                    Ok(true) => self.primal_phase(pivots, cap),
                    Ok(false) => return Ending::Infeasible,
                    Err(why) => return Ending::Failed(why),
                }
            } else {
                self.primal_phase(pivots, cap)
            };
            match step {
                Ok(true) => {}
                Ok(false) => return Ending::Unbounded,
                Err(why) => return Ending::Failed(why),
            }
            if !self.settle() {
                return Ending::Failed("a singular basis".into());
            }
            if self.most_violated().is_some() || !self.dual_feasible() {
                continue;
            }
            // A box face that still carries a multiplier: the optimum lies beyond the box.
            let tolerance = DUAL_TOLERANCE * self.cost_scale();
            let boxed = self
                .slots
                .iter()
                .zip(&self.y)
                .any(|(s, &y)| matches!(s.constraint, Constraint::Box(_)) && y > tolerance);
            if !boxed {
                return Ending::Optimal;
            }
            if self.half_width >= BOX_MAX * self.scale.max(1.0) {
                return Ending::Unbounded;
            }
            self.half_width *= 1e3;
            self.recompute_point();
        }
        Ending::Failed("no stable optimum after eight rounds of checks".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_most(coefficients: &[(usize, f64)], rhs: f64) -> RowRef<'_> {
        RowRef {
            coefficients,
            rhs,
            equal: false,
        }
    }

    /// A program whose optimum is known in closed form: `min -x - y` over the square
    /// `|x|, |y| <= 1` cut by `x + y <= 1.5`: the optimum -1.5 on the edge `x + y = 1.5`.
    #[test]
    fn a_cut_square_ends_on_its_cut() {
        let rows = [
            at_most(&[(0, 1.0)], 1.0),
            at_most(&[(0, -1.0)], 1.0),
            at_most(&[(1, 1.0)], 1.0),
            at_most(&[(1, -1.0)], 1.0),
            at_most(&[(0, 1.0), (1, 1.0)], 1.5),
        ];
        let mut simplex = Simplex::new(&[-1.0, -1.0], rows);
        let outcome = simplex.solve();
        assert_eq!(outcome.ending, Ending::Optimal);
        let value = -outcome.x[0] - outcome.x[1];
        assert!((value + 1.5).abs() < 1e-12, "{value}");
        // The cut's multiplier is the objective's rate: d(-1.5 - t)/dt = -1.
        assert!((outcome.duals[4] - 1.0).abs() < 1e-9, "{:?}", outcome.duals);
        // A new cut `x <= 0.25` is taken from that basis: the optimum -1.25 at (0.25, 1).
        simplex.add_rows([at_most(&[(0, 1.0)], 0.25)]);
        let outcome = simplex.solve();
        assert!(outcome.warm);
        assert_eq!(outcome.ending, Ending::Optimal);
        assert!((outcome.x[0] - 0.25).abs() < 1e-12 && (outcome.x[1] - 1.0).abs() < 1e-12);
        // New costs `min x - y` from the same basis: (-1, 1).
        simplex.set_objective(&[1.0, -1.0]);
        let outcome = simplex.solve();
        assert_eq!(outcome.ending, Ending::Optimal);
        assert!((outcome.x[0] + 1.0).abs() < 1e-12 && (outcome.x[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_empty_program_is_infeasible_and_an_open_one_unbounded() {
        let empty = [at_most(&[(0, 1.0)], -1.0), at_most(&[(0, -1.0)], -1.0)];
        assert_eq!(
            Simplex::new(&[1.0], empty).solve().ending,
            Ending::Infeasible
        );
        let open = [at_most(&[(0, 1.0)], 1.0)];
        assert_eq!(Simplex::new(&[1.0], open).solve().ending, Ending::Unbounded);
    }
}

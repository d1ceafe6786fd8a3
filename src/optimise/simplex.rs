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

    /// A dual-feasible diagonal basis: each variable on one of its own bound rows (the budgets
    /// of C_defl bound every downwash), the side its cost pulls it to (either side, the nearer
    /// to zero, where it carries no cost), or on the artificial box where it has no such row.
    fn cold_start(&mut self) {
        let n = self.n;
        self.half_width = BOX * self.scale.max(1.0);
        for slot in &mut self.slot_of_row {
            *slot = None;
        }
        // The tightest bound row on each side of each variable: (row, bound).
        let mut upper: Vec<Option<(usize, f64)>> = vec![None; n];
        let mut lower: Vec<Option<(usize, f64)>> = vec![None; n];
        let mut fixed: Vec<Option<usize>> = vec![None; n];
        for (i, row) in self.rows.iter().enumerate() {
            let [(j, a)] = row.coefficients[..] else {
                continue;
            };
            if a == 0.0 {
                continue;
            }
            let bound = row.rhs / a;
            if row.equal {
                fixed[j] = Some(i);
            } else if a > 0.0 {
                if upper[j].is_none_or(|(_, b)| bound < b) {
                    upper[j] = Some((i, bound));
                }
            } else if lower[j].is_none_or(|(_, b)| bound > b) {
                lower[j] = Some((i, bound));
            }
        }
        self.boxed = vec![false; n];
        self.slots = (0..n)
            .map(|j| {
                let cost = self.cost[j];
                let row = |side: Option<(usize, f64)>| {
                    side.map(|(i, _)| Slot {
                        constraint: Constraint::Row(i),
                        sign: 1.0,
                    })
                };
                let chosen = if let Some(i) = fixed[j] {
                    Some(Slot {
                        constraint: Constraint::Row(i),
                        sign: 1.0,
                    })
                } else if cost < 0.0 {
                    row(upper[j])
                } else if cost > 0.0 {
                    row(lower[j])
                } else {
                    match (upper[j], lower[j]) {
                        (Some(u), Some(l)) => row(Some(if u.1.abs() <= l.1.abs() { u } else { l })),
                        (u, l) => row(u.or(l)),
                    }
                };
                chosen.unwrap_or(Slot {
                    constraint: Constraint::Box(j),
                    sign: if cost < 0.0 { 1.0 } else { -1.0 },
                })
            })
            .collect();
        self.index_slots();
        self.has_basis = true;
        let refactored = self.refactor();
        self.reset_weights();
        if !refactored {
            // Cannot happen for a diagonal of non-zero entries; the box is the fallback.
            self.slots = (0..n)
                .map(|j| Slot {
                    constraint: Constraint::Box(j),
                    sign: if self.cost[j] < 0.0 { 1.0 } else { -1.0 },
                })
                .collect();
            self.slot_of_row.iter_mut().for_each(|s| *s = None);
            self.boxed = vec![true; n];
            for j in 0..n {
                self.inverse[j * n + j] = self.slots[j].sign;
            }
            self.recompute_point();
            self.recompute_multipliers();
            self.reset_weights();
        }
    }

    /// Exact weights for a diagonal basis (a cold start): `B^-T a_r` is `a_r` divided by
    /// the diagonal.
    fn reset_weights(&mut self) {
        let n = self.n;
        for (weight, row) in self.weights.iter_mut().zip(&self.rows) {
            *weight = 1.0
                + row
                    .coefficients
                    .iter()
                    .map(|&(j, a)| (a * self.inverse[j * n + j]).powi(2))
                    .sum::<f64>();
        }
    }

    /// A basis from an interior-point optimum `x` with multipliers `duals` (a crossover): the
    /// rows with the largest multipliers, then the rows nearest to binding, as many linearly
    /// independent ones as there are variables (Gram-Schmidt on the scaled rows). The basis
    /// need be neither primal nor dual feasible: [`Self::solve`] goes on from it.
    pub fn start_from(&mut self, x: &[f64], duals: &[f64]) {
        let n = self.n;
        let m = self.rows.len();
        let mut order: Vec<(f64, f64, usize)> = (0..m)
            .map(|i| {
                let row = &self.rows[i];
                let multiplier = duals.get(i).map_or(0.0, |y| y.abs() * row.scale);
                let slack = (row.rhs - row.times(x)).abs() / (1.0 + row.rhs.abs());
                (multiplier, slack, i)
            })
            .collect();
        // Multipliers first (largest first), then slack (least first).
        order.sort_by(|a, b| {
            let key = |t: &(f64, f64, usize)| if t.0 > 1e-9 { -t.0 } else { t.1 };
            let group = |t: &(f64, f64, usize)| u8::from(t.0 <= 1e-9);
            group(a).cmp(&group(b)).then(key(a).total_cmp(&key(b)))
        });
        let mut basis: Vec<Vec<f64>> = Vec::with_capacity(n);
        let mut chosen: Vec<usize> = Vec::with_capacity(n);
        for &(multiplier, slack, i) in &order {
            // Rows far from binding would put the vertex far from `x`: box faces do better.
            if chosen.len() == n || (multiplier <= 1e-9 && slack > CROSSOVER_SLACK) {
                break;
            }
            let mut r = vec![0.0; n];
            for &(j, a) in &self.rows[i].coefficients {
                r[j] += a;
            }
            let before = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            for _ in 0..2 {
                for q in &basis {
                    let p: f64 = q.iter().zip(&r).map(|(a, b)| a * b).sum();
                    r.iter_mut().zip(q).for_each(|(v, a)| *v -= p * a);
                }
            }
            let after = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if after > 1e-7 * before {
                r.iter_mut().for_each(|v| *v /= after);
                basis.push(r);
                chosen.push(i);
            }
        }
        self.half_width = BOX * self.scale.max(1.0);
        self.slot_of_row.iter_mut().for_each(|s| *s = None);
        self.boxed = vec![false; n];
        self.slots = chosen
            .iter()
            .map(|&i| Slot {
                constraint: Constraint::Row(i),
                sign: 1.0,
            })
            .collect();
        // Coordinates the rows leave free take box faces (towards the point's side).
        for j in 0..n {
            if self.slots.len() == n {
                break;
            }
            let mut r = vec![0.0; n];
            r[j] = 1.0;
            for q in &basis {
                let p = q[j];
                r.iter_mut().zip(q).for_each(|(v, a)| *v -= p * a);
            }
            let after = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if after > 1e-7 {
                r.iter_mut().for_each(|v| *v /= after);
                basis.push(r);
                self.slots.push(Slot {
                    constraint: Constraint::Box(j),
                    sign: if x[j] < 0.0 { -1.0 } else { 1.0 },
                });
            }
        }
        self.index_slots();
        self.has_basis = self.slots.len() == n && self.refactor();
        if self.has_basis {
            for i in (0..m).filter(|&i| self.slot_of_row[i].is_none()) {
                let d = self.transformed(&self.rows[i].coefficients);
                self.weights[i] = 1.0 + d.iter().map(|v| v * v).sum::<f64>();
            }
        }
    }

    /// `slot_of_row` and `boxed` from `slots`, the working costs reset and `B^-1` cleared for
    /// the refactorisation of a new basis.
    fn index_slots(&mut self) {
        for (s, slot) in self.slots.iter().enumerate() {
            match slot.constraint {
                Constraint::Row(i) => self.slot_of_row[i] = Some(s),
                Constraint::Box(j) => self.boxed[j] = true,
            }
        }
        self.working_cost.copy_from_slice(&self.cost);
        self.inverse = vec![0.0; self.n * self.n];
    }

    /// Whether the engine holds a basis to start from.
    pub fn has_basis(&self) -> bool {
        self.has_basis
    }

    /// `sign a` of a constraint, as `(index, coefficient)` pairs, and its bound `sign b`.
    fn normal(&self, slot: Slot) -> (Vec<(usize, f64)>, f64) {
        match slot.constraint {
            Constraint::Row(i) => {
                let row = &self.rows[i];
                (
                    row.coefficients
                        .iter()
                        .map(|&(j, a)| (j, slot.sign * a))
                        .collect(),
                    slot.sign * row.rhs,
                )
            }
            Constraint::Box(j) => (vec![(j, slot.sign)], self.half_width),
        }
    }

    fn bound(&self, slot: Slot) -> f64 {
        match slot.constraint {
            Constraint::Row(i) => slot.sign * self.rows[i].rhs,
            Constraint::Box(_) => self.half_width,
        }
    }

    /// `x = B^-1 h` and every row's activity.
    fn recompute_point(&mut self) {
        let n = self.n;
        let h: Vec<f64> = self.slots.iter().map(|&s| self.bound(s)).collect();
        for j in 0..n {
            let row = &self.inverse[j * n..(j + 1) * n];
            self.x[j] = row.iter().zip(&h).map(|(a, b)| a * b).sum();
        }
        self.recompute_activity();
    }

    fn recompute_activity(&mut self) {
        for (activity, row) in self.activity.iter_mut().zip(&self.rows) {
            *activity = row.times(&self.x);
        }
    }

    /// `y = -B^-T c` for the working costs.
    fn recompute_multipliers(&mut self) {
        let n = self.n;
        self.y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..n {
            let c = self.working_cost[j];
            if c != 0.0 {
                let row = &self.inverse[j * n..(j + 1) * n];
                for (y, b) in self.y.iter_mut().zip(row) {
                    *y -= c * b;
                }
            }
        }
    }

    /// `B^-1` from an LU of `B` (on this thread: the solves run inside the studies' parallel
    /// loops); `false` if `B` is singular (a pivot below [`SINGULAR`] of the largest).
    fn refactor(&mut self) -> bool {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::{factor, solve};
        use faer::{MatMut, Par};
        let n = self.n;
        // B column-major: B[(s, j)] at j * n + s.
        let mut b = vec![0.0; n * n];
        for (s, &slot) in self.slots.iter().enumerate() {
            for (j, a) in self.normal(slot).0 {
                b[j * n + s] += a;
            }
        }
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let params = Default::default();
        let mut scratch = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
            params,
        ));
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut b, n, n),
            &mut perm,
            &mut perm_inv,
            Par::Seq,
            MemStack::new(&mut scratch),
            params,
        );
        let largest = (0..n).fold(0.0_f64, |m, i| m.max(b[i * n + i].abs()));
        if (0..n).any(|i| {
            let pivot = b[i * n + i].abs();
            !pivot.is_finite() || pivot <= SINGULAR * largest
        }) {
            return false;
        }
        // B^-T's columns, column-major, are B^-1's rows: the row-major layout of `inverse`.
        self.inverse.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..n {
            self.inverse[j * n + j] = 1.0;
        }
        let mut scratch = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
        ));
        let lu = faer::MatRef::from_column_major_slice(&b, n, n);
        solve::solve_transpose_in_place(
            lu,
            lu,
            faer::perm::PermRef::new_checked(&perm, &perm_inv, n),
            MatMut::from_column_major_slice_mut(&mut self.inverse, n, n),
            Par::Seq,
            MemStack::new(&mut scratch),
        );
        if self.inverse.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.since_refactor = 0;
        self.recompute_point();
        self.recompute_multipliers();
        true
    }

    /// `x` and `y` recomputed from `B^-1`, which is refactored when it is due or when the
    /// basis rows' residual `|B x - h|` shows drift; `false` if `B` is singular.
    fn settle(&mut self) -> bool {
        if self.since_refactor >= REFACTOR {
            return self.refactor();
        }
        self.recompute_point();
        self.recompute_multipliers();
        let drift = self.slots.iter().fold(0.0_f64, |m, &slot| {
            let (normal, h) = self.normal(slot);
            let gx: f64 = normal.iter().map(|&(j, a)| a * self.x[j]).sum();
            m.max((gx - h).abs() / (1.0 + h.abs()))
        });
        drift <= DRIFT || self.refactor()
    }

    /// `d = B^-T g` for a constraint's normal `g`.
    fn transformed(&self, normal: &[(usize, f64)]) -> Vec<f64> {
        let n = self.n;
        let mut d = vec![0.0; n];
        for &(j, a) in normal {
            let row = &self.inverse[j * n..(j + 1) * n];
            for (d, b) in d.iter_mut().zip(row) {
                *d += a * b;
            }
        }
        d
    }

    /// Slot `q` takes `entering`: `B^-1`, `x`, `y` and the activities follow (one formula for
    /// both phases: with `u = B^-1 e_q`, `B^-1 <- B^-1 - u (d - e_q)' / d_q`,
    /// `x <- x + u (h - g'x) / d_q`, `y <- y - y_q (d - e_q) / d_q`).
    fn replace(&mut self, q: usize, entering: Slot, d: &[f64]) {
        let n = self.n;
        let (normal, h) = self.normal(entering);
        let dq = d[q];
        let u: Vec<f64> = (0..n).map(|j| self.inverse[j * n + q]).collect();
        let gx: f64 = normal.iter().map(|&(j, a)| a * self.x[j]).sum();
        let step = (h - gx) / dq;
        for (x, u) in self.x.iter_mut().zip(&u) {
            *x += u * step;
        }
        // The weights' recurrence needs `a_r'u = (B^-T a_r)_q` and `a_r' B^-1 d` of every row.
        let mut v = vec![0.0; n];
        for (j, v) in v.iter_mut().enumerate() {
            let row = &self.inverse[j * n..(j + 1) * n];
            *v = row.iter().zip(d).map(|(a, b)| a * b).sum();
        }
        let d_norm: f64 = d.iter().map(|v| v * v).sum();
        let z_norm = d_norm - 2.0 * dq + 1.0;
        for (i, row) in self.rows.iter().enumerate() {
            if self.slot_of_row[i].is_some() {
                continue;
            }
            let (alpha, beta) = row
                .coefficients
                .iter()
                .fold((0.0, 0.0), |(a, b), &(j, c)| (a + c * u[j], b + c * v[j]));
            let ratio = alpha / dq;
            let weight = self.weights[i] - 2.0 * ratio * (beta - alpha) + ratio * ratio * z_norm;
            self.weights[i] = weight.max(1.0 + ratio * ratio);
        }
        if let Constraint::Row(i) = self.slots[q].constraint {
            // e_q - (d - e_q) / d_q, the leaving row's new B^-T a.
            self.weights[i] = 1.0 + (1.0 - 2.0 * (dq - 1.0) / dq + z_norm / (dq * dq)).max(0.0);
        }
        let yq = self.y[q];
        for (y, ds) in self.y.iter_mut().zip(d) {
            *y -= yq * ds / dq;
        }
        self.y[q] = yq / dq;
        for (j, uj) in u.iter().enumerate() {
            let f = uj / dq;
            if f != 0.0 {
                let row = &mut self.inverse[j * n..(j + 1) * n];
                for (b, ds) in row.iter_mut().zip(d) {
                    *b -= f * ds;
                }
                row[q] = f;
            }
        }
        match self.slots[q].constraint {
            Constraint::Row(i) => self.slot_of_row[i] = None,
            Constraint::Box(j) => self.boxed[j] = false,
        }
        match entering.constraint {
            Constraint::Row(i) => self.slot_of_row[i] = Some(q),
            Constraint::Box(j) => self.boxed[j] = true,
        }
        self.slots[q] = entering;
        self.recompute_activity();
        self.since_refactor += 1;
    }

    fn leaves(&self, slot: Slot) -> bool {
        match slot.constraint {
            Constraint::Row(i) => !self.rows[i].equal,
            Constraint::Box(_) => true,
        }
    }

    /// The most violated constraint outside the basis (violation over its 2-norm), if any
    /// violation exceeds the tolerance.
    fn most_violated(&self) -> Option<Slot> {
        let mut best: Option<(f64, Slot)> = None;
        for (i, row) in self.rows.iter().enumerate() {
            if self.slot_of_row[i].is_some() {
                continue;
            }
            let excess = self.activity[i] - row.rhs;
            let (violation, sign) = if row.equal && excess < 0.0 {
                (-excess, -1.0)
            } else {
                (excess, 1.0)
            };
            if violation > PRIMAL_TOLERANCE * (1.0 + row.rhs.abs()) {
                let score = violation * violation / self.weights[i];
                if best.is_none_or(|(b, _)| score > b) {
                    best = Some((
                        score,
                        Slot {
                            constraint: Constraint::Row(i),
                            sign,
                        },
                    ));
                }
            }
        }
        for j in 0..self.n {
            let excess = self.x[j].abs() - self.half_width;
            if excess > PRIMAL_TOLERANCE * self.half_width
                && !self.boxed[j]
                && best.is_none_or(|(b, _)| excess * excess > b)
            {
                best = Some((
                    excess * excess,
                    Slot {
                        constraint: Constraint::Box(j),
                        sign: self.x[j].signum(),
                    },
                ));
            }
        }
        best.map(|(_, slot)| slot)
    }

    /// The dual phase until no row is violated: `Ok(true)` optimal, `Ok(false)` infeasible.
    fn dual_phase(&mut self, pivots: &mut usize, cap: usize) -> Result<bool, String> {
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        while let Some(entering) = self.most_violated() {
            if *pivots >= cap {
                return Err(format!("the dual phase reached {cap} pivots"));
            }
            let (normal, _) = self.normal(entering);
            let d = self.transformed(&normal);
            let largest = (0..self.n)
                .filter(|&s| self.leaves(self.slots[s]))
                .fold(0.0_f64, |m, s| m.max(d[s]));
            let least = PIVOT_TOLERANCE * largest.max(1e-300);
            let candidates: Vec<usize> = (0..self.n)
                .filter(|&s| self.leaves(self.slots[s]) && d[s] > least)
                .collect();
            if candidates.is_empty() {
                return Ok(false);
            }
            // Harris: the largest step any candidate allows within the tolerance, then the
            // largest pivot among those that block before it.
            let bound = candidates
                .iter()
                .map(|&s| (self.y[s].max(0.0) + tolerance) / d[s])
                .fold(f64::INFINITY, f64::min);
            let q = candidates
                .iter()
                .copied()
                .filter(|&s| self.y[s].max(0.0) / d[s] <= bound)
                .max_by(|&a, &b| d[a].total_cmp(&d[b]))
                .expect("the candidate that set the bound");
            self.replace(q, entering, &d);
            self.y[q] = self.y[q].max(0.0);
            *pivots += 1;
            if self.since_refactor >= REFACTOR && !self.refactor() {
                return Err("a singular basis".into());
            }
        }
        Ok(true)
    }

    /// The primal phase until no multiplier is negative: `Ok(true)` optimal, `Ok(false)` an
    /// edge without end (only the box can end it, so this does not happen in practice).
    fn primal_phase(&mut self, pivots: &mut usize, cap: usize) -> Result<bool, String> {
        let n = self.n;
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        let mut still = 0;
        loop {
            let bland = still >= DEGENERATE_RUN;
            let mut leaving: Option<(f64, usize)> = None;
            for s in 0..n {
                if !self.leaves(self.slots[s]) || self.y[s] >= -tolerance {
                    continue;
                }
                let length = (0..n)
                    .map(|j| self.inverse[j * n + s].powi(2))
                    .sum::<f64>()
                    .sqrt();
                let score = if bland {
                    -(s as f64)
                } else {
                    -self.y[s] / length
                };
                if leaving.is_none_or(|(b, _)| score > b) {
                    leaving = Some((score, s));
                }
            }
            let Some((_, q)) = leaving else {
                return Ok(true);
            };
            if *pivots >= cap {
                return Err(format!("the primal phase reached {cap} pivots"));
            }
            // Along -u: the rates of every constraint outside the basis.
            let direction: Vec<f64> = (0..n).map(|j| -self.inverse[j * n + q]).collect();
            let mut blocking: Vec<(f64, f64, Slot)> = Vec::new(); // (slack, rate, slot)
            for (i, row) in self.rows.iter().enumerate() {
                if self.slot_of_row[i].is_some() {
                    continue;
                }
                let rate = row.times(&direction);
                let slack = row.rhs - self.activity[i];
                if rate > 0.0 {
                    blocking.push((
                        slack,
                        rate,
                        Slot {
                            constraint: Constraint::Row(i),
                            sign: 1.0,
                        },
                    ));
                } else if row.equal && rate < 0.0 {
                    blocking.push((
                        -slack,
                        -rate,
                        Slot {
                            constraint: Constraint::Row(i),
                            sign: -1.0,
                        },
                    ));
                }
            }
            for (j, &rate) in direction.iter().enumerate() {
                if self.boxed[j] || rate == 0.0 {
                    continue;
                }
                let sign = rate.signum();
                blocking.push((
                    self.half_width - sign * self.x[j],
                    rate.abs(),
                    Slot {
                        constraint: Constraint::Box(j),
                        sign,
                    },
                ));
            }
            let largest = blocking.iter().fold(0.0_f64, |m, b| m.max(b.1));
            let least = PIVOT_TOLERANCE * largest.max(1e-300);
            blocking.retain(|b| b.1 > least);
            if blocking.is_empty() {
                return Ok(false);
            }
            let room = |slack: f64, slot: &Slot| {
                let rhs = match slot.constraint {
                    Constraint::Row(i) => self.rows[i].rhs.abs(),
                    Constraint::Box(_) => self.half_width,
                };
                slack.max(0.0) + PRIMAL_TOLERANCE * (1.0 + rhs)
            };
            let entering = if bland {
                let step = blocking
                    .iter()
                    .map(|(slack, rate, _)| slack.max(0.0) / rate)
                    .fold(f64::INFINITY, f64::min);
                blocking
                    .iter()
                    .filter(|(slack, rate, _)| slack.max(0.0) / rate <= step * (1.0 + 1e-12))
                    .min_by_key(|(_, _, slot)| match slot.constraint {
                        Constraint::Row(i) => i,
                        Constraint::Box(j) => self.rows.len() + j,
                    })
                    .map(|b| (b.0, b.2))
            } else {
                let bound = blocking
                    .iter()
                    .map(|(slack, rate, slot)| room(*slack, slot) / rate)
                    .fold(f64::INFINITY, f64::min);
                blocking
                    .iter()
                    .filter(|(slack, rate, _)| slack.max(0.0) / rate <= bound)
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|b| (b.0, b.2))
            };
            let (slack, entering) = entering.expect("a blocking constraint");
            let (normal, _) = self.normal(entering);
            let d = self.transformed(&normal);
            if d[q].abs() <= 1e-300 {
                return Err("a singular pivot".into());
            }
            if slack.max(0.0) <= PRIMAL_TOLERANCE {
                still += 1;
            } else {
                still = 0;
            }
            self.replace(q, entering, &d);
            *pivots += 1;
            if self.since_refactor >= REFACTOR && !self.refactor() {
                return Err("a singular basis".into());
            }
        }
    }

    fn dual_feasible(&self) -> bool {
        let tolerance = DUAL_TOLERANCE * self.cost_scale();
        (0..self.n).all(|s| !self.leaves(self.slots[s]) || self.y[s] >= -tolerance)
    }

    /// Shifts the multipliers of the basis up by a random amount (the same as a shift of the
    /// costs, `c - B' e`, which `working_cost` records).
    fn perturb(&mut self) {
        let amount = PERTURBATION * self.cost_scale();
        let mut working = self.cost.clone();
        for s in 0..self.n {
            if !self.leaves(self.slots[s]) {
                continue;
            }
            let shift = amount * (0.5 + self.next_random());
            self.y[s] = self.y[s].max(0.0) + shift;
        }
        // c' = -B' y for the raised y.
        for w in working.iter_mut() {
            *w = 0.0;
        }
        for s in 0..self.n {
            let (normal, _) = self.normal(self.slots[s]);
            for (j, a) in normal {
                working[j] -= self.y[s] * a;
            }
        }
        self.working_cost = working;
    }

    fn restore_costs(&mut self) {
        self.working_cost.copy_from_slice(&self.cost);
        self.recompute_multipliers();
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

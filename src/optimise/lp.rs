//! Linear programs with named constraint families, solved by one of two exact engines
//! ([`Engine`]): the simplex of [`super::simplex`], which keeps its basis between solves, or
//! clarabel (an interior-point solver for convex cone programs), with the discipline the
//! optimiser needs:
//!
//! - every solve reports its engine's status (and, for the simplex, whether it started warm);
//! - a program first seen by the simplex starts from clarabel's optimum, crossed over to a
//!   basis ([`super::simplex::Simplex::start_from`]), unless [`LpSolver::cold_by_simplex`]; a
//!   simplex that fails, or whose vertex fails the checks below, gives way to clarabel;
//! - an optimum is accepted only when its primal residual (each row against
//!   `1 + |b_i| + sum_j |a_ij x_j|`, its own scale, so that no large bound excuses another row), its dual residual `c + A'z` (relative to
//!   `1 + max(|c|, |A'z|)`) and its duality gap, computed here from the returned `x`, `z` and
//!   the problem as built, are all at most [`ACCEPT`];
//! - a lexicographic stage caps the first stage's optimum at [`lexicographic_cap`], a slack
//!   above the first stage's accuracy, so that the capped problem as written is feasible for
//!   any solver (an independent simplex re-solves every stage in `tests/independent_simplex.rs`);
//! - an infeasible problem is diagnosed by re-solving it with each relaxable constraint family
//!   dropped in turn (then each pair), and names the families whose removal makes it feasible;
//! - the binding constraints of an optimum are reported with their duals (the objective's rate
//!   of change per unit of the constraint's bound, in the constraint's own units);
//! - one [`LpSolver`] per problem shape: objective and bounds change in place across weights
//!   and epsilon levels (clarabel's data updates, presolve off so that they are allowed; the
//!   simplex's warm start), and rows are added in place ([`LpSolver::add_rows`]: GLA's cuts).
//!
//! Form: minimise `c'x` subject to equality rows `a'x = b` and inequality rows `a'x <= b`.
//! clarabel's form is `Ax + s = b`, `s` in the zero cone (equalities) and the non-negative
//! cone (inequalities); its dual objective is `-b'z`. Each row is divided by the largest
//! magnitude of its coefficients before it reaches clarabel, so that the residuals below are
//! relative to rows of unit scale.

use super::simplex::{Ending, RowRef, Simplex};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverJSONReadWrite,
    SolverStatus, SupportedConeT,
};
use serde::Serialize;
use std::fmt;
use std::sync::Arc;

/// The largest relative primal residual and duality gap of an accepted optimum.
pub const ACCEPT: f64 = 1e-7;

/// The relative slack of a lexicographic cap: ten times [`ACCEPT`], so that a first stage
/// accepted at that accuracy leaves the capped stage feasible as written.
pub const LEXICOGRAPHIC_SLACK: f64 = 10.0 * ACCEPT;

/// The cap `sum <= cap` of a lexicographic stage after a first stage whose optimum is `optimum`.
pub fn lexicographic_cap(optimum: f64) -> f64 {
    optimum + LEXICOGRAPHIC_SLACK * (1.0 + optimum.abs())
}

/// Slack and dual thresholds (rows of unit scale) of a binding constraint.
const BINDING_SLACK: f64 = 1e-6;
const BINDING_DUAL: f64 = 1e-9;

/// Constraint families (paper Table 4, and the rows the formulation adds).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Family {
    /// Lift and pitching moment (and rolling moment) balance: not relaxable.
    Trim,
    /// `|M_strip| <= t` and `|RBM| <= r`: not relaxable.
    Epigraph,
    #[serde(rename = "C_p")]
    RollRate,
    #[serde(rename = "C_AoA")]
    AngleOfAttack,
    #[serde(rename = "C_eta")]
    Elevator,
    #[serde(rename = "C_defl")]
    Deflection,
    #[serde(rename = "C_loads")]
    Loads,
    /// The actuator's rate limit on a control history (GLA).
    #[serde(rename = "C_rate")]
    Rate,
    /// The epsilon constraint on the RBM ratio.
    Epsilon,
}

impl Family {
    pub fn name(self) -> &'static str {
        match self {
            Self::Trim => "trim",
            Self::Epigraph => "epigraph",
            Self::RollRate => "C_p",
            Self::AngleOfAttack => "C_AoA",
            Self::Elevator => "C_eta",
            Self::Deflection => "C_defl",
            Self::Loads => "C_loads",
            Self::Rate => "C_rate",
            Self::Epsilon => "epsilon",
        }
    }

    fn relaxable(self) -> bool {
        !matches!(self, Self::Trim | Self::Epigraph)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    Equal,
    AtMost,
}

/// One constraint row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub sense: Sense,
    pub coefficients: Vec<(usize, f64)>,
    pub rhs: f64,
    pub family: Family,
    /// What the row limits, for reports: `"mx <= max at eta 0.516"`, `"w(i=3, l=7) <= 0.55"`.
    pub label: String,
}

impl Row {
    /// The largest magnitude of the row's coefficients (the unit its residuals are read in).
    fn scale(&self) -> f64 {
        self.coefficients
            .iter()
            .fold(0.0_f64, |m, (_, a)| m.max(a.abs()))
            .max(f64::MIN_POSITIVE)
    }

    /// `a'x`.
    fn times(&self, x: &[f64]) -> f64 {
        self.coefficients.iter().map(|&(j, a)| a * x[j]).sum()
    }
}

/// The largest relative row violation ([`Lp::violation`]) of a point that counts as feasible
/// where a vertex is concerned: far above a vertex's rounding (1e-14), far below an accepted
/// solve's tolerance ([`ACCEPT`]).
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

/// A linear program as built.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lp {
    pub variables: Vec<String>,
    pub objective: Vec<f64>,
    pub rows: Vec<Row>,
}

impl Lp {
    pub fn variable(&mut self, name: impl Into<String>, cost: f64) -> usize {
        self.variables.push(name.into());
        self.objective.push(cost);
        self.variables.len() - 1
    }

    pub fn push(
        &mut self,
        sense: Sense,
        coefficients: Vec<(usize, f64)>,
        rhs: f64,
        family: Family,
        label: impl Into<String>,
    ) -> usize {
        self.rows.push(Row {
            sense,
            coefficients,
            rhs,
            family,
            label: label.into(),
        });
        self.rows.len() - 1
    }

    /// `lo <= a'x <= hi` as two rows.
    pub fn push_range(
        &mut self,
        coefficients: Vec<(usize, f64)>,
        [lo, hi]: [f64; 2],
        family: Family,
        what: &str,
    ) {
        let negated = coefficients.iter().map(|&(j, a)| (j, -a)).collect();
        self.push(
            Sense::AtMost,
            coefficients,
            hi,
            family,
            format!("{what} <= {hi:.6e}"),
        );
        self.push(
            Sense::AtMost,
            negated,
            -lo,
            family,
            format!("{what} >= {lo:.6e}"),
        );
    }

    /// `c'x + sum_i y_i (a_i'x - b_i)`: at an optimal primal-dual pair, the optimal value; at
    /// that pair held fixed and this program's data moved, the Lagrangian whose derivative in
    /// the data is the optimal value's (the envelope theorem).
    pub fn lagrangian(&self, x: &[f64], duals: &[f64]) -> f64 {
        let cost: f64 = self.objective.iter().zip(x).map(|(c, x)| c * x).sum();
        let rows: f64 = self
            .rows
            .iter()
            .zip(duals)
            .map(|(row, y)| {
                let ax: f64 = row.coefficients.iter().map(|&(j, a)| a * x[j]).sum();
                y * (ax - row.rhs)
            })
            .sum();
        cost + rows
    }

    /// Whether `other` has the same variables and the same kinds of rows in the same order, so
    /// that a primal-dual pair of one is a point of the other's Lagrangian.
    pub fn same_shape(&self, other: &Lp) -> bool {
        self.variables == other.variables
            && self.rows.len() == other.rows.len()
            && self
                .rows
                .iter()
                .zip(&other.rows)
                .all(|(a, b)| a.sense == b.sense && a.family == b.family)
    }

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

    /// The program with the rows of `like`, taken from this one by family and label (the
    /// k-th row of a label to the k-th): the rows a lazily grown program `like` had, in its
    /// order, from the whole program built with other data. `None` if a row is missing.
    pub fn rows_like(&self, like: &Lp) -> Option<Lp> {
        use std::collections::HashMap;
        let mut places: HashMap<(Family, &str), Vec<usize>> = HashMap::new();
        for (i, row) in self.rows.iter().enumerate().rev() {
            places.entry((row.family, &row.label)).or_default().push(i);
        }
        let rows = like
            .rows
            .iter()
            .map(|row| {
                let i = places.get_mut(&(row.family, row.label.as_str()))?.pop()?;
                Some(self.rows[i].clone())
            })
            .collect::<Option<Vec<Row>>>()?;
        let moved = Lp {
            rows,
            ..self.clone()
        };
        like.same_shape(&moved).then_some(moved)
    }

    /// The same program without the rows of `families`.
    pub fn without(&self, families: &[Family]) -> Lp {
        Lp {
            rows: self
                .rows
                .iter()
                .filter(|r| !families.contains(&r.family))
                .cloned()
                .collect(),
            ..self.clone()
        }
    }

    fn families(&self) -> Vec<Family> {
        let mut families: Vec<Family> = self
            .rows
            .iter()
            .map(|r| r.family)
            .filter(|f| f.relaxable())
            .collect();
        families.sort();
        families.dedup();
        families
    }
}

/// What became of a solve.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Optimal,
    /// Infeasible; the relaxable families (or pairs) whose removal makes it feasible, and for
    /// each single culprit the least widening of its bounds that does.
    Infeasible {
        culprits: Vec<Vec<Family>>,
        relaxations: Vec<Relaxation>,
    },
    Unbounded,
    /// clarabel stopped without an accepted solution (its status), or the checks failed.
    Failed(String),
    /// A program of lazily added rows whose last round's optimum still breaks rows of the
    /// whole program after the round limit (GLA): how many samples break one, and the worst
    /// violation as a fraction of its row's scale. Not an optimum of the whole program.
    NotConverged {
        broken: usize,
        worst: f64,
    },
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Optimal => f.write_str("optimal"),
            Self::Infeasible { culprits, .. } if culprits.is_empty() => {
                f.write_str("infeasible (no single family or pair of families explains it)")
            }
            Self::Infeasible {
                culprits,
                relaxations,
            } => {
                let names: Vec<String> = culprits
                    .iter()
                    .map(|set| set.iter().map(|f| f.name()).collect::<Vec<_>>().join("+"))
                    .collect();
                write!(f, "infeasible ({})", names.join(" or "))?;
                let least: Vec<String> = relaxations.iter().map(|r| r.to_string()).collect();
                if !least.is_empty() {
                    write!(f, "; feasible with {}", least.join(", or "))?;
                }
                Ok(())
            }
            Self::Unbounded => f.write_str("unbounded"),
            Self::Failed(why) => write!(f, "failed ({why})"),
            Self::NotConverged { broken, worst } => {
                write!(
                    f,
                    "not converged ({broken} rows broken, worst {worst:.2e} of its bound)"
                )
            }
        }
    }
}

/// The least widening of one family's bounds that makes an infeasible program feasible, the
/// others held: every row `a'x <= b` of the family becomes `a'x <= b + t s` (an equality
/// `|a'x - b| <= t s`); the least `t` is a phase-one program's optimum. For C_defl, whose rows
/// share one unit and whose budgets (Eq. 16) can be 0, `s = 1`: `t` is a downwash. For the
/// others `s = max(|b|, 1e-3 max |b| over the family)`: `t` is a fraction of each bound as the
/// row holds it (of the angle-of-attack limit; for a load row, of the envelope value less the
/// part of the load the variables cannot change, which is what the row's right-hand side is).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Relaxation {
    pub family: Family,
    /// The least `t`: a downwash for C_defl, a fraction of each bound otherwise.
    pub widening: f64,
    /// The row with the largest share of the phase-one optimum (its multiplier times its
    /// widening scale): the bound that most needs the widening.
    pub binding: String,
}

impl fmt::Display for Relaxation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.family.name();
        match self.family {
            Family::Deflection => write!(f, "{name} {:.4} wider", self.widening)?,
            _ => write!(f, "{name} {:.2} % wider", 100.0 * self.widening)?,
        }
        write!(f, " (binding: {})", self.binding)
    }
}

/// A binding constraint of an optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Binding {
    pub family: Family,
    pub label: String,
    /// `d objective / d rhs` in the row's own units (non-positive: relaxing helps).
    pub dual: f64,
}

/// A solve's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub status: Status,
    /// clarabel's own status word.
    pub solver_status: String,
    pub x: Vec<f64>,
    /// `c'x`, as clarabel found it for the problem as written.
    pub objective: f64,
    pub primal_residual: f64,
    pub dual_residual: f64,
    pub gap: f64,
    pub iterations: u32,
    pub binding: Vec<Binding>,
    /// The Lagrange multiplier of every row of the [`Lp`], in its order and units: the optimum
    /// is a stationary point of `c'x + sum_i y_i (a_i'x - b_i)`, with `y_i >= 0` for `AtMost`
    /// rows (`d objective / d b_i = -y_i`). Empty unless the solve reached an optimum.
    pub duals: Vec<f64>,
}

impl Solution {
    pub fn is_optimal(&self) -> bool {
        self.status == Status::Optimal
    }
}

/// Which engine solves a program.
///
/// The default, [`Engine::Auto`], takes the simplex ([`super::simplex`]) for programs of up to
/// [`SIMPLEX_MAX_VARIABLES`] variables, where its dense basis inverse is cheap and its warm
/// starts pay, and clarabel above that (GLA's `worst` mode, one program of every gust),
/// where an interior-point method's cost grows more slowly. The process-wide default is set
/// once by the CLI's `--lp-engine` ([`set_default_engine`]); the tests name an engine per
/// solver ([`LpSolver::with_engine`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Engine {
    #[default]
    Auto,
    Simplex,
    InteriorPoint,
}

impl Engine {
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Simplex => "simplex",
            Self::InteriorPoint => "clarabel",
        }
    }

    /// The engine a program of `n` variables gets.
    fn resolve(self, n: usize) -> Self {
        match self {
            Self::Auto if n <= SIMPLEX_MAX_VARIABLES => Self::Simplex,
            Self::Auto => Self::InteriorPoint,
            other => other,
        }
    }
}

/// The largest program [`Engine::Auto`] gives the simplex: its basis inverse is dense
/// (`n^2` per pivot, `n^3` per refactorisation).
pub const SIMPLEX_MAX_VARIABLES: usize = 1000;

static DEFAULT_ENGINE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Sets the engine of every [`LpSolver::new`] from now on (the CLI's `--lp-engine`).
pub fn set_default_engine(engine: Engine) {
    let code = match engine {
        Engine::Auto => 0,
        Engine::Simplex => 1,
        Engine::InteriorPoint => 2,
    };
    DEFAULT_ENGINE.store(code, std::sync::atomic::Ordering::Relaxed);
}

/// The engine [`LpSolver::new`] uses.
pub fn default_engine() -> Engine {
    match DEFAULT_ENGINE.load(std::sync::atomic::Ordering::Relaxed) {
        1 => Engine::Simplex,
        2 => Engine::InteriorPoint,
        _ => Engine::Auto,
    }
}

/// One program, its engine and the engine's state between solves: the simplex's basis, or
/// clarabel's set-up (built when first needed, and again after rows are added).
pub struct LpSolver {
    lp: Lp,
    engine: Engine,
    /// Whether the simplex starts cold on its own ([`Self::cold_by_simplex`]) rather than
    /// from clarabel's optimum.
    cold_by_simplex: bool,
    simplex: Option<Simplex>,
    clarabel: Option<Clarabel>,
}

/// clarabel set up for one problem shape.
struct Clarabel {
    /// Row order in clarabel: equalities first, then inequalities.
    order: Vec<usize>,
    scale: Vec<f64>,
    solver: DefaultSolver<f64>,
}

/// Iterative refinement of the KKT solves costs 40 % of a solve here and is rarely needed:
/// it is off in the first attempt. The retry of a solve that fails its checks refines every KKT
/// solve to round-off and asks for residuals of 1e-12 (measured on the free-chordwise HQ
/// problems, whose hinge rows span eight decades: the first attempt stops at `AlmostSolved`
/// with a gap of 3e-7, the retry solves to 1e-8 of an independent simplex).
fn settings(retry: bool) -> DefaultSettings<f64> {
    let tolerance = if retry { 1e-12 } else { 1e-10 };
    let mut settings = DefaultSettingsBuilder::default();
    settings
        .verbose(false)
        .direct_solve_method("qdldl".to_string())
        .presolve_enable(false)
        .max_iter(400)
        .tol_gap_abs(tolerance)
        .tol_gap_rel(tolerance)
        .tol_feas(tolerance)
        .iterative_refinement_enable(retry);
    if retry {
        settings
            .tol_ktratio(1e-10)
            .iterative_refinement_reltol(1e-15)
            .iterative_refinement_abstol(1e-15)
            .iterative_refinement_max_iter(20);
    }
    settings.build().expect("valid clarabel settings")
}

impl Clarabel {
    fn new(lp: &Lp, refined: bool) -> Result<Self, String> {
        let mut order: Vec<usize> = (0..lp.rows.len())
            .filter(|&i| lp.rows[i].sense == Sense::Equal)
            .collect();
        let n_equal = order.len();
        order.extend((0..lp.rows.len()).filter(|&i| lp.rows[i].sense == Sense::AtMost));
        let scale: Vec<f64> = order
            .iter()
            .map(|&i| {
                let m = lp.rows[i]
                    .coefficients
                    .iter()
                    .fold(0.0_f64, |m, (_, a)| m.max(a.abs()));
                if m > 0.0 { m } else { 1.0 }
            })
            .collect();
        let n = lp.variables.len();
        let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for (r, &i) in order.iter().enumerate() {
            for &(j, a) in &lp.rows[i].coefficients {
                columns[j].push((r, a / scale[r]));
            }
        }
        let mut colptr = vec![0];
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        for column in &mut columns {
            column.sort_by_key(|(r, _)| *r);
            let start = rowval.len();
            for &(r, a) in column.iter() {
                if rowval.len() > start && rowval[rowval.len() - 1] == r {
                    *nzval.last_mut().expect("an entry of this column") += a;
                } else {
                    rowval.push(r);
                    nzval.push(a);
                }
            }
            colptr.push(rowval.len());
        }
        let m = order.len();
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let b: Vec<f64> = order
            .iter()
            .zip(&scale)
            .map(|(&i, s)| lp.rows[i].rhs / s)
            .collect();
        let p = CscMatrix::<f64>::zeros((n, n));
        let cones = [
            SupportedConeT::ZeroConeT(n_equal),
            SupportedConeT::NonnegativeConeT(m - n_equal),
        ];
        let solver = DefaultSolver::new(&p, &lp.objective, &a, &b, &cones, settings(refined))
            .map_err(|e| e.to_string())?;
        Ok(Self {
            order,
            scale,
            solver,
        })
    }

    fn update_rhs(&mut self, lp: &Lp) -> Result<(), String> {
        let b: Vec<f64> = self
            .order
            .iter()
            .zip(&self.scale)
            .map(|(&i, s)| lp.rows[i].rhs / s)
            .collect();
        self.solver.update_b(&b).map_err(|e| e.to_string())
    }

    /// One solve, checked against `lp` and, when infeasible, diagnosed.
    fn solve(&mut self, lp: &Lp) -> Solution {
        self.solver.solve();
        let raw = &self.solver.solution;
        let solver_status = format!("{:?}", raw.status);
        let mut solution = Solution::empty(solver_status, raw.x.clone(), raw.iterations);
        solution.objective = raw.obj_val;
        match raw.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let mut duals = vec![0.0; lp.rows.len()];
                for (r, (&i, s)) in self.order.iter().zip(&self.scale).enumerate() {
                    duals[i] = raw.z[r] / s;
                }
                solution.duals = duals;
                check(lp, &mut solution, "clarabel");
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                solution.status = infeasible(lp);
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                solution.status = Status::Unbounded;
            }
            other => solution.status = Status::Failed(format!("clarabel: {other:?}")),
        }
        solution
    }
}

impl Solution {
    fn empty(solver_status: String, x: Vec<f64>, iterations: u32) -> Self {
        Self {
            status: Status::Optimal,
            solver_status,
            x,
            objective: f64::NAN,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            gap: f64::NAN,
            iterations,
            binding: Vec::new(),
            duals: Vec::new(),
        }
    }
}

/// The diagnosed status of an infeasible program.
fn infeasible(lp: &Lp) -> Status {
    let culprits = diagnose(lp);
    let relaxations = culprits
        .iter()
        .filter_map(|set| match set.as_slice() {
            [family] => least_relaxation(lp, *family),
            _ => None,
        })
        .collect();
    Status::Infeasible {
        culprits,
        relaxations,
    }
}

impl LpSolver {
    /// A solver of `lp` with the process's default engine ([`default_engine`]).
    pub fn new(lp: Lp) -> Result<Self, String> {
        Self::with_engine(lp, default_engine())
    }

    /// A solver of `lp` by `engine` ([`Engine::Auto`]: the process's default, [`default_engine`]).
    pub fn with_engine(lp: Lp, engine: Engine) -> Result<Self, String> {
        let engine = match engine {
            Engine::Auto => default_engine(),
            other => other,
        };
        let engine = engine.resolve(lp.variables.len());
        let (simplex, clarabel) = match engine {
            Engine::Simplex => (Some(Simplex::new(&lp.objective, row_refs(&lp.rows))), None),
            _ => (None, Some(Clarabel::new(&lp, false)?)),
        };
        Ok(Self {
            lp,
            engine,
            cold_by_simplex: false,
            simplex,
            clarabel,
        })
    }

    /// The simplex's first solve starts from its own dual-feasible basis instead of
    /// clarabel's optimum: measured faster on GLA's programs, whose dense load rows make
    /// clarabel's first round cost 5.8 s against the simplex's 3.4 s (flight point 8, 50 m).
    pub fn cold_by_simplex(mut self) -> Self {
        self.cold_by_simplex = true;
        self
    }

    pub fn lp(&self) -> &Lp {
        &self.lp
    }

    /// The engine that solves (never [`Engine::Auto`]).
    pub fn engine(&self) -> Engine {
        self.engine
    }

    /// Replaces the objective (same length).
    pub fn set_objective(&mut self, objective: &[f64]) -> Result<(), String> {
        self.lp.objective.copy_from_slice(objective);
        if let Some(simplex) = &mut self.simplex {
            simplex.set_objective(objective);
        }
        match &mut self.clarabel {
            Some(clarabel) => clarabel
                .solver
                .update_q(&self.lp.objective)
                .map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }

    /// Replaces the bound of row `row` (in the order rows were pushed).
    pub fn set_rhs(&mut self, row: usize, rhs: f64) -> Result<(), String> {
        self.lp.rows[row].rhs = rhs;
        if let Some(simplex) = &mut self.simplex {
            simplex.set_rhs(row, rhs);
        }
        match &mut self.clarabel {
            Some(clarabel) => clarabel.update_rhs(&self.lp),
            None => Ok(()),
        }
    }

    /// Appends rows: the simplex goes on from its basis (the rows are cuts it has not seen);
    /// clarabel is set up again at the next solve.
    pub fn add_rows(&mut self, rows: &[Row]) {
        self.lp.rows.extend_from_slice(rows);
        if let Some(simplex) = &mut self.simplex {
            simplex.add_rows(row_refs(rows));
        }
        self.clarabel = None;
    }

    /// Writes the problem in clarabel's JSON format.
    pub fn save(&self, file: &mut std::fs::File) -> std::io::Result<()> {
        match &self.clarabel {
            Some(clarabel) => clarabel.solver.save_to_file(file),
            None => Clarabel::new(&self.lp, false)
                .map_err(std::io::Error::other)?
                .solver
                .save_to_file(file),
        }
    }

    /// Solves, checks and, when infeasible, diagnoses. The simplex's optimum is checked like
    /// clarabel's; where the simplex fails or its vertex fails the checks, clarabel solves
    /// (and says so in `solver_status`). A clarabel solve that fails its checks is repeated
    /// once by a second solver with iterative refinement; that solver serves this one solve
    /// only, so later solves (other weights, other bounds) start without it again.
    pub fn solve(&mut self) -> Solution {
        if let Some(simplex) = &mut self.simplex {
            if !simplex.has_basis() && !self.cold_by_simplex {
                // A cold start: clarabel's optimum, crossed over to a basis the simplex
                // finishes from (measured on the paper study: the HQ program's 14 ms with
                // clarabel and one or two pivots, against 35-97 ms and 1000-1700 pivots cold).
                let interior = self.solve_by_clarabel();
                if !interior.is_optimal() {
                    return interior;
                }
                let simplex = self.simplex.as_mut().expect("the simplex engine");
                simplex.start_from(&interior.x, &interior.duals);
                if !simplex.has_basis() {
                    return interior;
                }
            }
            let simplex = self.simplex.as_mut().expect("the simplex engine");
            let outcome = simplex.solve();
            let status = if outcome.warm {
                "simplex, warm"
            } else {
                "simplex"
            };
            let pivots = u32::try_from(outcome.pivots).unwrap_or(u32::MAX);
            let why = match outcome.ending {
                Ending::Optimal => {
                    let mut solution = Solution::empty(status.into(), outcome.x, pivots);
                    solution.objective = (0..self.lp.variables.len())
                        .map(|j| self.lp.objective[j] * solution.x[j])
                        .sum();
                    solution.duals = outcome.duals;
                    check(&self.lp, &mut solution, "the simplex");
                    match &solution.status {
                        Status::Failed(why) => why.clone(),
                        _ => return solution,
                    }
                }
                Ending::Infeasible => {
                    let mut solution = Solution::empty(status.into(), outcome.x, pivots);
                    solution.status = infeasible(&self.lp);
                    return solution;
                }
                Ending::Unbounded => {
                    let mut solution = Solution::empty(status.into(), outcome.x, pivots);
                    solution.status = Status::Unbounded;
                    return solution;
                }
                Ending::Failed(why) => why,
            };
            let mut solution = self.solve_by_clarabel();
            solution.solver_status = format!("{} (the simplex: {why})", solution.solver_status);
            return solution;
        }
        self.solve_by_clarabel()
    }

    fn solve_by_clarabel(&mut self) -> Solution {
        if self.clarabel.is_none() {
            match Clarabel::new(&self.lp, false) {
                Ok(clarabel) => self.clarabel = Some(clarabel),
                Err(why) => {
                    let mut solution = Solution::empty(why.clone(), Vec::new(), 0);
                    solution.status = Status::Failed(why);
                    return solution;
                }
            }
        }
        let clarabel = self.clarabel.as_mut().expect("set up above");
        let solution = clarabel.solve(&self.lp);
        if matches!(solution.status, Status::Failed(_)) {
            return match Clarabel::new(&self.lp, true) {
                Ok(mut refined) => refined.solve(&self.lp),
                Err(_) => solution,
            };
        }
        solution
    }
}

/// The simplex's view of `rows`.
fn row_refs(rows: &[Row]) -> impl Iterator<Item = RowRef<'_>> {
    rows.iter().map(|row| RowRef {
        coefficients: &row.coefficients,
        rhs: row.rhs,
        equal: row.sense == Sense::Equal,
    })
}

/// Residuals, gap and binding rows of `solution` (its `x` and `duals`, in the rows' order and
/// units) from the problem as built; `Failed` where one exceeds [`ACCEPT`]. Each row is read
/// on its own scale (its largest coefficient).
fn check(lp: &Lp, solution: &mut Solution, engine: &str) {
    let x = &solution.x;
    let n = x.len();
    let mut primal = 0.0_f64;
    let mut dual = lp.objective.clone();
    let mut atz = vec![0.0; n];
    let mut bz = 0.0;
    for (i, row) in lp.rows.iter().enumerate() {
        let s = row.scale();
        let z = solution.duals[i] * s;
        let ax = row.times(x) / s;
        let b = row.rhs / s;
        let violation = match row.sense {
            Sense::Equal => (ax - b).abs(),
            Sense::AtMost => (ax - b).max(0.0),
        };
        // Each row on its own scale (its bound and the magnitude of its terms, what round-off
        // in `a'x` is proportional to): one large bound must not excuse another row's error.
        let terms: f64 = row
            .coefficients
            .iter()
            .map(|&(j, a)| (a * x[j]).abs())
            .sum::<f64>()
            / s;
        primal = primal.max(violation / (1.0 + b.abs() + terms));
        for &(j, a) in &row.coefficients {
            dual[j] += a / s * z;
            atz[j] += a / s * z;
        }
        bz += b * z;
        let slack = b - ax;
        if row.sense == Sense::AtMost
            && row.family.relaxable()
            && slack <= BINDING_SLACK * (1.0 + b.abs())
            && z > BINDING_DUAL
        {
            solution.binding.push(Binding {
                family: row.family,
                label: row.label.clone(),
                dual: -z / s,
            });
        }
    }
    let c_norm = lp.objective.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
    let cx: f64 = (0..n).map(|j| lp.objective[j] * x[j]).sum();
    solution.primal_residual = primal;
    let atz_norm = atz.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    solution.dual_residual =
        dual.iter().fold(0.0_f64, |m, d| m.max(d.abs())) / (1.0 + c_norm.max(atz_norm));
    // A negative multiplier of an inequality is a dual infeasibility too (clarabel's cone
    // keeps its own non-negative; the simplex's is checked here).
    let negative = lp
        .rows
        .iter()
        .zip(&solution.duals)
        .filter(|(row, _)| row.sense == Sense::AtMost)
        .map(|(row, &y)| (-y * row.scale()).max(0.0))
        .fold(0.0_f64, f64::max)
        / (1.0 + c_norm.max(atz_norm));
    solution.dual_residual = solution.dual_residual.max(negative);
    solution.gap = (cx + bz).abs() / (1.0 + cx.abs() + bz.abs());
    solution.binding.sort_by(|a, b| a.dual.total_cmp(&b.dual));
    let worst = solution
        .primal_residual
        .max(solution.dual_residual)
        .max(solution.gap);
    if worst.is_nan() || worst > ACCEPT {
        solution.status = Status::Failed(format!(
            "{engine} reported {} but the primal residual {:.1e}, the dual residual {:.1e} or the gap {:.1e} exceeds {ACCEPT:.0e}",
            solution.solver_status, solution.primal_residual, solution.dual_residual, solution.gap
        ));
    }
}

/// Whether `lp` has an optimum (or is unbounded: feasible all the same).
fn feasible(lp: &Lp) -> bool {
    let Ok(mut clarabel) = Clarabel::new(lp, false) else {
        return false;
    };
    clarabel.solver.solve();
    matches!(
        clarabel.solver.solution.status,
        SolverStatus::Solved
            | SolverStatus::AlmostSolved
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostDualInfeasible
    )
}

/// The relaxable families, alone or in pairs, whose removal makes `lp` feasible.
fn diagnose(lp: &Lp) -> Vec<Vec<Family>> {
    let families = lp.families();
    let singles: Vec<Vec<Family>> = families
        .iter()
        .filter(|f| feasible(&lp.without(&[**f])))
        .map(|f| vec![*f])
        .collect();
    if !singles.is_empty() {
        return singles;
    }
    let mut pairs = Vec::new();
    for (i, a) in families.iter().enumerate() {
        for b in &families[i + 1..] {
            if feasible(&lp.without(&[*a, *b])) {
                pairs.push(vec![*a, *b]);
            }
        }
    }
    pairs
}

/// The least widening of `family`'s bounds that makes `lp` feasible ([`Relaxation`]): the
/// phase-one program `min t` over `t >= 0` with the family's rows widened by `t s`.
fn least_relaxation(lp: &Lp, family: Family) -> Option<Relaxation> {
    let largest = lp
        .rows
        .iter()
        .filter(|r| r.family == family)
        .map(|r| r.rhs.abs())
        .fold(0.0_f64, f64::max);
    let floor = if largest > 0.0 { 1e-3 * largest } else { 1.0 };
    let scale = |rhs: f64| match family {
        Family::Deflection => 1.0,
        _ => rhs.abs().max(floor),
    };
    let mut phase_one = Lp {
        variables: lp.variables.clone(),
        objective: vec![0.0; lp.variables.len()],
        rows: Vec::with_capacity(lp.rows.len() + 1),
    };
    let t = phase_one.variable("relaxation", 1.0);
    // Which phase-one rows are the family's: their index, widening scale and label.
    let mut widened: Vec<(usize, f64, &str)> = Vec::new();
    for row in &lp.rows {
        if row.family != family {
            phase_one.rows.push(row.clone());
            continue;
        }
        let s = scale(row.rhs);
        let mut push = |sign: f64| {
            let mut coefficients: Vec<(usize, f64)> = row
                .coefficients
                .iter()
                .map(|&(j, a)| (j, sign * a))
                .collect();
            coefficients.push((t, -s));
            widened.push((phase_one.rows.len(), s, row.label.as_str()));
            phase_one.push(
                Sense::AtMost,
                coefficients,
                sign * row.rhs,
                Family::Epigraph,
                row.label.clone(),
            );
        };
        push(1.0);
        if row.sense == Sense::Equal {
            push(-1.0);
        }
    }
    phase_one.push(
        Sense::AtMost,
        vec![(t, -1.0)],
        0.0,
        Family::Epigraph,
        "relaxation >= 0",
    );
    let mut solver = LpSolver::with_engine(phase_one, Engine::InteriorPoint).ok()?;
    let solution = solver.solve();
    if !solution.is_optimal() {
        return None;
    }
    // By KKT, sum y_i s_i = 1 over the widened rows: y_i s_i is each row's share of the
    // widening, in the same units for every row (a raw dual would favour small bounds).
    let share =
        |(r, s, _): &(usize, f64, &str)| solution.duals.get(*r).map_or(0.0, |d| d.abs()) * s;
    let binding = widened
        .iter()
        .max_by(|a, b| share(a).total_cmp(&share(b)))
        .map(|(_, _, label)| label.to_string())?;
    Some(Relaxation {
        family,
        widening: solution.x[t].max(0.0),
        binding,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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

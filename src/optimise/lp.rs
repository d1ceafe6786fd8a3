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
use clarabel::solver::SolverJSONReadWrite;
use interior::Clarabel;
use serde::Serialize;
use std::fmt;

mod check;
mod diagnosis;
mod interior;
mod vertex;

use check::check;
pub use diagnosis::Relaxation;
use diagnosis::{diagnose, least_relaxation};
pub use vertex::{CLEAR, FEASIBLE, Vertex};

/// The largest relative primal residual and duality gap of an accepted optimum.
pub const ACCEPT: f64 = 1e-7;

/// The relative slack of a lexicographic cap: ten times [`ACCEPT`], so that a first stage
/// accepted at that accuracy leaves the capped stage feasible as written.
pub const LEXICOGRAPHIC_SLACK: f64 = 10.0 * ACCEPT;

/// The cap `sum <= cap` of a lexicographic stage after a first stage whose optimum is `optimum`.
pub fn lexicographic_cap(optimum: f64) -> f64 {
    optimum + LEXICOGRAPHIC_SLACK * (1.0 + optimum.abs())
}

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

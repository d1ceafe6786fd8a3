//! An independent LP solver for the tests: `microlp`, a revised simplex with its own sparse LU,
//! sharing no code with clarabel (downwash's interior-point solver) or with downwash. Its
//! optimum is a vertex, exact to its round-off, so it checks both clarabel's accuracy and the
//! completeness of what downwash derives from many solves (fronts, lexicographic stages).

use microlp::{ComparisonOp, Error, OptimizationDirection, Problem, SolveOptions, SolveOutcome};

/// What the simplex found.
#[derive(Debug, Clone, PartialEq)]
pub enum Simplex {
    Optimal(f64),
    Infeasible,
    Unbounded,
}

/// One row `a'x (= or <=) b`.
pub struct SimplexRow {
    pub terms: Vec<(usize, f64)>,
    pub equal: bool,
    pub rhs: f64,
}

/// Minimises `objective'x` over free variables subject to `rows`. A row on one variable is
/// passed as a bound (the simplex keeps bounds out of its basis).
pub fn solve(objective: &[f64], rows: Vec<SimplexRow>, what: &str) -> Simplex {
    let n = objective.len();
    let mut bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
    let mut general = Vec::new();
    for row in rows {
        match (row.terms.as_slice(), row.equal) {
            ([], true) if row.rhs != 0.0 => return Simplex::Infeasible,
            ([], _) if row.rhs < 0.0 => return Simplex::Infeasible,
            ([], _) => {}
            (&[(j, a)], false) => {
                let (lo, hi) = &mut bounds[j];
                if a > 0.0 {
                    *hi = hi.min(row.rhs / a);
                } else {
                    *lo = lo.max(row.rhs / a);
                }
            }
            _ => general.push(row),
        }
    }
    if bounds.iter().any(|(lo, hi)| lo > hi) {
        return Simplex::Infeasible;
    }
    let mut problem = Problem::new(OptimizationDirection::Minimize);
    let vars: Vec<_> = objective
        .iter()
        .zip(&bounds)
        .map(|(&c, &bound)| problem.add_var(c, bound))
        .collect();
    for row in general {
        let terms: Vec<_> = row.terms.iter().map(|&(j, a)| (vars[j], a)).collect();
        let sense = if row.equal {
            ComparisonOp::Eq
        } else {
            ComparisonOp::Le
        };
        problem.add_constraint(terms.as_slice(), sense, row.rhs);
    }
    // microlp's default feasibility tolerance is 1e-7 (absolute): enough for its optimum to
    // buy 1e-7 of objective through a steep dual. Its least, 1e-10, keeps it an exact check.
    let mut options = SolveOptions::default();
    options.tolerances.feasibility = 1e-10;
    match problem.solve_with(options) {
        Ok(SolveOutcome::Solution(solution)) => Simplex::Optimal(solution.objective()),
        Ok(SolveOutcome::Interrupted(_)) => panic!("{what}: microlp was interrupted"),
        Err(Error::Infeasible) => Simplex::Infeasible,
        Err(Error::Unbounded) => Simplex::Unbounded,
        Err(e) => panic!("{what}: microlp failed: {e:?}"),
    }
}

/// A downwash [`downwash::optimise::lp::Lp`] as built, solved by the simplex.
pub fn solve_lp(lp: &downwash::optimise::lp::Lp, what: &str) -> Simplex {
    let rows = lp
        .rows
        .iter()
        .map(|row| SimplexRow {
            terms: row.coefficients.clone(),
            equal: row.sense == downwash::optimise::lp::Sense::Equal,
            rhs: row.rhs,
        })
        .collect();
    solve(&lp.objective, rows, what)
}

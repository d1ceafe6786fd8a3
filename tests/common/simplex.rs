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

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array of numbers")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

fn indices(value: &serde_json::Value) -> Vec<usize> {
    value
        .as_array()
        .expect("an array of indices")
        .iter()
        .map(|v| v.as_u64().expect("an index") as usize)
        .collect()
}

/// Reads clarabel's JSON problem (`min q'x` s.t. `Ax + s = b`, `s` in zero then non-negative
/// cones; `P` must be empty) and solves it with the simplex.
pub fn solve_json(text: &str, file: &str) -> Simplex {
    let (q, rows) = read_json(text, file);
    solve(&q, rows, file)
}

/// [`solve_json`] through the problem's dual, `max -b'y` s.t. `A'y = -q`, `y >= 0` on the
/// inequality rows (free on the equalities): by strong duality its optimum is the primal's,
/// and a program of many rows over few variables has a dual whose basis is the variables'
/// count (the GLA programs: thousands of dense rows over a few hundred knots). The value
/// returned is the primal's optimum, `-min b'y`.
pub fn solve_json_dual(text: &str, file: &str) -> Simplex {
    let (q, rows) = read_json(text, file);
    let b: Vec<f64> = rows.iter().map(|r| r.rhs).collect();
    let mut dual: Vec<SimplexRow> = q
        .iter()
        .map(|&c| SimplexRow {
            terms: Vec::new(),
            equal: true,
            rhs: -c,
        })
        .collect();
    for (i, row) in rows.iter().enumerate() {
        for &(j, a) in &row.terms {
            dual[j].terms.push((i, a));
        }
        if !row.equal {
            dual.push(SimplexRow {
                terms: vec![(i, -1.0)],
                equal: false,
                rhs: 0.0,
            });
        }
    }
    match solve(&b, dual, file) {
        Simplex::Optimal(v) => Simplex::Optimal(-v),
        // A dual without a feasible point is a primal without a bounded optimum, and back.
        Simplex::Infeasible => Simplex::Unbounded,
        Simplex::Unbounded => Simplex::Infeasible,
    }
}

/// The objective and the rows of clarabel's JSON problem.
fn read_json(text: &str, file: &str) -> (Vec<f64>, Vec<SimplexRow>) {
    let data: serde_json::Value =
        serde_json::from_str(text).unwrap_or_else(|e| panic!("{file}: {e}"));
    assert!(
        data["P"]["nzval"].as_array().is_some_and(|v| v.is_empty()),
        "{file}: a quadratic term in an LP"
    );
    let q = numbers(&data["q"]);
    let a = &data["A"];
    let (m, n) = (
        a["m"].as_u64().unwrap() as usize,
        a["n"].as_u64().unwrap() as usize,
    );
    assert_eq!(n, q.len(), "{file}: columns of A against the length of q");
    let (colptr, rowval, nzval) = (
        indices(&a["colptr"]),
        indices(&a["rowval"]),
        numbers(&a["nzval"]),
    );
    let b = numbers(&data["b"]);
    let mut senses = Vec::with_capacity(m);
    for cone in data["cones"].as_array().unwrap() {
        let (sense, count) = if let Some(k) = cone.get("ZeroConeT") {
            (true, k.as_u64().unwrap())
        } else if let Some(k) = cone.get("NonnegativeConeT") {
            (false, k.as_u64().unwrap())
        } else {
            panic!("{file}: a cone other than zero or non-negative: {cone}");
        };
        senses.extend(std::iter::repeat_n(sense, count as usize));
    }
    assert_eq!(senses.len(), m, "{file}: cone sizes against the rows of A");
    let mut rows: Vec<SimplexRow> = senses
        .into_iter()
        .zip(b)
        .map(|(equal, rhs)| SimplexRow {
            terms: Vec::new(),
            equal,
            rhs,
        })
        .collect();
    for j in 0..n {
        for k in colptr[j]..colptr[j + 1] {
            rows[rowval[k]].terms.push((j, nzval[k]));
        }
    }
    (q, rows)
}

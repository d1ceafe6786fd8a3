//! The diagnosis of an infeasible program: the relaxable constraint families, alone or in
//! pairs, whose removal makes it feasible, and for each single family the least widening of
//! its bounds that does ([`Relaxation`]).

use super::interior::Clarabel;
use super::{Engine, Family, Lp, LpSolver, Sense};
use clarabel::solver::{IPSolver, SolverStatus};
use serde::Serialize;
use std::fmt;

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
pub(super) fn diagnose(lp: &Lp) -> Vec<Vec<Family>> {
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
pub(super) fn least_relaxation(lp: &Lp, family: Family) -> Option<Relaxation> {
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

impl Lp {
    /// The relaxable families of this program's rows, each once, in order.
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

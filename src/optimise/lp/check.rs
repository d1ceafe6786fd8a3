//! The acceptance of an optimum: its primal residual (each row on its own scale), its dual
//! residual and its duality gap, all from the problem as built, within [`ACCEPT`], and its
//! binding constraints with their duals.

use super::{ACCEPT, Binding, Lp, Sense, Solution, Status};

/// Slack and dual thresholds (rows of unit scale) of a binding constraint.
const BINDING_SLACK: f64 = 1e-6;
const BINDING_DUAL: f64 = 1e-9;

/// Residuals, gap and binding rows of `solution` (its `x` and `duals`, in the rows' order and
/// units) from the problem as built; `Failed` where one exceeds [`ACCEPT`]. Each row is read
/// on its own scale (its largest coefficient).
pub(super) fn check(lp: &Lp, solution: &mut Solution, engine: &str) {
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

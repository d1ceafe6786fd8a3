//! clarabel (an interior-point solver for convex cone programs) set up for one problem
//! shape: the rows scaled to unit largest coefficient, equalities first, the settings of a
//! first attempt and of its refined retry, and one solve read back in the rows' order and
//! units.

use super::check::check;
use super::{Lp, Sense, Solution, Status, infeasible};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// clarabel set up for one problem shape.
pub(super) struct Clarabel {
    /// Row order in clarabel: equalities first, then inequalities.
    order: Vec<usize>,
    scale: Vec<f64>,
    pub(super) solver: DefaultSolver<f64>,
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
    pub(super) fn new(lp: &Lp, refined: bool) -> Result<Self, String> {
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

    pub(super) fn update_rhs(&mut self, lp: &Lp) -> Result<(), String> {
        let b: Vec<f64> = self
            .order
            .iter()
            .zip(&self.scale)
            .map(|(&i, s)| lp.rows[i].rhs / s)
            .collect();
        self.solver.update_b(&b).map_err(|e| e.to_string())
    }

    /// One solve, checked against `lp` and, when infeasible, diagnosed.
    pub(super) fn solve(&mut self, lp: &Lp) -> Solution {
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

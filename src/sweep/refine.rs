//! The refinement of a layout's geometry (issue 10): a trust-region SQP over the region's
//! `(y1, y2, c_mov)` with `dy_cp` held, on the exact optimal value of the layout's MLA program,
//! and the gradient of that value from the program's duals (the envelope theorem).
//!
//! **The gradient.** At region parameters `theta` the MLA program is `min c(theta)'x` subject
//! to `A(theta) x <= b(theta)` (and equalities), with optimal value `J(theta)` and optimal
//! primal-dual pair `(x*, y*)`. Where the optimum is unique and its active set does not change,
//! `dJ/dtheta = d/dtheta [c'x* + y*'(A x* - b)]` at `(x*, y*)` held fixed (the envelope theorem;
//! e.g. Fiacco, *Introduction to Sensitivity and Stability Analysis in Nonlinear Programming*,
//! 1983, Thm. 3.4.1). The program's data depend on the region through the B-spline basis on the
//! panels (the coverage of a panel is continuous in the region's edges, so the data are), the
//! affine model built from it, and the HQ roll re-solved on that model (its budgets, Eq. 16,
//! and `M_beta,roll`, `M_beta,max`). [`envelope_gradient`] differentiates that data map by
//! forward differences and contracts it with `(x*, y*)`: the MLA program is solved once per
//! gradient, never at the perturbed regions (each perturbed side costs the model and the HQ
//! re-solve only). A side whose program has another shape (a strip entering the region, a
//! region off the surface) is replaced by the backward side.
//!
//! **The SQP.** The constraints are linear: the spec's ranges of `y1`, `y2` and `c_mov`, and the
//! band of spans `y2 - y1` in which the region keeps its number of spanwise control points (so
//! that the program keeps its shape and `dy_cp` stays the spec's). Each iteration solves, with
//! clarabel, the QP `min g'd + d'Bd / 2` over the constraints and the trust region
//! `|d|_inf <= Delta`, with `B` a damped-BFGS model (Powell, 1978) of the Hessian, and evaluates
//! the exact program at `theta + d`. A step is taken only if it lowers the exact value, so a
//! refined layout is never worse than the one it started from; the radius follows the ratio of
//! the actual to the predicted decrease. `J` has kinks where a panel strip enters or leaves the
//! region; the trust region and the acceptance test keep the iteration safe across them.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// The number of refined parameters: `y1, y2, c_mov`.
pub const N: usize = 3;

/// The linear constraints of the refinement: `lower <= theta <= upper` and
/// `span[0] <= theta[1] - theta[0] <= span[1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraints {
    pub lower: [f64; N],
    pub upper: [f64; N],
    pub span: [f64; 2],
}

impl Constraints {
    pub fn contains(&self, theta: &[f64; N]) -> bool {
        let span = theta[1] - theta[0];
        (0..N).all(|k| theta[k] >= self.lower[k] && theta[k] <= self.upper[k])
            && span >= self.span[0]
            && span <= self.span[1]
    }
}

/// What the SQP minimises.
pub trait Objective {
    /// The exact value at `theta`, or `None` where there is none (no roll, no trim).
    fn value(&mut self, theta: &[f64; N]) -> Option<f64>;
    /// The gradient at the last point whose value was asked for and accepted.
    fn gradient(&mut self, theta: &[f64; N]) -> Option<[f64; N]>;
}

/// Where the SQP stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub theta: [f64; N],
    pub value: f64,
    /// Steps taken (each lowered the value).
    pub steps: usize,
    /// Trial points evaluated.
    pub trials: usize,
}

/// The first trust radius, in the parameters' units (fractions of span and chord).
const FIRST_RADIUS: f64 = 0.02;
const LARGEST_RADIUS: f64 = 0.2;
/// Radii below this end the iteration: a hundredth of a percent of the span.
const SMALLEST_RADIUS: f64 = 1e-4;

/// The SQP from `theta` (inside `constraints`, with value `value`), at most `max_trials`
/// evaluations of the objective.
pub fn minimise(
    objective: &mut dyn Objective,
    theta: [f64; N],
    value: f64,
    constraints: &Constraints,
    max_trials: usize,
) -> Outcome {
    let mut at = Outcome {
        theta,
        value,
        steps: 0,
        trials: 0,
    };
    let Some(mut gradient) = objective.gradient(&theta) else {
        return at;
    };
    let scale = norm(&gradient).max(1e-12) / FIRST_RADIUS;
    let mut hessian = [[0.0; N]; N];
    for (k, row) in hessian.iter_mut().enumerate() {
        row[k] = scale;
    }
    let mut radius = FIRST_RADIUS;
    while at.trials < max_trials && radius >= SMALLEST_RADIUS {
        let Some(step) = qp_step(&gradient, &hessian, &at.theta, constraints, radius) else {
            break;
        };
        let predicted = -(dot(&gradient, &step) + 0.5 * dot(&step, &apply(&hessian, &step)));
        let length = step.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        if predicted <= 1e-12 * (1.0 + at.value.abs()) || length < 1e-12 {
            break;
        }
        let exact: [f64; N] = std::array::from_fn(|k| at.theta[k] + step[k]);
        // On a grid of 1e-7 where that stays inside: layouts a user can type.
        let rounded = exact.map(|t| (t * 1e7).round() / 1e7);
        let trial = if constraints.contains(&rounded) {
            rounded
        } else {
            exact
        };
        let step: [f64; N] = std::array::from_fn(|k| trial[k] - at.theta[k]);
        at.trials += 1;
        let actual = objective
            .value(&trial)
            .map_or(f64::NEG_INFINITY, |v| at.value - v);
        if actual <= 1e-12 * (1.0 + at.value.abs()) {
            radius = length / 4.0;
            continue;
        }
        let ratio = actual / predicted;
        at.theta = trial;
        at.value -= actual;
        at.steps += 1;
        let Some(next) = objective.gradient(&trial) else {
            break;
        };
        let change: [f64; N] = std::array::from_fn(|k| next[k] - gradient[k]);
        damped_bfgs(&mut hessian, &step, &change);
        gradient = next;
        if ratio < 0.25 {
            radius = length / 2.0;
        } else if ratio > 0.75 && length >= 0.99 * radius {
            radius = (2.0 * radius).min(LARGEST_RADIUS);
        }
    }
    at
}

fn dot(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn norm(a: &[f64; N]) -> f64 {
    dot(a, a).sqrt()
}

fn apply(m: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| dot(&m[i], v))
}

/// Powell's damped BFGS update, which keeps `B` positive definite whatever the curvature.
fn damped_bfgs(hessian: &mut [[f64; N]; N], step: &[f64; N], change: &[f64; N]) {
    let bs = apply(hessian, step);
    let sbs = dot(step, &bs);
    if sbs <= 0.0 {
        return;
    }
    let sy = dot(step, change);
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r: [f64; N] = std::array::from_fn(|k| theta * change[k] + (1.0 - theta) * bs[k]);
    let sr = dot(step, &r);
    if sr <= 0.0 {
        return;
    }
    for i in 0..N {
        for j in 0..N {
            hessian[i][j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
}

/// The QP step: `min g'd + d'Bd / 2` with `theta + d` inside `constraints` and `|d| <= radius`.
fn qp_step(
    gradient: &[f64; N],
    hessian: &[[f64; N]; N],
    theta: &[f64; N],
    constraints: &Constraints,
    radius: f64,
) -> Option<[f64; N]> {
    // Upper triangle of B, by columns.
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for j in 0..N {
        for (i, row) in hessian.iter().enumerate().take(j + 1) {
            rowval.push(i);
            nzval.push(0.5 * (row[j] + hessian[j][i]));
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(N, N, colptr, rowval, nzval);
    // Rows: d_k <= hi_k (N), -d_k <= -lo_k (N), d1 - d0 <= .., d0 - d1 <= ...
    let mut rows: Vec<([f64; N], f64)> = Vec::with_capacity(2 * N + 2);
    for k in 0..N {
        let hi = (constraints.upper[k] - theta[k]).min(radius).max(0.0);
        let lo = (constraints.lower[k] - theta[k]).max(-radius).min(0.0);
        let mut e = [0.0; N];
        e[k] = 1.0;
        rows.push((e, hi));
        e[k] = -1.0;
        rows.push((e, -lo));
    }
    let span = theta[1] - theta[0];
    rows.push(([-1.0, 1.0, 0.0], (constraints.span[1] - span).max(0.0)));
    rows.push(([1.0, -1.0, 0.0], (span - constraints.span[0]).max(0.0)));
    let m = rows.len();
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for j in 0..N {
        for (i, (a, _)) in rows.iter().enumerate() {
            if a[j] != 0.0 {
                rowval.push(i);
                nzval.push(a[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, N, colptr, rowval, nzval);
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-10)
        .build()
        .ok()?;
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, gradient, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let d = &solver.solution.x;
            let mut step: [f64; N] = std::array::from_fn(|k| d[k]);
            // The interior point may stop a hair outside a bound: shrink towards theta, which
            // is inside (the set is convex).
            let mut shrink = 1e-9;
            while !constraints.contains(&std::array::from_fn(|k| theta[k] + step[k])) {
                if shrink > 0.5 {
                    return None;
                }
                step = step.map(|d| d * (1.0 - shrink));
                shrink *= 4.0;
            }
            Some(step)
        }
        _ => None,
    }
}

/// `dJ/dtheta` by the envelope theorem: `lagrangian(theta)` is the Lagrangian of the program
/// at `theta` evaluated at the base point's optimal primal-dual pair (plus any constant term of
/// the value), `None` where the program there has no such point or another shape; `base` is
/// its value at `theta` itself. Forward differences of step `h` (the data map is smooth on that
/// scale, and each side costs an HQ re-solve), backward where the forward side is missing;
/// `None` for a parameter with neither side.
pub fn envelope_gradient(
    theta: &[f64; N],
    h: f64,
    base: f64,
    lagrangian: impl Fn(&[f64; N]) -> Option<f64> + Sync,
) -> Option<[f64; N]> {
    use rayon::prelude::*;
    let moved = |k: usize, step: f64| {
        let mut t = *theta;
        t[k] += step;
        t
    };
    // The perturbed programs are independent: built side by side.
    let sides: Vec<Option<f64>> = (0..N)
        .into_par_iter()
        .map(|k| {
            lagrangian(&moved(k, h))
                .map(|p| (p - base) / h)
                .or_else(|| lagrangian(&moved(k, -h)).map(|m| (base - m) / h))
        })
        .collect();
    let mut gradient = [0.0; N];
    for (g, side) in gradient.iter_mut().zip(sides) {
        *g = side?;
    }
    Some(gradient)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A convex quadratic `sum_k a_k (theta_k - c_k)^2` with an exact gradient.
    struct Bowl {
        weights: [f64; N],
        centre: [f64; N],
        evaluations: usize,
    }

    impl Objective for Bowl {
        fn value(&mut self, theta: &[f64; N]) -> Option<f64> {
            self.evaluations += 1;
            Some(
                (0..N)
                    .map(|k| self.weights[k] * (theta[k] - self.centre[k]).powi(2))
                    .sum(),
            )
        }
        fn gradient(&mut self, theta: &[f64; N]) -> Option<[f64; N]> {
            Some(std::array::from_fn(|k| {
                2.0 * self.weights[k] * (theta[k] - self.centre[k])
            }))
        }
    }

    #[test]
    fn sqp_reaches_the_constrained_minimum_of_a_quadratic() {
        // Unconstrained minimum (0.3, 0.9, 0.5); the span band 0.2 <= y2 - y1 <= 0.5 and
        // c_mov <= 0.35 cut it off. With equal weights on y1 and y2 the minimum on the band
        // edge y2 - y1 = 0.5 is at y1 = 0.35, y2 = 0.85 (closed form), c_mov = 0.35.
        let mut bowl = Bowl {
            weights: [1.0, 1.0, 3.0],
            centre: [0.3, 0.9, 0.5],
            evaluations: 0,
        };
        let constraints = Constraints {
            lower: [0.0, 0.4, 0.1],
            upper: [0.6, 1.0, 0.35],
            span: [0.2, 0.5],
        };
        let start = [0.4, 0.7, 0.2];
        let value = bowl.value(&start).expect("a value");
        let outcome = minimise(&mut bowl, start, value, &constraints, 60);
        let expected = [0.35, 0.85, 0.35];
        for k in 0..N {
            assert!(
                (outcome.theta[k] - expected[k]).abs() < 1e-4,
                "{:?} against {expected:?}",
                outcome.theta
            );
        }
        assert!(constraints.contains(&outcome.theta));
        assert!(outcome.value < value);
    }

    #[test]
    fn envelope_gradient_of_a_parametric_lp_matches_its_closed_form() {
        // min -x s.t. x <= theta0 + 2 theta1 (dual y = 1): J = -(theta0 + 2 theta1), and
        // theta2 does not enter. The Lagrangian at (x*, y*) = (b, 1) is -x + (x - b(theta)).
        let theta = [0.3, 0.4, 0.2];
        let rhs = |t: &[f64; N]| t[0] + 2.0 * t[1];
        let x = rhs(&theta);
        let gradient =
            envelope_gradient(&theta, 1e-5, -x, |t| Some(-x + (x - rhs(t)))).expect("a gradient");
        for (g, e) in gradient.iter().zip([-1.0, -2.0, 0.0]) {
            assert!((g - e).abs() < 1e-9, "{gradient:?}");
        }
        // The forward side missing: backward, still exact for data linear in theta.
        let one_sided =
            envelope_gradient(&theta, 1e-5, -x, |t| (t[0] <= theta[0]).then(|| -rhs(t)))
                .expect("a gradient");
        assert!((one_sided[0] + 1.0).abs() < 1e-9, "{one_sided:?}");
    }
}

//! The SQP's model and its step (module docs of [`super`], "The model"): each parameter's
//! slope as the QP treats it (smooth, a convex kink split into its sides, or one side only),
//! the QP `min v + d'Bd / 2` over the cuts, the constraints and the trust region, solved by
//! clarabel, and Powell's damped BFGS update of `B`.

use super::{Constraints, Derivative, Gradient, N};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

fn dot(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn apply(m: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| dot(&m[i], v))
}

/// The model's linear change along `step`: each parameter's slope on the side it moves to.
fn model_linear(gradient: &Gradient, step: &[f64; N]) -> f64 {
    (0..N)
        .map(|k| {
            if step[k] == 0.0 {
                0.0
            } else {
                gradient[k].towards(step[k]).unwrap_or(f64::INFINITY) * step[k]
            }
        })
        .sum()
}

/// Powell's damped BFGS update, which keeps `B` positive definite whatever the curvature.
pub(super) fn damped_bfgs(hessian: &mut [[f64; N]; N], step: &[f64; N], change: &[f64; N]) {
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

/// How the QP treats one parameter's slope.
enum Linear {
    /// `g d`, either sign.
    Both(f64),
    /// A convex kink: `f d+ - b d-`, with `d = d+ - d-`.
    Split { backward: f64, forward: f64 },
    /// One side only: `g d` with `d` of sign `sign` (or `d = 0` for sign 0).
    OneSide(f64, f64),
}

fn linear(derivative: &Derivative) -> Linear {
    match *derivative {
        Derivative::Smooth(g) => Linear::Both(g),
        Derivative::Kink {
            backward: Some(b),
            forward: Some(f),
        } if b <= f => Linear::Split {
            backward: b,
            forward: f,
        },
        Derivative::Kink {
            backward: Some(b),
            forward: Some(f),
        } => {
            // A ridge: both sides descend; the steeper one.
            if -f >= b {
                Linear::OneSide(f, 1.0)
            } else {
                Linear::OneSide(b, -1.0)
            }
        }
        Derivative::Kink {
            backward: None,
            forward: Some(f),
        } => Linear::OneSide(f, 1.0),
        Derivative::Kink {
            backward: Some(b),
            forward: None,
        } => Linear::OneSide(b, -1.0),
        Derivative::Kink { .. } => Linear::OneSide(0.0, 0.0),
    }
}

/// The QP step: `min v + d'Bd / 2` with `v` above the model of the slopes here (each
/// parameter's as [`linear`] treats it) and above every cut `s'd - alpha`, `theta + d`
/// inside `constraints` and `|d| <= radius`. Returns the step and the decrease the model
/// promises, `-(v + d'Bd / 2)`.
pub(super) fn qp_step(
    gradient: &Gradient,
    cuts: &[([f64; N], f64)],
    hessian: &[[f64; N]; N],
    theta: &[f64; N],
    constraints: &Constraints,
    radius: f64,
) -> Option<([f64; N], f64)> {
    let linears: Vec<Linear> = gradient.iter().map(linear).collect();
    // Variables: d (N), then d+ and d- of each split parameter, then v.
    let splits: Vec<usize> = (0..N)
        .filter(|&k| matches!(linears[k], Linear::Split { .. }))
        .collect();
    let v = N + 2 * splits.len();
    let n = v + 1;
    let mut cost = vec![0.0; n];
    cost[v] = 1.0;
    let p = upper_hessian(hessian, n);
    let (mut rows, n_equal) = model_rows(&linears, &splits, cuts, radius);
    let boxes = trust_boxes(&linears, theta, constraints, radius);
    for (k, [lo, hi]) in boxes.iter().enumerate() {
        rows.push((vec![(k, 1.0)], *hi));
        rows.push((vec![(k, -1.0)], -lo));
    }
    let span = theta[1] - theta[0];
    rows.push((
        vec![(0, -1.0), (1, 1.0)],
        (constraints.span[1] - span).max(0.0),
    ));
    rows.push((
        vec![(0, 1.0), (1, -1.0)],
        (span - constraints.span[0]).max(0.0),
    ));
    let d = solve(&p, &cost, &rows, n_equal)?;
    // The interior point stops a hair inside or outside the box: onto it, then towards theta
    // (inside, and the set is convex) until the span band holds too.
    let mut step: [f64; N] = std::array::from_fn(|k| d[k].clamp(boxes[k][0], boxes[k][1]));
    let mut shrink = 1e-9;
    while !constraints.contains(&std::array::from_fn(|k| theta[k] + step[k])) {
        if shrink > 0.5 {
            return Some(([0.0; N], 0.0));
        }
        step = step.map(|d| d * (1.0 - shrink));
        shrink *= 4.0;
    }
    // The decrease the model promises for the step as taken (the cuts included).
    let curvature = 0.5 * dot(&step, &apply(hessian, &step));
    let here = model_linear(gradient, &step);
    let cut = cuts
        .iter()
        .map(|(slopes, alpha)| dot(slopes, &step) - alpha)
        .fold(here, f64::max);
    Some((step, -(cut + curvature)))
}

/// A row `a'x <= b` (or `= b`) as `(a, b)`, `a` by `(variable, coefficient)`.
type QpRow = (Vec<(usize, f64)>, f64);

/// The upper triangle of `B`, by columns (only on `d`), in a QP of `n` variables.
fn upper_hessian(hessian: &[[f64; N]; N], n: usize) -> CscMatrix<f64> {
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for j in 0..n {
        if j < N {
            for (i, row) in hessian.iter().enumerate().take(j + 1) {
                rowval.push(i);
                nzval.push(0.5 * (row[j] + hessian[j][i]));
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// The equality rows first (`d_k - d+ + d- = 0` per split), then the model's and the cuts'
/// rows under `v`, and the split sides' `0 <= d+, d- <= radius`; with the number of
/// equalities.
fn model_rows(
    linears: &[Linear],
    splits: &[usize],
    cuts: &[([f64; N], f64)],
    radius: f64,
) -> (Vec<QpRow>, usize) {
    let v = N + 2 * splits.len();
    let mut rows: Vec<QpRow> = Vec::new();
    for (s, &k) in splits.iter().enumerate() {
        rows.push((vec![(k, 1.0), (N + 2 * s, -1.0), (N + 2 * s + 1, 1.0)], 0.0));
    }
    let n_equal = rows.len();
    // The model here: sum of each parameter's linear part <= v.
    let mut model = vec![(v, -1.0)];
    for (k, l) in linears.iter().enumerate() {
        match *l {
            Linear::Both(g) | Linear::OneSide(g, _) => model.push((k, g)),
            Linear::Split { .. } => {}
        }
    }
    for (s, &k) in splits.iter().enumerate() {
        if let Linear::Split { backward, forward } = linears[k] {
            model.push((N + 2 * s, forward));
            model.push((N + 2 * s + 1, -backward));
        }
    }
    rows.push((model, 0.0));
    for (slopes, alpha) in cuts {
        let mut cut: Vec<(usize, f64)> = (0..N).map(|k| (k, slopes[k])).collect();
        cut.push((v, -1.0));
        rows.push((cut, *alpha));
    }
    for (s, _) in splits.iter().enumerate() {
        for side in [N + 2 * s, N + 2 * s + 1] {
            rows.push((vec![(side, -1.0)], 0.0));
            rows.push((vec![(side, 1.0)], radius));
        }
    }
    (rows, n_equal)
}

/// Each parameter's step bounds `[lo, hi]`: the constraints' bounds and the trust region,
/// closed on the side a one-sided slope does not allow.
fn trust_boxes(
    linears: &[Linear],
    theta: &[f64; N],
    constraints: &Constraints,
    radius: f64,
) -> Vec<[f64; 2]> {
    linears
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let mut hi = (constraints.upper[k] - theta[k]).min(radius).max(0.0);
            let mut lo = (constraints.lower[k] - theta[k]).max(-radius).min(0.0);
            if let Linear::OneSide(_, sign) = *l {
                if sign <= 0.0 {
                    hi = 0.0;
                }
                if sign >= 0.0 {
                    lo = 0.0;
                }
            }
            [lo, hi]
        })
        .collect()
}

/// The QP `min x'Px / 2 + cost'x` over `rows` (the first `n_equal` equalities) by clarabel:
/// its `x`, or `None` where it is not solved.
fn solve(p: &CscMatrix<f64>, cost: &[f64], rows: &[QpRow], n_equal: usize) -> Option<Vec<f64>> {
    let (m, n) = (rows.len(), cost.len());
    let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (i, (a, _)) in rows.iter().enumerate() {
        for &(j, value) in a {
            columns[j].push((i, value));
        }
    }
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for column in &columns {
        for &(i, value) in column {
            rowval.push(i);
            nzval.push(value);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-14)
        .tol_gap_rel(1e-10)
        .build()
        .ok()?;
    let cones = [
        SupportedConeT::ZeroConeT(n_equal),
        SupportedConeT::NonnegativeConeT(m - n_equal),
    ];
    let mut solver = DefaultSolver::new(p, cost, &a, &b, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    Some(solver.solution.x.clone())
}

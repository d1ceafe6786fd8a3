//! The refinement of a layout's geometry (issue 10, made exact in issue 32): a trust-region
//! SQP over the region's `(y1, y2, c_mov)` with `dy_cp` held, on the exact optimal value of the
//! layout's programs, with the slopes of that value taken from the programs' data along the
//! optimum's active sets ([`crate::sweep::execute`]'s layouts; this module knows only numbers).
//!
//! **The model.** Each iteration solves, with clarabel, the QP `min m(d) + d'Bd / 2` over the
//! constraints and the trust region `|d|_inf <= Delta`, with `B` a damped-BFGS model of the
//! Hessian (Powell, 1978), and evaluates the exact value at `theta + d`. The linear part `m`
//! is `g'd` in the parameters whose slope is [`Derivative::Smooth`]. At a
//! [`Derivative::Kink`] (an active set switches within the differences' step, or a strip
//! enters the region) it takes each side's own slope: `f d+ - b d-` with `d = d+ - d-`,
//! `d+, d- >= 0`, where the backward slope `b` is at most the forward one `f` (a convex kink;
//! a valley where `b <= 0 <= f`, from which neither side descends), and where `b > f` (a ridge,
//! both sides descending) the step keeps to the steeper side; a side that has no value (off
//! the surface) is closed. So no step is taken on a slope averaged across a kink.
//!
//! **Acceptance.** A step is taken only if the exact value falls by more than its noise,
//! [`NOISE`] `|J|` (1e-7: ten times the shifts of about 1e-8 that the HQ tie-break's vertex
//! switches make in a polished value), so a refined layout is never worse than the one it
//! started from and never moves on noise; the radius follows the ratio of the actual to the
//! predicted decrease.
//!
//! **Pattern steps.** Where the model promises nothing more, one trial extends the way the last
//! run of steps came (Hooke and Jeeves' pattern move, shortened to stay inside): the value has
//! a ripple per panel strip and jumps where the HQ tie-break switches, and on a slope that
//! goes on falling past a ripple this step finds the lower ground the model cannot see. Taken
//! only on a decrease above the noise, it restarts the SQP there; otherwise the SQP ends.
//!
//! **Stopping.** [`Stop`] says why it ended: the model promises no decrease above the noise
//! (**converged**; **at a bound** where a parameter that would still descend lies on the
//! sweep's range or the span band that keeps the count of spanwise control points; **at a
//! kink** where one is a valley kink), the radius fell below [`SMALLEST_RADIUS`] with no step
//! accepted at it (**converged**: no step down to 1e-5 of the span and chord lowers the value
//! by more than the noise), or the budget of trial layouts was spent (**out of trials**).

mod qp;

use qp::{damped_bfgs, qp_step};

/// The number of refined parameters: `y1, y2, c_mov`.
pub const N: usize = 3;

/// The relative decrease below which a step is noise. The values are polished optima, smooth
/// to rounding (1e-12) between switches of their active sets, and the HQ tie-break's vertex
/// switches move them by about 1e-8; ten times that is the accepted solves' own relative
/// tolerance ([`crate::optimise::lp::ACCEPT`]). Unpolished interior-point re-solves, accurate
/// to that tolerance only, would need ten times more.
pub const NOISE: f64 = crate::optimise::lp::ACCEPT;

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

    /// Whether `theta` can move by `length` in parameter `k`'s direction `sign` and stay inside.
    fn can_move(&self, theta: &[f64; N], k: usize, sign: f64, length: f64) -> bool {
        let mut moved = *theta;
        moved[k] += sign * length;
        self.contains(&moved)
    }
}

/// The value's slope in one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Derivative {
    Smooth(f64),
    /// The slope on each side of a kink, `None` for a side without a value.
    Kink {
        backward: Option<f64>,
        forward: Option<f64>,
    },
}

impl Derivative {
    /// The slope a step of sign `sign` meets (the smooth one on either side).
    fn towards(&self, sign: f64) -> Option<f64> {
        match *self {
            Derivative::Smooth(g) => Some(g),
            Derivative::Kink { backward, forward } => {
                if sign >= 0.0 {
                    forward
                } else {
                    backward
                }
            }
        }
    }

    /// The steepest rate of descent from here along either direction, and that direction
    /// (0 where neither descends).
    fn descent(&self) -> (f64, f64) {
        let forward = self.towards(1.0).map_or(0.0, |f| -f);
        let backward = self.towards(-1.0).unwrap_or(0.0);
        if forward >= backward && forward > 0.0 {
            (forward, 1.0)
        } else if backward > 0.0 {
            (backward, -1.0)
        } else {
            (0.0, 0.0)
        }
    }
}

/// The value's slopes in the `N` parameters.
pub type Gradient = [Derivative; N];

/// What the SQP minimises.
pub trait Objective {
    /// The exact value at `theta`, or `None` where there is none (no roll, no trim).
    fn value(&mut self, theta: &[f64; N]) -> Option<f64>;
    /// The slopes at `theta`, the last point whose value was asked for.
    fn gradient(&mut self, theta: &[f64; N]) -> Option<Gradient>;
}

/// Why the SQP stopped (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    Converged,
    AtBound,
    AtKink,
    OutOfTrials,
    /// The slopes could not be taken (no value near the point): at the start, the layout is
    /// not refined; after a step, it ends where that step took it.
    NoGradient,
}

impl Stop {
    pub fn name(self) -> &'static str {
        match self {
            Stop::Converged => "converged",
            Stop::AtBound => "at a bound",
            Stop::AtKink => "at a kink",
            Stop::OutOfTrials => "out of trials",
            Stop::NoGradient => "no gradient",
        }
    }
}

/// Where the SQP stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub theta: [f64; N],
    pub value: f64,
    /// Steps taken (each lowered the value by more than the noise).
    pub steps: usize,
    /// Trial points evaluated.
    pub trials: usize,
    pub stop: Stop,
}

/// The first trust radius, in the parameters' units (fractions of span and chord).
const FIRST_RADIUS: f64 = 0.02;
const LARGEST_RADIUS: f64 = 0.2;
/// Radii below this end the iteration: 1e-5 of the span, 0.3 mm on the reference aircraft.
pub const SMALLEST_RADIUS: f64 = 1e-5;
/// The downshift of a cut per squared distance, relative to the value (see [`Plane::cut`]).
const DOWNSHIFT: f64 = 1.0;

/// The most cutting planes of rejected trials the model keeps.
const BUNDLE: usize = 8;

/// A cutting plane from a rejected trial: the value and slopes there.
#[derive(Debug, Clone, Copy)]
struct Plane {
    theta: [f64; N],
    value: f64,
    slopes: Gradient,
}

impl Plane {
    /// The plane as a cut at `theta` (value `value`): `J(theta + d) >= value + s'd - alpha`
    /// with each slope taken on the side that faces `theta` and `alpha >= 0` the plane's
    /// distance below the value there: its linearisation error, made non-negative so that
    /// the cut never excludes staying put, and at least [`DOWNSHIFT`] `|J| |theta - t|^2`, so
    /// that a plane from farther away (another piece of a value that is not convex, perhaps
    /// beyond a jump of the HQ tie-break) constrains the step less (the downshifting of
    /// non-convex bundle methods; Kiwiel, *Methods of Descent for Nondifferentiable
    /// Optimization*, 1985, ch. 4). `None` where a slope facing `theta` has no value.
    fn cut(&self, theta: &[f64; N], value: f64) -> Option<([f64; N], f64)> {
        let mut slopes = [0.0; N];
        let mut offset = self.value;
        for k in 0..N {
            let towards = theta[k] - self.theta[k];
            slopes[k] = match self.slopes[k] {
                // Level with `theta` in this parameter: either side serves.
                Derivative::Kink { backward, forward } if towards == 0.0 => forward.or(backward)?,
                slope => slope.towards(towards)?,
            };
            offset += slopes[k] * towards;
        }
        let distance: f64 = (0..N).map(|k| (theta[k] - self.theta[k]).powi(2)).sum();
        Some((
            slopes,
            (value - offset)
                .abs()
                .max(DOWNSHIFT * value.abs() * distance),
        ))
    }
}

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
        stop: Stop::NoGradient,
    };
    let Some(mut gradient) = objective.gradient(&theta) else {
        return at;
    };
    let mut hessian = first_hessian(&gradient);
    let mut radius = FIRST_RADIUS;
    let mut bundle: Vec<Plane> = Vec::new();
    // Where the current run of SQP steps began: the pattern step extends the way from it.
    let mut anchor = theta;
    // Why the SQP found no step, once it is stationary.
    let mut stationary: Option<Stop> = None;
    loop {
        let noise = NOISE * at.value.abs().max(1e-12);
        if radius < SMALLEST_RADIUS {
            stationary = Some(Stop::Converged);
        }
        if let Some(why) = stationary.take() {
            at.stop = why;
            // A pattern step, or the end.
            let Some(trial) =
                pattern_step(&anchor, &at.theta, constraints).filter(|_| at.trials < max_trials)
            else {
                break;
            };
            at.trials += 1;
            match objective.value(&trial) {
                Some(v) if v < at.value - noise => {
                    let Some(next) = objective.gradient(&trial) else {
                        at.stop = Stop::NoGradient;
                        break;
                    };
                    (anchor, at.theta, at.value, gradient) = (at.theta, trial, v, next);
                    at.steps += 1;
                    radius = FIRST_RADIUS;
                    bundle.clear();
                    continue;
                }
                _ => break,
            }
        }
        let cuts: Vec<([f64; N], f64)> = bundle
            .iter()
            .filter_map(|p| p.cut(&at.theta, at.value))
            .collect();
        let step = qp_step(&gradient, &cuts, &hessian, &at.theta, constraints, radius);
        let Some((step, predicted)) = step.filter(|(_, predicted)| *predicted > noise) else {
            stationary = Some(why_stationary(&gradient, &at.theta, constraints, noise));
            continue;
        };
        if at.trials >= max_trials {
            at.stop = Stop::OutOfTrials;
            break;
        }
        let length = step.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        let trial = trial_of(&at.theta, &step, constraints);
        let step: [f64; N] = std::array::from_fn(|k| trial[k] - at.theta[k]);
        at.trials += 1;
        let trial_value = objective.value(&trial);
        let actual = trial_value.map_or(f64::NEG_INFINITY, |v| at.value - v);
        if actual <= noise {
            // A null step: the trial's slopes cut the model where it promised too much.
            if let Some(slopes) = trial_value.and_then(|_| objective.gradient(&trial)) {
                let value = trial_value.unwrap_or_default();
                keep_plane(
                    &mut bundle,
                    Plane {
                        theta: trial,
                        value,
                        slopes,
                    },
                );
            }
            radius = length / 2.0;
            continue;
        }
        let ratio = actual / predicted;
        at.theta = trial;
        at.value -= actual;
        at.steps += 1;
        let Some(next) = objective.gradient(&trial) else {
            at.stop = Stop::NoGradient;
            break;
        };
        damped_bfgs(&mut hessian, &step, &slope_change(&next, &gradient, &step));
        gradient = next;
        bundle.retain(|p| (0..N).all(|k| (p.theta[k] - at.theta[k]).abs() <= LARGEST_RADIUS));
        radius = next_radius(radius, ratio, length);
    }
    at
}

/// The first model of the Hessian: the identity scaled so that the first trust radius is
/// the gradient's steepest-descent step.
fn first_hessian(gradient: &Gradient) -> [[f64; N]; N] {
    let scale = gradient
        .iter()
        .map(|d| d.descent().0.powi(2))
        .sum::<f64>()
        .sqrt()
        .max(1e-12)
        / FIRST_RADIUS;
    let mut hessian = [[0.0; N]; N];
    for (k, row) in hessian.iter_mut().enumerate() {
        row[k] = scale;
    }
    hessian
}

/// The trial layout of `step` from `theta`: on a grid of 1e-7 where that stays inside
/// (layouts a user can type), `theta + step` otherwise.
fn trial_of(theta: &[f64; N], step: &[f64; N], constraints: &Constraints) -> [f64; N] {
    let exact: [f64; N] = std::array::from_fn(|k| theta[k] + step[k]);
    let rounded = exact.map(|t| (t * 1e7).round() / 1e7);
    if constraints.contains(&rounded) && rounded != *theta {
        rounded
    } else {
        exact
    }
}

/// Keeps the plane of a rejected trial, dropping the oldest beyond [`BUNDLE`].
fn keep_plane(bundle: &mut Vec<Plane>, plane: Plane) {
    if bundle.len() == BUNDLE {
        bundle.remove(0);
    }
    bundle.push(plane);
}

/// The change of each parameter's slope over an accepted `step`, each on the side it moved
/// to (zero where a side has no value), for the BFGS update.
fn slope_change(next: &Gradient, gradient: &Gradient, step: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|k| {
        let sign = step[k].signum();
        next[k].towards(sign).unwrap_or(0.0) - gradient[k].towards(sign).unwrap_or(0.0)
    })
}

/// The trust radius after a step of `length` whose actual decrease is `ratio` times the
/// predicted one.
fn next_radius(radius: f64, ratio: f64, length: f64) -> f64 {
    if ratio < 0.25 {
        length / 2.0
    } else if ratio > 0.75 && length >= 0.99 * radius {
        (2.0 * radius).min(LARGEST_RADIUS)
    } else {
        radius
    }
}

/// The pattern step of Hooke and Jeeves (1961) from a stationary `theta`: as far again along
/// the way the SQP came from `anchor`, shortened to stay inside `constraints`; `None` where it
/// came no way. The value is not convex (a ripple per panel strip, and the HQ tie-break's
/// jumps): where the SQP stops in a ripple on a slope that goes on falling, this step looks
/// past it in the direction the descent took.
fn pattern_step(
    anchor: &[f64; N],
    theta: &[f64; N],
    constraints: &Constraints,
) -> Option<[f64; N]> {
    let way: [f64; N] = std::array::from_fn(|k| theta[k] - anchor[k]);
    if way.iter().all(|d| d.abs() < SMALLEST_RADIUS) {
        return None;
    }
    let mut fraction = 1.0;
    while fraction >= 1.0 / 64.0 {
        let trial: [f64; N] = std::array::from_fn(|k| theta[k] + fraction * way[k]);
        let rounded = trial.map(|t| (t * 1e7).round() / 1e7);
        for candidate in [rounded, trial] {
            if constraints.contains(&candidate) && candidate != *theta {
                return Some(candidate);
            }
        }
        fraction /= 2.0;
    }
    None
}

/// Why no step promises a decrease above `noise`: a parameter that would descend is held by
/// a constraint (at a bound), or one sits in a valley kink (at a kink), or neither.
fn why_stationary(
    gradient: &Gradient,
    theta: &[f64; N],
    constraints: &Constraints,
    noise: f64,
) -> Stop {
    // A slope matters if a step of the largest radius along it would beat the noise.
    let matters = |rate: f64| rate * LARGEST_RADIUS > noise;
    let held = (0..N).any(|k| {
        let (rate, sign) = gradient[k].descent();
        let closed = matches!(
            gradient[k],
            Derivative::Kink { backward: None, .. } | Derivative::Kink { forward: None, .. }
        );
        (matters(rate) && !constraints.can_move(theta, k, sign, SMALLEST_RADIUS))
            || (closed && sign == 0.0)
    });
    // A side without a value is a bound of the layouts (off the surface), not a kink.
    let valley = gradient.iter().any(|d| match *d {
        Derivative::Kink {
            backward: Some(b),
            forward: Some(f),
        } => d.descent().1 == 0.0 && (matters(b.abs()) || matters(f.abs())),
        _ => false,
    });
    if held {
        Stop::AtBound
    } else if valley {
        Stop::AtKink
    } else {
        Stop::Converged
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sum_k a_k (theta_k - c_k)^2 + kink |theta_0 - c_0|` with its exact slopes: a kink in
    /// `theta_0` within `1e-6` of `c_0` (as the layouts' slopes report one within their step).
    struct Bowl {
        weights: [f64; N],
        centre: [f64; N],
        kink: f64,
    }

    impl Objective for Bowl {
        fn value(&mut self, theta: &[f64; N]) -> Option<f64> {
            let quadratic: f64 = (0..N)
                .map(|k| self.weights[k] * (theta[k] - self.centre[k]).powi(2))
                .sum();
            Some(quadratic + self.kink * (theta[0] - self.centre[0]).abs())
        }
        fn gradient(&mut self, theta: &[f64; N]) -> Option<Gradient> {
            Some(std::array::from_fn(|k| {
                let smooth = 2.0 * self.weights[k] * (theta[k] - self.centre[k]);
                let offset = theta[k] - self.centre[k];
                match k {
                    0 if self.kink > 0.0 && offset.abs() <= 1e-6 => Derivative::Kink {
                        backward: Some(smooth - self.kink),
                        forward: Some(smooth + self.kink),
                    },
                    0 => Derivative::Smooth(smooth + self.kink * offset.signum()),
                    _ => Derivative::Smooth(smooth),
                }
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
            kink: 0.0,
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
        assert_eq!(outcome.stop, Stop::AtBound, "{outcome:?}");
    }

    #[test]
    fn sqp_stops_in_a_valley_kink_and_never_steps_on_an_averaged_slope() {
        // min (t0 - 0.31)^2 + 0.5 |t0 - 0.31| + (t1 - 0.8)^2 + (t2 - 0.2)^2: the minimum is
        // the kink's point (0.31, 0.8, 0.2) (closed form: the slope's jump, 1, brackets 0).
        let mut bowl = Bowl {
            weights: [1.0, 1.0, 1.0],
            centre: [0.31, 0.8, 0.2],
            kink: 0.5,
        };
        let constraints = Constraints {
            lower: [0.0, 0.5, 0.1],
            upper: [0.5, 1.0, 0.35],
            span: [0.1, 0.9],
        };
        let start = [0.36, 0.75, 0.25];
        let value = bowl.value(&start).expect("a value");
        let outcome = minimise(&mut bowl, start, value, &constraints, 80);
        for k in 0..N {
            assert!(
                (outcome.theta[k] - bowl.centre[k]).abs() < 1e-5,
                "{outcome:?}"
            );
        }
        assert!(
            matches!(outcome.stop, Stop::AtKink | Stop::Converged),
            "{outcome:?}"
        );
        // At the kink the model's linear part is each side's slope: a step either way
        // promises a rise, so there is none.
        let at_kink = bowl.gradient(&bowl.centre.clone()).expect("slopes");
        let curvature = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
        let (step, predicted) =
            qp_step(&at_kink, &[], &curvature, &bowl.centre, &constraints, 0.01).expect("a step");
        assert!(predicted < 1e-9, "{predicted}");
        assert!(step[0].abs() < 1e-9, "{step:?}");
        assert_eq!(
            why_stationary(&at_kink, &bowl.centre, &constraints, 1e-9),
            Stop::AtKink
        );
    }

    #[test]
    fn a_one_sided_slope_closes_the_side_without_a_value() {
        // No forward value (the region's edge at the surface's tip): the step may only go
        // backward, and only where that descends.
        let gradient = [
            Derivative::Kink {
                backward: Some(-1.0),
                forward: None,
            },
            Derivative::Smooth(0.0),
            Derivative::Smooth(0.0),
        ];
        let constraints = Constraints {
            lower: [0.0, 0.0, 0.1],
            upper: [1.0, 1.0, 0.35],
            span: [0.0, 1.0],
        };
        let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let theta = [0.5, 0.9, 0.2];
        let (step, _) =
            qp_step(&gradient, &[], &identity, &theta, &constraints, 0.1).expect("a step");
        assert!(
            step[0].abs() < 1e-9,
            "descends only forward, which is closed: {step:?}"
        );
        let descending = [
            Derivative::Kink {
                backward: Some(1.0),
                forward: None,
            },
            Derivative::Smooth(0.0),
            Derivative::Smooth(0.0),
        ];
        let (step, _) =
            qp_step(&descending, &[], &identity, &theta, &constraints, 0.1).expect("a step");
        // min d + d^2/2 over d <= 0 with |d| <= 0.1: d = -0.1 (closed form: the unconstrained
        // minimum, d = -1, is outside the radius).
        assert!((step[0] + 0.1).abs() < 1e-6, "{step:?}");
    }
}

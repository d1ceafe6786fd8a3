//! The rows a schedule breaks: each channel's violation over every sample of the window, the
//! local maxima a round takes in, and the count and worst of those left out of a program
//! that stopped at `max_rounds`.

use super::program::{Block, hinge_row_scale};
use super::{
    GlaIndex, GlaPoint, HINGE_ROWS_PER_ROUND, NEAR, NEAR_LOADS, ROWS_PER_ROUND, VIOLATION,
};
use crate::optimise::problem::HINGE_UNIT_NM;

/// Channel `c`'s violation of its rows at every sample of the window, for its increments `y`
/// under the knot values `x`, as a fraction of the row's scale (the RBM epigraph's
/// `|dRBM_clean|`, or the envelope's larger bound): positive where `x` breaks the row.
fn violation(
    point: &GlaPoint,
    index: &GlaIndex,
    c: usize,
    y: &[f64],
    x: &[f64],
    rbm_scale: f64,
) -> Vec<f64> {
    if c == 0 {
        let r = x[index.rbm];
        y.iter().map(|v| v.abs() / rbm_scale - r).collect()
    } else if point.strip_of(c).is_some() {
        let j = point.strip_of(c).expect("a strip's channel");
        let (one_g, t) = (
            point.hinges[j].one_g,
            x[index.hinge.start + j] * HINGE_UNIT_NM,
        );
        let scale = hinge_row_scale(point);
        y.iter().map(|v| ((one_g + v).abs() - t) / scale).collect()
    } else {
        let m = &point.monitors[c - 1];
        let scale = m.bounds[0].abs().max(m.bounds[1].abs()).max(1.0);
        y.iter()
            .map(|v| {
                let total = m.one_g + v;
                (total - m.bounds[1]).max(m.bounds[0] - total) / scale
            })
            .collect()
    }
}

/// The samples of each channel whose rows `x` breaks: the largest local maxima of the
/// violation, at most [`ROWS_PER_ROUND`] per channel and side; with them, in a channel that has
/// any, the local maxima within [`NEAR`] of binding (on the reference aircraft's 50 m gust at
/// flight point 8 this took 7 rounds instead of 9). Nothing when no row is broken.
pub(super) fn broken(
    point: &GlaPoint,
    block: &Block,
    x: &[f64],
    rbm_scale: f64,
) -> Vec<(usize, usize)> {
    let (index, active) = (&block.index, &block.active);
    let mut out = Vec::new();
    for (c, y) in block.increments(point, x).iter().enumerate() {
        if point.strip_of(c).is_some() && point.weights.hinge == 0.0 {
            // Without a hinge term a strip's epigraph is free: its rows would bind nothing.
            continue;
        }
        let violation = violation(point, index, c, y, x, rbm_scale);
        // A strip's epigraph binds at its one largest sample: no near rows.
        let near = if c == 0 {
            -NEAR * x[index.rbm]
        } else if point.strip_of(c).is_some() {
            0.0
        } else {
            -NEAR_LOADS
        };
        let peaks = violation_peaks(&violation, near, |s| active.contains(&(c, s)));
        let most = if point.strip_of(c).is_some() {
            HINGE_ROWS_PER_ROUND
        } else {
            ROWS_PER_ROUND
        };
        out.extend(peaks.into_iter().take(most).map(|(_, s)| (c, s)));
    }
    out
}

/// The local maxima of a periodic `violation` above `near` (or [`VIOLATION`]) at samples not
/// `taken`, the largest first; none when no sample breaks its row by more than [`VIOLATION`].
pub(crate) fn violation_peaks(
    violation: &[f64],
    near: f64,
    taken: impl Fn(usize) -> bool,
) -> Vec<(f64, usize)> {
    let n = violation.len();
    let mut peaks: Vec<(f64, usize)> = (0..n)
        .filter(|&s| {
            let v = violation[s];
            v > near.min(VIOLATION)
                && v >= violation[(s + n - 1) % n]
                && v >= violation[(s + 1) % n]
                && !taken(s)
        })
        .map(|s| (violation[s], s))
        .collect();
    if !peaks.iter().any(|(v, _)| *v > VIOLATION) {
        return Vec::new();
    }
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    peaks
}

/// Every row outside the program that `x` breaks, over all the window's samples of every
/// channel (not only the local maxima [`broken`] takes in): how many, and the worst violation
/// as a fraction of its row's scale.
pub(super) fn breaches(point: &GlaPoint, block: &Block, x: &[f64], rbm_scale: f64) -> (usize, f64) {
    let mut count = 0;
    let mut worst = 0.0_f64;
    for (c, y) in block.increments(point, x).iter().enumerate() {
        if point.strip_of(c).is_some() && point.weights.hinge == 0.0 {
            continue;
        }
        let violations = violation(point, &block.index, c, y, x, rbm_scale);
        for (s, v) in violations.into_iter().enumerate() {
            // A row in the program holds to the solver's tolerance, not to VIOLATION.
            if v > VIOLATION && !block.active.contains(&(c, s)) {
                count += 1;
                worst = worst.max(v);
            }
        }
    }
    (count, worst)
}

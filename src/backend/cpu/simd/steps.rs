//! The PDHG's steps per column and row at every level: the primal step ([`Primal`]), the dual
//! steps of objective and interval rows ([`DualObjective`], [`DualInterval`]), and the rank
//! of a lane's candidates by score and penalty ([`rank`]).

use super::{ColumnStep, RowStep, Wide};
use pulp::Simd;

/// The primal step of a column: `x+ = clamp(x - tau K'y)` to the (scaled) box,
/// `x_bar = 2 x+ - x`, `x_sum += x+`.
pub struct Primal<'a, S: Simd, const R: usize> {
    pub tau: Wide<S, R>,
    pub lower: &'a [Wide<S, R>],
    pub upper: &'a [Wide<S, R>],
    pub x: &'a mut [Wide<S, R>],
    pub x_bar: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> ColumnStep<S, R> for Primal<'_, S, R> {
    #[inline(always)]
    fn column(&mut self, simd: S, c: usize, kty: Wide<S, R>) {
        let (lower, upper) = (self.lower[c], self.upper[c]);
        let (x, x_bar, sum) = (&mut self.x[c], &mut self.x_bar[c], &mut self.sum[c]);
        for i in 0..R {
            let old = x[i];
            let step = simd.negate_mul_add_e_f32s(self.tau[i], kty[i], old);
            let next = simd.min_f32s(simd.max_f32s(step, lower[i]), upper[i]);
            x_bar[i] = simd.sub_f32s(simd.add_f32s(next, next), old);
            x[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// The dual step of an objective row: `y+ = clamp(y + sigma (K x_bar + d), -w, w)`,
/// `y_sum += y+`.
pub struct DualObjective<'a, S: Simd, const R: usize> {
    pub sigma: Wide<S, R>,
    /// `d`, the scaled offsets.
    pub offset: &'a [Wide<S, R>],
    /// The dual bound `w` (the lane's weight, scaled).
    pub bound: &'a [Wide<S, R>],
    pub y: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> RowStep<S, R> for DualObjective<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>) {
        let (offset, bound) = (self.offset[r], self.bound[r]);
        let (y, sum) = (&mut self.y[r], &mut self.sum[r]);
        for i in 0..R {
            let v = simd.mul_add_e_f32s(self.sigma[i], simd.add_f32s(kx[i], offset[i]), y[i]);
            let next = simd.min_f32s(simd.max_f32s(v, simd.neg_f32s(bound[i])), bound[i]);
            y[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// The dual step of an interval row: `v = y + sigma K x_bar`,
/// `y+ = v - sigma clamp(v / sigma, lo - d, hi - d)`, `y_sum += y+`.
pub struct DualInterval<'a, S: Simd, const R: usize> {
    pub sigma: Wide<S, R>,
    pub inverse_sigma: Wide<S, R>,
    /// `[lo - d, hi - d]`, scaled.
    pub lo: &'a [Wide<S, R>],
    pub hi: &'a [Wide<S, R>],
    pub y: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> RowStep<S, R> for DualInterval<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>) {
        let (lo, hi) = (self.lo[r], self.hi[r]);
        let (y, sum) = (&mut self.y[r], &mut self.sum[r]);
        for i in 0..R {
            let v = simd.mul_add_e_f32s(self.sigma[i], kx[i], y[i]);
            let p = simd.mul_f32s(v, self.inverse_sigma[i]);
            let p = simd.min_f32s(simd.max_f32s(p, lo[i]), hi[i]);
            let next = simd.negate_mul_add_e_f32s(self.sigma[i], p, v);
            y[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// What ranking a point needs, per row and lane, on the scaled rows.
pub struct RankRows<'a, S: Simd, const R: usize> {
    pub objective_rows: usize,
    pub offset: &'a [Wide<S, R>],
    /// Objective rows: the weight of `|row|` (the lane's weight over the row's scale).
    pub bound: &'a [Wide<S, R>],
    pub lo: &'a [Wide<S, R>],
    pub hi: &'a [Wide<S, R>],
    /// Interval rows: what turns a scaled row's excess into a relative violation.
    pub violation_weight: &'a [Wide<S, R>],
    /// The objective's constant part, weighted.
    pub constant: Wide<S, R>,
    pub violation_factor: f32,
    /// What multiplies the dual estimate in the penalty (`rank`).
    pub dual_factor: f32,
}

/// Every lane's rank and dual penalty from its rows `K x` (`kx`) and the dual estimate `y`
/// (read on the interval rows): the penalty is `dual_factor` times the sum over interval rows
/// of `|y_r|` times the row's excess, in objective units (the scaled rows' duals are the
/// multipliers of the scaled rows), and the rank is `objective + violation_factor *
/// violation + penalty`.
#[inline(always)]
pub fn rank<S: Simd, const R: usize>(
    simd: S,
    rows: &RankRows<'_, S, R>,
    kx: &[Wide<S, R>],
    y: &[Wide<S, R>],
) -> [Wide<S, R>; 2] {
    let n = kx.len();
    let m = rows.objective_rows.min(n);
    let (offset, bound) = (&rows.offset[..n], &rows.bound[..n]);
    let (lo, hi, weight) = (&rows.lo[..n], &rows.hi[..n], &rows.violation_weight[..n]);
    let y = &y[..n];
    let zero = simd.splat_f32s(0.0);
    let mut objective = rows.constant;
    let mut violation = [zero; R];
    let mut penalty = [zero; R];
    for r in 0..m {
        for i in 0..R {
            let value = simd.abs_f32s(simd.add_f32s(kx[r][i], offset[r][i]));
            objective[i] = simd.mul_add_e_f32s(bound[r][i], value, objective[i]);
        }
    }
    for r in m..n {
        for i in 0..R {
            let below = simd.sub_f32s(lo[r][i], kx[r][i]);
            let above = simd.sub_f32s(kx[r][i], hi[r][i]);
            let excess = simd.max_f32s(simd.max_f32s(below, above), zero);
            violation[i] = simd.max_f32s(violation[i], simd.mul_f32s(excess, weight[r][i]));
            penalty[i] = simd.mul_add_e_f32s(simd.abs_f32s(y[r][i]), excess, penalty[i]);
        }
    }
    let (factor, dual) = (
        simd.splat_f32s(rows.violation_factor),
        simd.splat_f32s(rows.dual_factor),
    );
    let penalty: Wide<S, R> = std::array::from_fn(|i| simd.mul_f32s(dual, penalty[i]));
    let rank = std::array::from_fn(|i| {
        let ranked = simd.mul_add_e_f32s(factor, violation[i], objective[i]);
        simd.add_f32s(ranked, penalty[i])
    });
    [rank, penalty]
}

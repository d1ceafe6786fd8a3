//! Biot-Savart law for straight vortex segments and horseshoe vortices of unit circulation.
//!
//! A point on, or within a relative distance [`CORE_FRACTION`] of, a segment's line gets a zero
//! contribution *from that segment only*; the other segments of the same horseshoe still count.
//! (PanelAero's VLM zeroes the whole row of the influence matrix in that case, self-influence
//! included; this code never does.) The tolerance is relative to the horseshoe's bound length so
//! that it is independent of the model's scale.

use crate::geometry::Vec3;
use std::f64::consts::PI;

/// Radius of the cut-off around a vortex line, as a fraction of the bound segment's length.
pub const CORE_FRACTION: f64 = 1e-9;

const FOUR_PI_INV: f64 = 1.0 / (4.0 * PI);

/// Velocity induced at `p` by a unit-circulation segment from `a` to `b`.
#[inline(always)]
pub fn segment(p: Vec3, a: Vec3, b: Vec3, core_squared: f64) -> Vec3 {
    let r1 = p - a;
    let r2 = p - b;
    let r1_x_r2 = r1.cross(r2);
    let cross_sq = r1_x_r2.norm_squared();
    let r0 = b - a;
    let r0_sq = r0.norm_squared();
    // Distance to the line squared is cross_sq / r0_sq; also catches p at an end point.
    if cross_sq <= core_squared * r0_sq {
        return Vec3::default();
    }
    let r1_n = r1.norm();
    let r2_n = r2.norm();
    let scale = FOUR_PI_INV * r0.dot(r1 * (1.0 / r1_n) - r2 * (1.0 / r2_n)) / cross_sq;
    r1_x_r2 * scale
}

/// Velocity induced at `p` by a unit-circulation semi-infinite line from `a` to `+inf` along +x.
#[inline(always)]
pub fn trailing_leg(p: Vec3, a: Vec3, core_squared: f64) -> Vec3 {
    let r = p - a;
    // x̂ × r = (0, -r_z, r_y); its squared norm is the squared distance to the line.
    let h_sq = r.y * r.y + r.z * r.z;
    if h_sq <= core_squared {
        return Vec3::default();
    }
    let scale = FOUR_PI_INV * (1.0 + r.x / r.norm()) / h_sq;
    Vec3::new(0.0, -r.z * scale, r.y * scale)
}

/// Velocity induced at `p` by a unit-circulation horseshoe: from `+inf` to `a`, `a` to `b`, `b`
/// to `+inf`, the legs along +x.
#[inline(always)]
pub fn horseshoe(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let core = CORE_FRACTION * (b - a).norm();
    let core_squared = core * core;
    segment(p, a, b, core_squared) + trailing_leg(p, b, core_squared)
        - trailing_leg(p, a, core_squared)
}

/// Points or velocities of one SIMD vector of receivers, coordinate by coordinate.
#[derive(Clone, Copy)]
pub struct Lanes<S: pulp::Simd> {
    pub x: S::f64s,
    pub y: S::f64s,
    pub z: S::f64s,
}

impl<S: pulp::Simd> Lanes<S> {
    #[inline(always)]
    fn minus(simd: S, a: Self, b: Vec3) -> Self {
        Self {
            x: simd.sub_f64s(a.x, simd.splat_f64s(b.x)),
            y: simd.sub_f64s(a.y, simd.splat_f64s(b.y)),
            z: simd.sub_f64s(a.z, simd.splat_f64s(b.z)),
        }
    }

    #[inline(always)]
    fn dot(simd: S, a: Self, b: Self) -> S::f64s {
        let xy = simd.add_f64s(simd.mul_f64s(a.x, b.x), simd.mul_f64s(a.y, b.y));
        simd.add_f64s(xy, simd.mul_f64s(a.z, b.z))
    }

    #[inline(always)]
    fn scaled(simd: S, a: Self, s: S::f64s) -> Self {
        Self {
            x: simd.mul_f64s(a.x, s),
            y: simd.mul_f64s(a.y, s),
            z: simd.mul_f64s(a.z, s),
        }
    }

    #[inline(always)]
    fn zip(simd: S, a: Self, b: Self, f: impl Fn(S, S::f64s, S::f64s) -> S::f64s) -> Self {
        Self {
            x: f(simd, a.x, b.x),
            y: f(simd, a.y, b.y),
            z: f(simd, a.z, b.z),
        }
    }

    #[inline(always)]
    fn zero_where(simd: S, mask: S::m64s, a: Self) -> Self {
        let zero = simd.splat_f64s(0.0);
        Self {
            x: simd.select_f64s(mask, zero, a.x),
            y: simd.select_f64s(mask, zero, a.y),
            z: simd.select_f64s(mask, zero, a.z),
        }
    }
}

/// [`horseshoe`] at a vector of receivers `p`: the same operations in the same order, without
/// fused multiply-adds, so every lane is bit for bit the scalar function's value (lanes inside
/// a core compute and are then zeroed, as the scalar function returns zero for them).
#[inline(always)]
pub fn horseshoe_lanes<S: pulp::Simd>(simd: S, p: Lanes<S>, a: Vec3, b: Vec3) -> Lanes<S> {
    let core = CORE_FRACTION * (b - a).norm();
    let core_squared = core * core;
    let add = |s: S, u, v| s.add_f64s(u, v);
    let bound = segment_lanes(simd, p, a, b, core_squared);
    let with_b = Lanes::zip(
        simd,
        bound,
        trailing_leg_lanes(simd, p, b, core_squared),
        add,
    );
    Lanes::zip(
        simd,
        with_b,
        trailing_leg_lanes(simd, p, a, core_squared),
        |s, u, v| s.sub_f64s(u, v),
    )
}

#[inline(always)]
fn segment_lanes<S: pulp::Simd>(
    simd: S,
    p: Lanes<S>,
    a: Vec3,
    b: Vec3,
    core_squared: f64,
) -> Lanes<S> {
    let r1 = Lanes::minus(simd, p, a);
    let r2 = Lanes::minus(simd, p, b);
    let sub = |s: S, u, v| s.sub_f64s(u, v);
    let mul = |s: S, u, v| s.mul_f64s(u, v);
    let r1_x_r2 = Lanes {
        x: sub(simd, mul(simd, r1.y, r2.z), mul(simd, r1.z, r2.y)),
        y: sub(simd, mul(simd, r1.z, r2.x), mul(simd, r1.x, r2.z)),
        z: sub(simd, mul(simd, r1.x, r2.y), mul(simd, r1.y, r2.x)),
    };
    let cross_sq = Lanes::dot(simd, r1_x_r2, r1_x_r2);
    let r0 = b - a;
    let inside =
        simd.less_than_or_equal_f64s(cross_sq, simd.splat_f64s(core_squared * r0.norm_squared()));
    let one = simd.splat_f64s(1.0);
    let r1_inverse = simd.div_f64s(one, simd.sqrt_f64s(Lanes::dot(simd, r1, r1)));
    let r2_inverse = simd.div_f64s(one, simd.sqrt_f64s(Lanes::dot(simd, r2, r2)));
    let difference = Lanes::zip(
        simd,
        Lanes::scaled(simd, r1, r1_inverse),
        Lanes::scaled(simd, r2, r2_inverse),
        sub,
    );
    let r0_lanes = Lanes {
        x: simd.splat_f64s(r0.x),
        y: simd.splat_f64s(r0.y),
        z: simd.splat_f64s(r0.z),
    };
    let along = Lanes::dot(simd, r0_lanes, difference);
    let scale = simd.div_f64s(simd.mul_f64s(simd.splat_f64s(FOUR_PI_INV), along), cross_sq);
    Lanes::zero_where(simd, inside, Lanes::scaled(simd, r1_x_r2, scale))
}

#[inline(always)]
fn trailing_leg_lanes<S: pulp::Simd>(simd: S, p: Lanes<S>, a: Vec3, core_squared: f64) -> Lanes<S> {
    let r = Lanes::minus(simd, p, a);
    let h_sq = simd.add_f64s(simd.mul_f64s(r.y, r.y), simd.mul_f64s(r.z, r.z));
    let inside = simd.less_than_or_equal_f64s(h_sq, simd.splat_f64s(core_squared));
    let norm = simd.sqrt_f64s(Lanes::dot(simd, r, r));
    let ratio = simd.add_f64s(simd.splat_f64s(1.0), simd.div_f64s(r.x, norm));
    let scale = simd.div_f64s(simd.mul_f64s(simd.splat_f64s(FOUR_PI_INV), ratio), h_sq);
    let leg = Lanes {
        x: simd.splat_f64s(0.0),
        y: simd.mul_f64s(simd.neg_f64s(r.z), scale),
        z: simd.mul_f64s(r.y, scale),
    };
    Lanes::zero_where(simd, inside, leg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed form: the downwash of a unit horseshoe of span `s` at a point `d` behind the middle
    /// of its bound segment (Katz & Plotkin §10.4; Bertin & Cummings Eq. 7.39 with unit Γ).
    fn downwash_behind_middle(s: f64, d: f64) -> f64 {
        let h = 0.5 * s;
        let bound = (1.0 / (4.0 * PI * d)) * 2.0 * h / (d * d + h * h).sqrt();
        let legs = 2.0 * (1.0 / (4.0 * PI * h)) * (1.0 + d / (d * d + h * h).sqrt());
        -(bound + legs)
    }

    #[test]
    fn horseshoe_matches_closed_form_behind_its_middle() {
        for (s, d) in [(1.0, 0.5), (0.1, 0.37), (7.0, 0.01)] {
            let v = horseshoe(
                Vec3::new(d, 0.0, 0.0),
                Vec3::new(0.0, -0.5 * s, 0.0),
                Vec3::new(0.0, 0.5 * s, 0.0),
            );
            let expected = downwash_behind_middle(s, d);
            assert!(
                (v.z - expected).abs() <= 1e-14 * expected.abs(),
                "{} vs {expected}",
                v.z
            );
            assert_eq!((v.x, v.y), (0.0, 0.0));
        }
    }

    #[test]
    fn infinite_line_limit_of_a_long_segment() {
        // A segment much longer than the distance acts as an infinite line: 1 / (2 pi h).
        let h = 0.3;
        let v = segment(
            Vec3::new(0.0, 0.0, h),
            Vec3::new(-1e6, 0.0, 0.0),
            Vec3::new(1e6, 0.0, 0.0),
            0.0,
        );
        assert!((v.y.abs() - 1.0 / (2.0 * PI * h)).abs() < 1e-9);
    }

    #[test]
    fn point_on_a_trailing_leg_drops_that_leg_only() {
        let (a, b) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        let p = Vec3::new(2.0, 1.0, 0.0); // on the leg from b
        let v = horseshoe(p, a, b);
        let expected = segment(p, a, b, 0.0) - trailing_leg(p, a, 0.0);
        assert!(v.z.is_finite() && v.z != 0.0);
        assert!((v.z - expected.z).abs() <= 1e-15 * expected.z.abs());
    }
}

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

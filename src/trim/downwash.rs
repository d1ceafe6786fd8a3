//! Downwash sources of the clean aircraft (DESIGN.md §4, Downwash sources): pitch and roll
//! rate and rigid control deflections, beside the angle of attack and the twist of
//! [`crate::aero::analysis`]. All are linear, per unit value of the variable, one entry per
//! panel in lattice order.
//!
//! Rates: a point at `r` moving with the body rate `omega` about the CG sees the relative flow
//! `-omega x (r - r_cg)`, so `w = -N . (omega x (r - r_cg)) / U`. Pitch rate `q` is nose up
//! positive (`omega = (0, q, 0)`), giving `w = q (x - x_cg) N_z / U`; roll rate `p` is starboard
//! wing down positive (`omega = (-p, 0, 0)`), giving `w = p y N_z / U` on a flat wing.
//!
//! Controls: the panel part aft of the hinge rotates trailing edge down by `delta` about the
//! hinge axis `h` (taken parallel to the panel's mid-chord line and pointing to +y on both wings),
//! so `w = coverage delta (h x N) . x̂` (the steady part of paper Eq. 7; `delta cos(Lambda_h)` on a
//! flat wing). A symmetric control deflects both sides alike; an antisymmetric one (the aileron)
//! with the port side opposite.

use crate::aero::{Lattice, Panel};
use crate::geometry::Vec3;
use crate::model::Control;

fn body_rate(lattice: &Lattice, omega: Vec3, cg: Vec3, speed: f64) -> Vec<f64> {
    lattice
        .panels
        .iter()
        .map(|p| -p.normal.dot(omega.cross(p.j - cg)) / speed)
        .collect()
}

/// Per unit pitch rate [rad/s], nose up positive.
pub fn pitch_rate(lattice: &Lattice, cg: Vec3, speed: f64) -> Vec<f64> {
    body_rate(lattice, Vec3::new(0.0, 1.0, 0.0), cg, speed)
}

/// Per unit roll rate [rad/s], starboard wing down positive.
pub fn roll_rate(lattice: &Lattice, cg: Vec3, speed: f64) -> Vec<f64> {
    body_rate(lattice, Vec3::new(-1.0, 0.0, 0.0), cg, speed)
}

/// The streamwise slope change of a panel rotated trailing edge down by one radian.
pub fn hinge_slope(panel: &Panel) -> f64 {
    let [c1, c2, c3, c4] = panel.corners;
    let mut hinge = ((c4 - c1) + (c3 - c2)).normalized();
    if hinge.y < 0.0 {
        hinge = -hinge;
    }
    hinge.cross(panel.normal).x
}

/// Per unit deflection [rad] of `control` on surface index `surface`; `antisymmetric` deflects
/// the port side the other way.
pub fn control(
    lattice: &Lattice,
    control: &Control,
    surface: usize,
    antisymmetric: bool,
) -> Vec<f64> {
    let chord = [1.0 - control.chord_fraction, 1.0];
    lattice
        .panels
        .iter()
        .map(|p| {
            if p.surface != surface {
                return 0.0;
            }
            let parity = if antisymmetric { p.side.parity() } else { 1.0 };
            parity * p.coverage(control.eta, chord) * hinge_slope(p)
        })
        .collect()
}

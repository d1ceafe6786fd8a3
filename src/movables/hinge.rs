//! Hinge moments (paper Eqs. 11-12; DESIGN.md §4): per spanwise strip of the region,
//! `M_strip = sum over its covered panels of coverage P_z r`, with `P_z` the panel's total
//! trimmed normal force and `r` the chordwise distance from the hinge line to the covered part's
//! load point; `M_beta = sum over strips of |M_strip|`, over both wings when the case is
//! antisymmetric (the absolute value keeps strips of opposite sign from cancelling: each still
//! needs its actuator).

use super::basis::{BasisMatrix, SurfacePanels};
use crate::geometry::Side;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StripMoment {
    pub side: Side,
    /// Mid-span of the strip [m] (negative on the port wing).
    pub y: f64,
    /// Hinge moment [N m], positive for a trailing-edge-up moment of an upward panel force.
    pub m: f64,
}

/// Strip hinge moments for normal forces `normal_force_n[panel]` (lattice order) on `sides`.
pub fn strip_moments(
    basis: &BasisMatrix,
    panels: &SurfacePanels,
    hinge_chord_fraction: f64,
    normal_force_n: &[f64],
    sides: &[Side],
) -> Vec<StripMoment> {
    let mut moments: Vec<Option<StripMoment>> = vec![None; panels.strips.len()];
    for row in &basis.rows {
        let strip = &panels.strips[row.strip];
        if !sides.contains(&strip.side) {
            continue;
        }
        let arm = (row.load_chord_fraction - hinge_chord_fraction) * strip.chord;
        let entry = moments[row.strip].get_or_insert(StripMoment {
            side: strip.side,
            y: strip.y,
            m: 0.0,
        });
        entry.m += row.coverage * normal_force_n[row.panel] * arm;
    }
    moments.into_iter().flatten().collect()
}

/// `M_beta = sum |M_strip|`.
pub fn total(moments: &[StripMoment]) -> f64 {
    moments.iter().map(|m| m.m.abs()).sum()
}

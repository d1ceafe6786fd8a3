//! Hinge moments (paper Eqs. 11-12; DESIGN.md §4): per spanwise strip of the region,
//! `M_strip = sum over its covered panels of coverage P_z r`, with `P_z` the panel's total
//! trimmed normal force and `r` the chordwise distance from the hinge line to the covered part's
//! load point; `M_beta = sum over strips of |M_strip|`, over both wings, the symmetric case
//! included (the absolute value keeps strips of opposite sign from cancelling: each still
//! needs its actuator).
//!
//! **Which load** ([`HingeLoad`]). `total`: `P_z` is the panel's whole trimmed force, the clean
//! wing's alpha, twist, pitch-rate and inertia loads included. `control`: the force due to the
//! movable's own downwash `w_cs = B d` with the elastic response to it, the paper's Eq. 6
//! `P^{a,cs} = q S AIC w_cs`, "the interesting component for movable allocation" (§2.3 speaks
//! of "the aerodynamic force on each DLM panel"). With `total`, a strip's roll hinge moment is
//! `|S + A| + |S - A| = 2 max(|S|, |A|)` with `S` the clean symmetric part: where `|A| <= |S|`
//! the aileron costs nothing, and the hinge moment no longer measures the movable's work.

use super::basis::{BasisMatrix, SurfacePanels};
use crate::geometry::Side;
use serde::Serialize;

/// What load a hinge moment counts (module docs).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum HingeLoad {
    /// The panel's whole trimmed force.
    Total,
    /// The force due to the movable's own downwash, with its elastic response (Eq. 6).
    #[default]
    Control,
}

impl HingeLoad {
    pub fn name(self) -> &'static str {
        match self {
            Self::Total => "total",
            Self::Control => "control",
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        [Self::Total, Self::Control]
            .into_iter()
            .find(|l| l.name() == text)
    }
}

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

/// One starboard strip's hinge moment as a sum over its covered panels: `M = q sum w dcp`
/// over `(panel, w)`, `w = coverage A r` [m^3] (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StripWeights {
    /// Index into [`SurfacePanels::strips`].
    pub strip: usize,
    /// Mid-span of the strip [m].
    pub y: f64,
    pub weights: Vec<(usize, f64)>,
}

/// The hinge-arm weights of the starboard strips `basis` covers on `panels` (hinge line at
/// `hinge_chord_fraction`; `area[panel]` the lattice panels' areas), root first.
pub fn starboard_strip_weights(
    basis: &BasisMatrix,
    panels: &SurfacePanels,
    hinge_chord_fraction: f64,
    area: &[f64],
) -> Vec<StripWeights> {
    let mut strips: Vec<StripWeights> = Vec::new();
    for row in &basis.rows {
        let strip = &panels.strips[row.strip];
        if strip.side != Side::Right {
            continue;
        }
        let arm = (row.load_chord_fraction - hinge_chord_fraction) * strip.chord;
        let weight = row.coverage * area[row.panel] * arm;
        match strips.iter_mut().find(|s| s.strip == row.strip) {
            Some(s) => s.weights.push((row.panel, weight)),
            None => strips.push(StripWeights {
                strip: row.strip,
                y: strip.y,
                weights: vec![(row.panel, weight)],
            }),
        }
    }
    strips.sort_by(|a, b| a.y.total_cmp(&b.y));
    strips
}

/// The starboard panels of `panels` that a movable of chord fraction up to `c_mov` can cover:
/// those reaching aft of the hinge line `1 - c_mov` (the panels whose pressures a gust
/// response tabulates for hinge moments).
pub fn panels_aft_of(panels: &SurfacePanels, c_mov: f64) -> Vec<usize> {
    let hinge = 1.0 - c_mov;
    panels
        .strips
        .iter()
        .filter(|s| s.side == Side::Right)
        .flat_map(|s| s.panels.iter())
        .filter(|(_, [_, aft])| *aft > hinge + 1e-12)
        .map(|&(j, _)| j)
        .collect()
}

/// `M_beta = sum |M_strip|`.
pub fn total(moments: &[StripMoment]) -> f64 {
    moments.iter().map(|m| m.m.abs()).sum()
}

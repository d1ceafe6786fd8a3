//! The rows of the affine model (DESIGN.md §4, Optimisation), shared by the model
//! ([`super::affine`]) and the surface operator that fills its control-point columns
//! ([`super::operator`]): body-z force, pitching and rolling moment, then Fz, Mx and My at every
//! starboard monitoring station (root first), then the hinge moment of every starboard strip
//! the region covers (paper Eqs. 11-12, before the absolute value), with each strip's hinge-arm
//! weights; and how the outputs of a trim become those rows.

use crate::geometry::Side;
use crate::movables::hinge::starboard_strip_weights;
use crate::movables::{BasisMatrix, SurfacePanels};
use crate::trim::setup::ALPHA;
use crate::trim::{FlightPointSetup, Outputs, TrimSetup};
use faer::{Col, Mat};

/// Row of the body-z force [N].
pub const FZ: usize = 0;
/// Row of the pitching moment about the CG [N m].
pub const PITCH: usize = 1;
/// Row of the rolling moment [N m].
pub const ROLL: usize = 2;

/// A section-load component at a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    Fz = 0,
    Mx = 1,
    My = 2,
}

impl Component {
    pub const ALL: [Component; 3] = [Component::Fz, Component::Mx, Component::My];

    pub fn name(self) -> &'static str {
        match self {
            Self::Fz => "fz",
            Self::Mx => "mx",
            Self::My => "my",
        }
    }
}

/// A starboard monitoring station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationPosition {
    pub eta: f64,
    pub y: f64,
}

/// A starboard strip of the region, with the hinge-arm weights of its covered panels.
#[derive(Debug, Clone, PartialEq)]
pub struct HingeStrip {
    /// Index into [`SurfacePanels::strips`].
    pub strip: usize,
    pub y: f64,
    /// `(panel, coverage q A r)`: the strip's hinge moment is the sum of these times `dcp`.
    pub weights: Vec<(usize, f64)>,
}

/// The starboard monitoring stations, root first.
pub(super) fn stations(point: &FlightPointSetup) -> Vec<StationPosition> {
    point.symmetric[ALPHA]
        .loads
        .iter()
        .filter(|l| l.side == Side::Right)
        .map(|l| StationPosition { eta: l.eta, y: l.y })
        .collect()
}

/// The hinge-arm weights of the region's starboard strips (as `Movable::hinge_moments` sums
/// them), root first.
pub(super) fn hinge_strips(
    setup: &TrimSetup,
    basis: &BasisMatrix,
    panels: &SurfacePanels,
    c_mov: f64,
    point: &FlightPointSetup,
) -> Vec<HingeStrip> {
    let area: Vec<f64> = setup.lattice().panels.iter().map(|p| p.area).collect();
    let q = point.flight.q_pa;
    starboard_strip_weights(basis, panels, 1.0 - c_mov, &area)
        .into_iter()
        .map(|s| HingeStrip {
            strip: s.strip,
            y: s.y,
            weights: s.weights.into_iter().map(|(p, w)| (p, q * w)).collect(),
        })
        .collect()
}

/// Row `r` of the model's first rows (resultants, then the starboard stations' loads) in a
/// trim output.
pub(super) fn head_value(o: &Outputs, r: usize) -> f64 {
    match r {
        FZ => o.fz_n,
        PITCH => o.pitch_moment_nm,
        ROLL => o.roll_moment_nm,
        r => {
            let load = &o.loads[(r - 3) / 3];
            [load.fz, load.mx, load.my][(r - 3) % 3]
        }
    }
}

/// How trim outputs become rows.
pub(super) struct Layout<'a> {
    pub stations: usize,
    pub strips: &'a [HingeStrip],
}

impl Layout<'_> {
    pub fn column(&self, o: &Outputs) -> Col<f64> {
        let n = 3 + 3 * self.stations + self.strips.len();
        Col::from_fn(n, |r| match r {
            r if r < 3 + 3 * self.stations => head_value(o, r),
            r => self.strips[r - 3 - 3 * self.stations]
                .weights
                .iter()
                .map(|(panel, w)| w * o.dcp[*panel])
                .sum(),
        })
    }

    pub fn matrix(&self, columns: &[&Outputs]) -> Mat<f64> {
        let cols: Vec<Col<f64>> = columns.iter().map(|o| self.column(o)).collect();
        Mat::from_fn(cols[0].nrows(), cols.len(), |r, c| cols[c][r])
    }
}

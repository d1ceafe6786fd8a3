//! The vortex lattice: panels with their load (l), collocation (j) and box reference (k)
//! points, normals, areas and horseshoe vortices, built from the model's sections.
//!
//! Conventions (DESIGN.md §2): corners 1 inboard leading edge, 2 inboard trailing edge,
//! 3 outboard trailing edge, 4 outboard leading edge; `l` at 1/4 chord, `j` at 3/4 chord, `k` at
//! 1/2 chord, all at mid-span of the panel. Normals point up (+z for a flat panel) on both wings.
//!
//! Panel order: surface by surface in file order, strip by strip from inboard to outboard, and
//! within a strip from the leading to the trailing edge. The *half model* holds the written
//! (starboard, `y >= 0`) halves of the mirrored surfaces; their mirror images enter as vortex
//! images (symmetric or antisymmetric). The *full model* holds the same panels in the same order
//! first, then every mirrored surface's port half in that order again, so that panel `i` of the
//! half model is panel `i` of the full model and its port twin is panel `i + n_half`. Surfaces
//! with `mirror = false` exist only in the full model.
//!
//! The bound vortex of every panel lies on its 1/4-chord line and is oriented so that a positive
//! circulation gives a force along the panel's normal (`x̂ × (b - a)` along `+N`): inboard to
//! outboard on the starboard side, outboard to inboard on the port side. The trailing legs run
//! from its ends to infinity along +x, parallel to the free stream.

use crate::geometry::{Side, Vec3};
use crate::model::{Aircraft, Surface};
use serde::Serialize;

/// Whether the lattice is one half with vortex images or both halves explicitly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LatticeModel {
    Half,
    Full,
}

/// One vortex-lattice panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Index into [`Lattice::surface_names`].
    pub surface: usize,
    /// Index into [`Lattice::strips`].
    pub strip: usize,
    pub side: Side,
    /// Corners in the order of DESIGN.md §2.
    pub corners: [Vec3; 4],
    /// Load point, 1/4 chord, mid-span.
    pub l: Vec3,
    /// Collocation point, 3/4 chord, mid-span.
    pub j: Vec3,
    /// Box reference point, 1/2 chord, mid-span.
    pub k: Vec3,
    /// Unit normal, up.
    pub normal: Vec3,
    pub area: f64,
    /// Chord along x at mid-span; `area / chord` is the bound vortex's width normal to x.
    pub chord: f64,
    /// Start and end of the bound vortex (see the module docs for its orientation).
    pub vortex: [Vec3; 2],
    /// Incidence of the section at the panel's mid-span [rad].
    pub twist_rad: f64,
    /// Spanwise extent as fractions of the surface's span, from root (0) to tip (1).
    pub eta: [f64; 2],
    /// Chordwise extent as fractions of the local chord, leading edge 0, trailing edge 1.
    pub chord_fraction: [f64; 2],
}

/// A chordwise row of panels, the unit of span loads and (later) hinge moments.
#[derive(Debug, Clone, PartialEq)]
pub struct Strip {
    pub surface: usize,
    pub side: Side,
    /// Panels of the strip, leading edge first.
    pub panels: std::ops::Range<usize>,
    /// Spanwise position of the strip's mid-span [m].
    pub y: f64,
    /// Chord at mid-span [m].
    pub chord: f64,
    /// Width projected on y [m].
    pub width: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    pub model: LatticeModel,
    pub surface_names: Vec<String>,
    pub panels: Vec<Panel>,
    pub strips: Vec<Strip>,
}

/// The half model cannot represent a surface that is not mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("surface '{surface}' is not mirrored (mirror = false), so only the full model can hold it")]
pub struct NotMirrored {
    pub surface: String,
    /// Its index in the model's surface list.
    pub index: usize,
}

impl NotMirrored {
    /// The error as bad input of the model file `source`.
    pub fn into_input_error(self, source: &str) -> crate::model::InputError {
        crate::model::InputError::new(
            source,
            format!("surface[{}].mirror", self.index),
            "false",
            format!(
                "{self}; the half model needs mirrored surfaces (mesh, aero and trim take --full)"
            ),
        )
    }
}

impl Lattice {
    /// The half model: the written halves of all surfaces, which must all be mirrored.
    pub fn half(aircraft: &Aircraft) -> Result<Self, NotMirrored> {
        if let Some((index, surface)) = aircraft
            .surfaces
            .iter()
            .enumerate()
            .find(|(_, s)| !s.mirror)
        {
            return Err(NotMirrored {
                surface: surface.name.clone(),
                index,
            });
        }
        Ok(Self::build(aircraft, LatticeModel::Half))
    }

    /// The full model: both halves of the mirrored surfaces and the others as written.
    pub fn full(aircraft: &Aircraft) -> Self {
        Self::build(aircraft, LatticeModel::Full)
    }

    /// The half model when `full` is false, else the full model.
    pub fn new(aircraft: &Aircraft, full: bool) -> Result<Self, NotMirrored> {
        if full {
            Ok(Self::full(aircraft))
        } else {
            Self::half(aircraft)
        }
    }

    fn build(aircraft: &Aircraft, model: LatticeModel) -> Self {
        let mut lattice = Lattice {
            model,
            surface_names: aircraft.surfaces.iter().map(|s| s.name.clone()).collect(),
            panels: Vec::new(),
            strips: Vec::new(),
        };
        for (index, surface) in aircraft.surfaces.iter().enumerate() {
            lattice.add_surface(index, surface);
        }
        if model == LatticeModel::Full {
            let right: Vec<Strip> = lattice.strips.clone();
            for strip in right.iter().filter(|s| aircraft.surfaces[s.surface].mirror) {
                lattice.add_mirrored_strip(strip);
            }
        }
        lattice
    }

    pub fn len(&self) -> usize {
        self.panels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.panels.is_empty()
    }

    fn add_surface(&mut self, surface_index: usize, surface: &Surface) {
        let (root, tip) = surface.span_range();
        let eta_of = |y: f64| (y - root) / (tip - root);
        for pair in surface.sections.windows(2) {
            let (inner, outer) = (&pair[0], &pair[1]);
            let n_span = inner.n_span.unwrap_or(1);
            let le0 = Vec3::from(inner.leading_edge);
            let le1 = Vec3::from(outer.leading_edge);
            let edge = |t: f64| {
                (
                    le0.lerp(le1, t),
                    inner.chord + t * (outer.chord - inner.chord),
                )
            };
            let twist =
                |t: f64| (inner.twist_deg + t * (outer.twist_deg - inner.twist_deg)).to_radians();
            for s in 0..n_span {
                let (t0, t1) = (s as f64 / n_span as f64, (s + 1) as f64 / n_span as f64);
                let ((le_in, c_in), (le_out, c_out)) = (edge(t0), edge(t1));
                let at = |le: Vec3, c: f64, f: f64| le + Vec3::new(c * f, 0.0, 0.0);
                let first = self.panels.len();
                for i in 0..surface.n_chord {
                    let (f0, f1) = (
                        i as f64 / surface.n_chord as f64,
                        (i + 1) as f64 / surface.n_chord as f64,
                    );
                    let corners = [
                        at(le_in, c_in, f0),
                        at(le_in, c_in, f1),
                        at(le_out, c_out, f1),
                        at(le_out, c_out, f0),
                    ];
                    let mut panel = Panel::from_corners(
                        surface_index,
                        self.strips.len(),
                        Side::Right,
                        corners,
                        twist(0.5 * (t0 + t1)),
                    );
                    panel.eta = [eta_of(le_in.y), eta_of(le_out.y)];
                    panel.chord_fraction = [f0, f1];
                    self.panels.push(panel);
                }
                let mid = &self.panels[first];
                let width = (le_out.y - le_in.y).abs();
                self.strips.push(Strip {
                    surface: surface_index,
                    side: Side::Right,
                    panels: first..self.panels.len(),
                    y: mid.j.y,
                    chord: 0.5 * (c_in + c_out),
                    width,
                });
            }
        }
    }

    fn add_mirrored_strip(&mut self, right: &Strip) {
        let first = self.panels.len();
        let strip_index = self.strips.len();
        for p in right.panels.clone() {
            let mirrored = self.panels[p].mirrored(strip_index);
            self.panels.push(mirrored);
        }
        self.strips.push(Strip {
            side: Side::Left,
            panels: first..self.panels.len(),
            y: -right.y,
            ..right.clone()
        });
    }
}

impl Panel {
    /// The fraction of the panel inside a region given as a spanwise extent `eta` and a chordwise
    /// extent `chord_fraction` of the surface's parameter space (where the panel is a rectangle).
    pub fn coverage(&self, eta: [f64; 2], chord_fraction: [f64; 2]) -> f64 {
        let overlap =
            |a: [f64; 2], b: [f64; 2]| ((a[1].min(b[1]) - a[0].max(b[0])) / (a[1] - a[0])).max(0.0);
        overlap(self.eta, eta) * overlap(self.chord_fraction, chord_fraction)
    }

    fn from_corners(
        surface: usize,
        strip: usize,
        side: Side,
        corners: [Vec3; 4],
        twist_rad: f64,
    ) -> Self {
        let [c1, c2, c3, c4] = corners;
        let chord_point = |f: f64| (c1.lerp(c2, f), c4.lerp(c3, f));
        let mid = |(a, b): (Vec3, Vec3)| a.lerp(b, 0.5);
        let (a, b) = chord_point(0.25);
        let diagonal_cross = (c3 - c1).cross(c4 - c2);
        let area = 0.5 * diagonal_cross.norm();
        // Adding 0.0 turns a -0.0 component into +0.0 so that output reads cleanly.
        let unit = diagonal_cross * (1.0 / diagonal_cross.norm());
        let mut normal = Vec3::new(unit.x + 0.0, unit.y + 0.0, unit.z + 0.0);
        if side == Side::Left {
            // Mirroring reverses the corner order's handedness; keep the normal up.
            normal = -normal;
        }
        let bound = b - a;
        let width = Vec3::new(1.0, 0.0, 0.0).cross(bound).norm();
        let vortex = if side == Side::Right { [a, b] } else { [b, a] };
        Self {
            surface,
            strip,
            side,
            corners,
            l: mid((a, b)),
            j: mid(chord_point(0.75)),
            k: mid(chord_point(0.5)),
            normal,
            area,
            chord: area / width,
            vortex,
            twist_rad,
            eta: [0.0, 1.0],
            chord_fraction: [0.0, 1.0],
        }
    }

    /// The port twin of a starboard panel.
    fn mirrored(&self, strip: usize) -> Self {
        let corners = self.corners.map(Vec3::mirrored);
        let mut twin = Self::from_corners(self.surface, strip, Side::Left, corners, self.twist_rad);
        twin.eta = self.eta;
        twin.chord_fraction = self.chord_fraction;
        // Exact mirror of the normal, not a recomputation, so that the full model is the half
        // model's image to the last bit.
        twin.normal = self.normal.mirrored();
        twin
    }
}

//! The aircraft description: reference quantities and lifting surfaces, read from TOML.
//!
//! This module owns the typed model, its parsing (serde + toml, unknown keys rejected), its
//! validation with errors that name the file, the key and the value, and the built-in reference
//! aircraft (`sweeps/aircraft/uharw.toml`, the UHARW of the paper's Table 1). It knows nothing
//! about solvers.
//!
//! Surfaces are written AVL-like, as sections from inboard to outboard: a section has a leading
//! edge point, a chord and a twist, and `n_span` uniform strips reach from it to the next section.
//! Chords lie along +x (x aft, y to starboard, z up, DESIGN.md §2). The lattice itself stays
//! flat: a section's twist is an incidence that enters the aerodynamics as a downwash
//! (`w = theta`, nose up positive), as in PanelAero/LoadsKernel models, not as a rotated mesh.
//!
//! A surface with `mirror = true` is half of a symmetric pair: it is written for `y >= 0` and its
//! image about `y = 0` is implied. Only mirrored surfaces can be solved as a half model.

mod error;
mod parse;
mod reference;
mod validate;

pub use error::InputError;
pub use reference::{REFERENCE_AIRCRAFT_TOML, reference_aircraft, reference_aircraft_with_panels};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A whole aircraft as far as `downwash` needs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aircraft {
    pub reference: Reference,
    #[serde(rename = "surface")]
    pub surfaces: Vec<Surface>,
}

/// Reference quantities for coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Reference area `S_ref` [m^2] (both halves).
    pub area: f64,
    /// Reference chord `c_ref` [m].
    pub chord: f64,
    /// Reference span `b_ref` [m] (tip to tip).
    pub span: f64,
    /// Point about which pitching moments are given [m].
    pub moment_point: [f64; 3],
}

/// One lifting surface: a list of sections from inboard to outboard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    pub name: String,
    /// The surface is one half of a pair mirrored about `y = 0`.
    #[serde(default = "default_mirror")]
    pub mirror: bool,
    /// Chordwise panels, uniform in chord.
    pub n_chord: usize,
    #[serde(rename = "section")]
    pub sections: Vec<Section>,
}

fn default_mirror() -> bool {
    true
}

/// A spanwise station of a surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Leading-edge point [m].
    pub leading_edge: [f64; 3],
    /// Chord along +x [m].
    pub chord: f64,
    /// Incidence, nose up positive [deg].
    #[serde(default)]
    pub twist_deg: f64,
    /// Uniform spanwise strips from this section to the next; absent on the last section.
    #[serde(default)]
    pub n_span: Option<usize>,
}

impl Aircraft {
    /// Reads, parses and validates a model file.
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::file(path, format!("cannot read the model: {e}")))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates a model from TOML text; `source` names it in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, InputError> {
        let aircraft: Aircraft = parse::from_toml(text, source)?;
        aircraft.validate(source)?;
        Ok(aircraft)
    }

    /// Checks every rule that the types alone cannot express.
    pub fn validate(&self, source: &str) -> Result<(), InputError> {
        validate::aircraft(self, source)
    }

    /// Finds a surface by name.
    pub fn surface(&self, name: &str) -> Option<&Surface> {
        self.surfaces.iter().find(|s| s.name == name)
    }
}

impl Surface {
    /// Total spanwise strips over all sections.
    pub fn n_span_total(&self) -> usize {
        self.sections.iter().filter_map(|s| s.n_span).sum()
    }

    /// Panels on this surface (one half when mirrored).
    pub fn n_panels(&self) -> usize {
        self.n_span_total() * self.n_chord
    }

    /// Planform area projected on the x-y plane, one half when mirrored [m^2].
    pub fn projected_area(&self) -> f64 {
        self.sections
            .windows(2)
            .map(|pair| {
                let dy = pair[1].leading_edge[1] - pair[0].leading_edge[1];
                0.5 * (pair[0].chord + pair[1].chord) * dy
            })
            .sum()
    }
}

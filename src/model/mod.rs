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
pub mod parse;
mod reference;
mod validate;

pub use error::InputError;
/// Standard gravity [m/s^2].
pub const STANDARD_GRAVITY: f64 = 9.80665;

pub use reference::{REFERENCE_AIRCRAFT_TOML, reference_aircraft, reference_aircraft_with_panels};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A whole aircraft as far as `downwash` needs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Aircraft {
    pub reference: Reference,
    #[serde(rename = "surface")]
    pub surfaces: Vec<Surface>,
    /// The rigid fuselage the wing and strut are clamped to; needed with a strut.
    #[serde(default)]
    pub fuselage: Option<Fuselage>,
    /// The wing's beam; without it the aircraft is rigid.
    #[serde(default)]
    pub structure: Option<Structure>,
    #[serde(default)]
    pub mass: Option<Mass>,
    #[serde(default, rename = "flight_point")]
    pub flight_points: Vec<FlightPoint>,
    /// Rigid control surfaces of the clean aircraft (elevator, reference aileron).
    #[serde(default, rename = "control")]
    pub controls: Vec<Control>,
    /// Downwash limits of the continuous movables (paper Table 4, `C_defl`).
    #[serde(default)]
    pub movable_limits: Option<MovableLimits>,
    /// What the CS-25 design gusts need beyond `[mass]`.
    #[serde(default)]
    pub gust: Option<GustData>,
}

/// The inputs of CS-25.341(a)(6)'s flight profile alleviation factor `F_g` beyond the maximum
/// take-off mass (`mass.total`): the maximum landing and zero-fuel masses [kg] and the maximum
/// operating altitude `Z_mo` [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GustData {
    pub max_landing_mass: f64,
    pub max_zero_fuel_mass: f64,
    pub max_operating_altitude_m: f64,
}

/// Downwash limits `[min, max]` of the flap, aileron and flaperon surfaces (paper Table 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MovableLimits {
    pub flap: [f64; 2],
    pub aileron: [f64; 2],
    pub flaperon: [f64; 2],
}

/// The rigid fuselage as a box: `0 <= x <= length`, `|y| <= width / 2`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fuselage {
    pub length: f64,
    pub width: f64,
}

/// The wing's elastic beam (DESIGN.md §4, Structure), clamped at the surface's root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Structure {
    /// The lifting surface the beam carries.
    #[serde(default = "default_structural_surface")]
    pub surface: String,
    /// Chord fraction of the elastic axis.
    pub elastic_axis: f64,
    /// Uniform beam elements from root to tip (a node is added at the strut attachment).
    pub n_elements: usize,
    #[serde(rename = "station")]
    pub stations: Vec<BeamStation>,
    #[serde(default)]
    pub strut: Option<Strut>,
    /// The elastic modes' structural damping `g`, as Nastran's modal damping (`TABDMP1` with
    /// the default `KDAMP`): a viscous `b = g omega_n m` per mode, so `g = 2 zeta` at
    /// resonance. Default 0.04 (`zeta` = 2 % of critical).
    #[serde(default = "default_structural_damping_g")]
    pub structural_damping_g: f64,
}

fn default_structural_surface() -> String {
    "wing".to_string()
}

/// The default `structural_damping_g`: `zeta` = 2 % of critical, the value gust analyses
/// commonly assume for a transport wing where no test data exist (an estimate).
pub const DEFAULT_STRUCTURAL_DAMPING_G: f64 = 0.04;

fn default_structural_damping_g() -> f64 {
    DEFAULT_STRUCTURAL_DAMPING_G
}

/// Beam properties at a spanwise station, interpolated linearly between stations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamStation {
    /// Fraction of the semi-span.
    pub eta: f64,
    /// Bending stiffness out of the wing plane [N m^2].
    pub ei_flap: f64,
    /// Bending stiffness in the wing plane [N m^2].
    pub ei_chord: f64,
    /// Torsional stiffness [N m^2].
    pub gj: f64,
    /// Axial stiffness [N].
    pub ea: f64,
    /// Mass per unit length of the beam, on the elastic axis [kg/m].
    pub mass_per_length: f64,
    /// The section's mass moment of inertia about the elastic axis per unit length [kg m]
    /// (torsional inertia; only the modes use it). An estimate where a model gives one; 0, the
    /// default, leaves torsion without inertia, so no torsion mode has a finite frequency.
    #[serde(default)]
    pub torsion_inertia_per_length: f64,
    /// The section's centre of gravity aft of the elastic axis [m] (modes only; default 0): it
    /// couples plunge and twist in the mass matrix. Measured along x, as the chord is: on an
    /// axis swept by `L` the section across it has its centre of gravity `cg_offset cos L`
    /// from the axis.
    #[serde(default)]
    pub cg_offset: f64,
}

/// A strut (bar, axial stiffness only) from a foot on the fuselage to a point on the wing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Strut {
    /// Attachment on the wing, fraction of the semi-span.
    pub wing_eta: f64,
    /// Attachment on the wing, chord fraction (tied to the elastic axis by a rigid arm).
    pub wing_chord_fraction: f64,
    /// Foot on the fuselage, starboard side [m].
    pub foot: [f64; 3],
    /// Axial stiffness [N].
    pub ea: f64,
}

/// The aircraft's mass (maximum take-off mass for all flight points, as the paper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    pub total: f64,
    pub cg: [f64; 3],
    /// The whole aircraft's pitch moment of inertia about its CG [kg m^2]: the free aircraft's
    /// modes need it (`downwash modes` without `--clamped`). An estimate where a model gives it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_inertia: Option<f64>,
    /// The whole aircraft's roll moment of inertia about the x axis through its CG [kg m^2]:
    /// the free aircraft's antisymmetric modes need it (`downwash flutter --symmetry anti`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_inertia: Option<f64>,
}

/// A flight point of the paper's Table 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FlightPoint {
    pub mach: f64,
    pub altitude_m: f64,
    /// Dynamic pressure [Pa], used as given.
    pub q_pa: f64,
    /// Which of CS-25.341(a)(1)'s design speeds the point is flown at, for its gusts:
    /// `"cruise"` (V_C, the default) or `"dive"` (V_D, where the reference gust velocity is
    /// halved, CS-25.341(a)(5)(ii)).
    #[serde(default, skip_serializing_if = "DesignSpeed::is_cruise")]
    pub design_speed: DesignSpeed,
}

/// Which design speed a flight point's gusts are met at (CS-25.341(a)(1)).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum DesignSpeed {
    /// `V_C`, the design cruising speed.
    #[default]
    Cruise,
    /// `V_D`, the design dive speed: half the reference gust velocity.
    Dive,
}

impl DesignSpeed {
    pub fn is_cruise(&self) -> bool {
        *self == Self::Cruise
    }

    /// `V_C` or `V_D`, as CS-25 writes them.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Cruise => "V_C",
            Self::Dive => "V_D",
        }
    }
}

/// A rigid control surface: the part of `surface` aft of its hinge line between two spanwise
/// fractions of the surface's semi-span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Control {
    pub name: String,
    pub surface: String,
    /// Spanwise extent, fractions of the surface's semi-span.
    pub eta: [f64; 2],
    /// Chord fraction aft of the hinge line.
    pub chord_fraction: f64,
    pub max_deflection_deg: f64,
}

/// Reference quantities for coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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

    /// Finds a control surface by name.
    pub fn control(&self, name: &str) -> Option<&Control> {
        self.controls.iter().find(|c| c.name == name)
    }
}

impl Surface {
    /// Total spanwise strips over all sections.
    pub fn n_span_total(&self) -> usize {
        self.sections
            .iter()
            .filter_map(|s| s.n_span)
            .fold(0, usize::saturating_add)
    }

    /// Panels on this surface (one half when mirrored).
    pub fn n_panels(&self) -> usize {
        self.n_span_total().saturating_mul(self.n_chord)
    }

    /// Spanwise position of the root and the tip [m].
    pub fn span_range(&self) -> (f64, f64) {
        let first = self.sections.first().map_or(0.0, |s| s.leading_edge[1]);
        let last = self.sections.last().map_or(0.0, |s| s.leading_edge[1]);
        (first, last)
    }

    /// Leading edge and chord at a fraction `eta` of the span from root to tip, interpolated
    /// linearly in y between sections.
    pub fn planform_at(&self, eta: f64) -> ([f64; 3], f64) {
        let (root, tip) = self.span_range();
        let y = root + eta.clamp(0.0, 1.0) * (tip - root);
        let pair = self
            .sections
            .windows(2)
            .find(|pair| y <= pair[1].leading_edge[1])
            .unwrap_or(&self.sections[self.sections.len() - 2..]);
        let (a, b) = (&pair[0], &pair[1]);
        let t = ((y - a.leading_edge[1]) / (b.leading_edge[1] - a.leading_edge[1])).clamp(0.0, 1.0);
        let le = std::array::from_fn(|i| {
            a.leading_edge[i] + t * (b.leading_edge[i] - a.leading_edge[i])
        });
        (le, a.chord + t * (b.chord - a.chord))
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

impl FlightPoint {
    /// Speed of sound of the ISA atmosphere at the flight point's altitude [m/s]: temperature
    /// 288.15 K - 6.5 K/km up to 11 km, 216.65 K above (ICAO Doc 7488).
    pub fn speed_of_sound_m_s(&self) -> f64 {
        const GAMMA: f64 = 1.4;
        const GAS_CONSTANT: f64 = 287.052_87; // J / (kg K), dry air
        let temperature = if self.altitude_m <= 11_000.0 {
            288.15 - 0.0065 * self.altitude_m
        } else {
            216.65
        };
        (GAMMA * GAS_CONSTANT * temperature).sqrt()
    }

    /// True airspeed `U = M a` [m/s]; the dynamic pressure `q_pa` is used as given.
    pub fn speed_m_s(&self) -> f64 {
        self.mach * self.speed_of_sound_m_s()
    }
}

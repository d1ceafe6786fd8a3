//! Shared helpers for the integration tests.
#![allow(dead_code)]

use downwash::model::Aircraft;

pub fn assert_close(value: f64, reference: f64, relative: f64, what: &str) {
    let error = (value - reference).abs() / reference.abs();
    eprintln!("{what}: {value:.9e} (reference {reference:.9e}, relative error {error:.1e})");
    assert!(
        error <= relative,
        "{what}: {value} vs reference {reference} (relative error {error:.2e} > {relative:.0e})"
    );
}

/// A straight unswept wing of span `span` and chord 1 along +y with a uniform beam on its
/// elastic axis at 40 % chord, and extra TOML appended (a strut, a fuselage, ...).
pub fn uniform_beam_wing(
    span: f64,
    n_elements: usize,
    stiffness: [f64; 4],
    extra: &str,
) -> Aircraft {
    let text = format!(
        r#"
[reference]
area = {area}
chord = 1.0
span = {full}
moment_point = [0.25, 0.0, 0.0]
[[surface]]
name = "wing"
n_chord = 4
[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
n_span = 20
[[surface.section]]
leading_edge = [0.0, {span}, 0.0]
chord = 1.0
[structure]
elastic_axis = 0.4
n_elements = {n_elements}
{s0}{s1}
{extra}
"#,
        area = 2.0 * span,
        full = 2.0 * span,
        s0 = station(0.0, stiffness, 0.0),
        s1 = station(1.0, stiffness, 0.0),
    );
    Aircraft::from_toml(&text, "test beam").expect("valid test model")
}

/// One `[[structure.station]]` block with stiffnesses `[EI_flap, EI_chord, GJ, EA]`.
pub fn station(eta: f64, stiffness: [f64; 4], mass_per_length: f64) -> String {
    let [ei_flap, ei_chord, gj, ea] = stiffness;
    format!(
        "[[structure.station]]\neta = {eta}\nei_flap = {ei_flap}\nei_chord = {ei_chord}\ngj = {gj}\nea = {ea}\nmass_per_length = {mass_per_length}\n"
    )
}

/// A deterministic pseudo-random sequence in [-1, 1) (splitmix64).
pub struct Sequence(u64);

impl Sequence {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

//! The built-in reference aircraft: the UHARW of the paper's Table 1, kept in
//! `sweeps/aircraft/uharw.toml` and embedded here so that tests and benchmarks need no file.

use super::{Aircraft, InputError};

/// The text of `sweeps/aircraft/uharw.toml`.
pub const REFERENCE_AIRCRAFT_TOML: &str = include_str!("../../sweeps/aircraft/uharw.toml");

/// The reference aircraft, parsed and validated.
pub fn reference_aircraft() -> Result<Aircraft, InputError> {
    Aircraft::from_toml(
        REFERENCE_AIRCRAFT_TOML,
        "sweeps/aircraft/uharw.toml (built in)",
    )
}

/// The reference aircraft re-panelled to `total` panels on both halves, for benchmarks:
/// 920, 1840 (as built in) or 4000, keeping 10 chordwise panels on each surface.
pub fn reference_aircraft_with_panels(total: usize) -> Option<Aircraft> {
    let (wing, tail) = match total {
        920 => (36, 10),
        1840 => (72, 20),
        4000 => (160, 40),
        _ => return None,
    };
    let mut aircraft = reference_aircraft().expect("the built-in model is valid");
    for (surface, n_span) in aircraft.surfaces.iter_mut().zip([wing, tail]) {
        surface.sections[0].n_span = Some(n_span);
    }
    debug_assert_eq!(
        2 * aircraft
            .surfaces
            .iter()
            .map(|s| s.n_panels())
            .sum::<usize>(),
        total
    );
    Some(aircraft)
}

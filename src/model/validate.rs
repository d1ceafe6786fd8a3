//! Rules of a valid model that serde's types cannot express: positive sizes, finite numbers,
//! sections in increasing span, at least one panel.

use super::{Aircraft, InputError, Section, Surface};
use std::fmt::Display;

pub(super) fn aircraft(aircraft: &Aircraft, source: &str) -> Result<(), InputError> {
    let bad = |key: String, value: &dyn std::fmt::Display, reason: &str| {
        InputError::new(source, key, value, reason)
    };
    let reference = &aircraft.reference;
    for (key, value) in [
        ("reference.area", reference.area),
        ("reference.chord", reference.chord),
        ("reference.span", reference.span),
    ] {
        positive(value).map_err(|reason| bad(key.to_string(), &value, reason))?;
    }
    for (axis, value) in reference.moment_point.iter().enumerate() {
        finite(*value)
            .map_err(|reason| bad(format!("reference.moment_point[{axis}]"), value, reason))?;
    }
    if aircraft.surfaces.is_empty() {
        return Err(bad(
            "surface".into(),
            &"[]",
            "the model has no lifting surface",
        ));
    }
    for (index, surface) in aircraft.surfaces.iter().enumerate() {
        let key = format!("surface[{index}]");
        if aircraft.surfaces[..index]
            .iter()
            .any(|s| s.name == surface.name)
        {
            return Err(bad(
                format!("{key}.name"),
                &surface.name,
                "two surfaces share this name",
            ));
        }
        self::surface(surface, &key, source)?;
    }
    let total: usize = aircraft
        .surfaces
        .iter()
        .map(|s| s.n_panels().saturating_mul(if s.mirror { 2 } else { 1 }))
        .fold(0, usize::saturating_add);
    if total > MAX_PANELS {
        let gigabytes = (total as f64).powi(2) * 8.0 / 1e9;
        return Err(bad(
            "surface".into(),
            &format!("{total} panels"),
            &format!(
                "more than {MAX_PANELS} panels on both halves: the full model's influence matrix alone would need {gigabytes:.0} GB"
            ),
        ));
    }
    rest(aircraft, source)
}

/// The largest lattice (both halves) a model may have: a 20000 x 20000 f64 matrix is 3.2 GB.
pub const MAX_PANELS: usize = 20_000;

/// Fuselage, structure, mass, flight points and controls.
fn rest(aircraft: &Aircraft, source: &str) -> Result<(), InputError> {
    let bad =
        |key: &str, value: &dyn Display, reason: &str| InputError::new(source, key, value, reason);
    let check = |key: &str, value: f64, rule: fn(f64) -> Result<(), &'static str>| {
        rule(value).map_err(|reason| bad(key, &value, reason))
    };
    if let Some(fuselage) = &aircraft.fuselage {
        check("fuselage.length", fuselage.length, positive)?;
        check("fuselage.width", fuselage.width, positive)?;
    }
    if let Some(structure) = &aircraft.structure {
        let Some(surface) = aircraft.surface(&structure.surface) else {
            return Err(bad(
                "structure.surface",
                &structure.surface,
                "no surface has this name",
            ));
        };
        if !surface.mirror {
            return Err(bad(
                "structure.surface",
                &structure.surface,
                "the beam's surface must be mirrored (mirror = true): the structure is built for both wings",
            ));
        }
        check(
            "structure.elastic_axis",
            structure.elastic_axis,
            fraction_open,
        )?;
        if structure.n_elements == 0 {
            return Err(bad(
                "structure.n_elements",
                &0,
                "needs at least one beam element",
            ));
        }
        if structure.stations.is_empty() {
            return Err(bad(
                "structure.station",
                &"[]",
                "needs beam properties at eta = 0 and eta = 1",
            ));
        }
        for (i, station) in structure.stations.iter().enumerate() {
            let key = |name: &str| format!("structure.station[{i}].{name}");
            check(&key("eta"), station.eta, fraction_closed)?;
            for (name, value) in [
                ("ei_flap", station.ei_flap),
                ("ei_chord", station.ei_chord),
                ("gj", station.gj),
                ("ea", station.ea),
            ] {
                check(&key(name), value, positive)?;
            }
            check(
                &key("mass_per_length"),
                station.mass_per_length,
                non_negative,
            )?;
            if i > 0 && station.eta <= structure.stations[i - 1].eta {
                return Err(bad(
                    &key("eta"),
                    &station.eta,
                    "stations must increase in eta",
                ));
            }
        }
        let (first, last) = (
            &structure.stations[0],
            &structure.stations[structure.stations.len() - 1],
        );
        if first.eta != 0.0 {
            return Err(bad(
                "structure.station[0].eta",
                &first.eta,
                "the first station must be at eta = 0",
            ));
        }
        if last.eta != 1.0 {
            let key = format!("structure.station[{}].eta", structure.stations.len() - 1);
            return Err(bad(&key, &last.eta, "the last station must be at eta = 1"));
        }
        if let Some(strut) = &structure.strut {
            check("structure.strut.wing_eta", strut.wing_eta, fraction_open)?;
            check(
                "structure.strut.wing_chord_fraction",
                strut.wing_chord_fraction,
                fraction_closed,
            )?;
            check("structure.strut.ea", strut.ea, positive)?;
            for (axis, value) in strut.foot.iter().enumerate() {
                check(&format!("structure.strut.foot[{axis}]"), *value, finite)?;
            }
            let foot = format!("[{}, {}, {}]", strut.foot[0], strut.foot[1], strut.foot[2]);
            let (le, chord) = surface.planform_at(strut.wing_eta);
            let attachment = [le[0] + strut.wing_chord_fraction * chord, le[1], le[2]];
            let length = (0..3)
                .map(|i| (attachment[i] - strut.foot[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            if length <= 1e-6 * surface.span_range().1.abs().max(1.0) {
                return Err(bad(
                    "structure.strut.foot",
                    &foot,
                    "the strut has no length: its foot is its wing attachment",
                ));
            }
            let Some(fuselage) = &aircraft.fuselage else {
                return Err(bad(
                    "structure.strut.foot",
                    &foot,
                    "a strut needs a [fuselage] to stand on",
                ));
            };
            let inside = (0.0..=fuselage.length).contains(&strut.foot[0])
                && strut.foot[1].abs() <= 0.5 * fuselage.width;
            if !inside {
                return Err(bad(
                    "structure.strut.foot",
                    &foot,
                    &format!(
                        "the strut foot lies outside the fuselage (0 <= x <= {}, |y| <= {})",
                        fuselage.length,
                        0.5 * fuselage.width
                    ),
                ));
            }
        }
    }
    if let Some(mass) = &aircraft.mass {
        check("mass.total", mass.total, positive)?;
        for (axis, value) in mass.cg.iter().enumerate() {
            check(&format!("mass.cg[{axis}]"), *value, finite)?;
        }
    }
    for (i, point) in aircraft.flight_points.iter().enumerate() {
        let key = |name: &str| format!("flight_point[{i}].{name}");
        check(&key("mach"), point.mach, finite)?;
        if !(0.0..1.0).contains(&point.mach) {
            return Err(bad(
                &key("mach"),
                &point.mach,
                "must be subsonic, 0 <= M < 1",
            ));
        }
        check(&key("q_pa"), point.q_pa, positive)?;
        check(&key("altitude_m"), point.altitude_m, finite)?;
        if !(-1000.0..=20000.0).contains(&point.altitude_m) {
            return Err(bad(
                &key("altitude_m"),
                &point.altitude_m,
                "outside the ISA troposphere and lower stratosphere (-1000 to 20000 m)",
            ));
        }
    }
    if let Some(limits) = &aircraft.movable_limits {
        for (name, [lo, hi]) in [
            ("flap", limits.flap),
            ("aileron", limits.aileron),
            ("flaperon", limits.flaperon),
        ] {
            let key = format!("movable_limits.{name}");
            check(&key, lo, finite)?;
            check(&key, hi, finite)?;
            if lo > hi {
                return Err(bad(
                    &key,
                    &format!("[{lo}, {hi}]"),
                    "the lower limit exceeds the upper",
                ));
            }
        }
    }
    for (i, control) in aircraft.controls.iter().enumerate() {
        let key = |name: &str| format!("control[{i}].{name}");
        if aircraft.controls[..i]
            .iter()
            .any(|c| c.name == control.name)
        {
            return Err(bad(
                &key("name"),
                &control.name,
                "two controls share this name",
            ));
        }
        if aircraft.surface(&control.surface).is_none() {
            return Err(bad(
                &key("surface"),
                &control.surface,
                "no surface has this name",
            ));
        }
        let [from, to] = control.eta;
        check(&format!("control[{i}].eta[0]"), from, fraction_closed)?;
        check(&format!("control[{i}].eta[1]"), to, fraction_closed)?;
        if from >= to {
            return Err(bad(
                &key("eta"),
                &format!("[{from}, {to}]"),
                "the extent must go from inboard to outboard",
            ));
        }
        check(
            &key("chord_fraction"),
            control.chord_fraction,
            fraction_open,
        )?;
        check(
            &key("max_deflection_deg"),
            control.max_deflection_deg,
            positive,
        )?;
    }
    Ok(())
}

fn non_negative(value: f64) -> Result<(), &'static str> {
    finite(value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err("must not be negative")
    }
}

/// Strictly between 0 and 1.
fn fraction_open(value: f64) -> Result<(), &'static str> {
    finite(value)?;
    if value > 0.0 && value < 1.0 {
        Ok(())
    } else {
        Err("must lie strictly between 0 and 1")
    }
}

fn fraction_closed(value: f64) -> Result<(), &'static str> {
    finite(value)?;
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err("must lie between 0 and 1")
    }
}

fn surface(surface: &Surface, key: &str, source: &str) -> Result<(), InputError> {
    let bad = |key: String, value: &dyn std::fmt::Display, reason: &str| {
        InputError::new(source, key, value, reason)
    };
    if surface.name.trim().is_empty() {
        return Err(bad(
            format!("{key}.name"),
            &"\"\"",
            "a surface needs a name",
        ));
    }
    if surface.n_chord == 0 {
        return Err(bad(
            format!("{key}.n_chord"),
            &0,
            "needs at least one chordwise panel",
        ));
    }
    if surface.sections.len() < 2 {
        return Err(bad(
            format!("{key}.section"),
            &surface.sections.len(),
            "a surface needs at least two sections",
        ));
    }
    let last = surface.sections.len() - 1;
    for (index, section) in surface.sections.iter().enumerate() {
        let key = format!("{key}.section[{index}]");
        self::section(section, &key, index == last, source)?;
        if surface.mirror && index == 0 && section.leading_edge[1] < 0.0 {
            return Err(bad(
                format!("{key}.leading_edge[1]"),
                &section.leading_edge[1],
                "a mirrored surface is written for y >= 0",
            ));
        }
        if index > 0 {
            let previous = surface.sections[index - 1].leading_edge[1];
            if section.leading_edge[1] <= previous {
                return Err(bad(
                    format!("{key}.leading_edge[1]"),
                    &section.leading_edge[1],
                    &format!(
                        "sections must increase in span (y), the previous one is at {previous}"
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn section(section: &Section, key: &str, is_last: bool, source: &str) -> Result<(), InputError> {
    let bad = |key: String, value: &dyn std::fmt::Display, reason: &str| {
        InputError::new(source, key, value, reason)
    };
    for (axis, value) in section.leading_edge.iter().enumerate() {
        finite(*value)
            .map_err(|reason| bad(format!("{key}.leading_edge[{axis}]"), value, reason))?;
    }
    positive(section.chord)
        .map_err(|reason| bad(format!("{key}.chord"), &section.chord, reason))?;
    finite(section.twist_deg)
        .map_err(|reason| bad(format!("{key}.twist_deg"), &section.twist_deg, reason))?;
    match (section.n_span, is_last) {
        (Some(0), false) => Err(bad(
            format!("{key}.n_span"),
            &0,
            "needs at least one spanwise panel",
        )),
        (None, false) => Err(bad(
            format!("{key}.n_span"),
            &"(missing)",
            "every section but the last needs the number of strips to the next one",
        )),
        (Some(n), true) => Err(bad(
            format!("{key}.n_span"),
            &n,
            "the last section has no next section to reach; remove the key",
        )),
        _ => Ok(()),
    }
}

fn finite(value: f64) -> Result<(), &'static str> {
    if value.is_finite() {
        Ok(())
    } else {
        Err("must be a finite number")
    }
}

fn positive(value: f64) -> Result<(), &'static str> {
    finite(value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err("must be positive")
    }
}

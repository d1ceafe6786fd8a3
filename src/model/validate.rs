//! Rules of a valid model that serde's types cannot express: positive sizes, finite numbers,
//! sections in increasing span, at least one panel.

use super::{Aircraft, InputError, Section, Surface};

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
    Ok(())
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

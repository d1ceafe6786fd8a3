//! Control nets as CSV files: header `i,l,value` for one surface (flap or aileron) or
//! `i,l,flap,aileron` for a flaperon, with `i` chordwise from 0 at the hinge line and `l`
//! spanwise from 0 at `y1`; every control point exactly once. Errors name the file, the row and
//! the column.

use super::surfaces::{ControlNets, MovableKind};
use crate::model::InputError;
use std::path::Path;

/// Reads a control net for a spline of `n_u x n_v` points.
pub fn read_csv(
    path: &Path,
    kind: MovableKind,
    n_u: usize,
    n_v: usize,
) -> Result<ControlNets, InputError> {
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| InputError::file(path, format!("cannot read the control net: {e}")))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| InputError::file(path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let expected: &[&str] = if kind == MovableKind::Flaperon {
        &["i", "l", "flap", "aileron"]
    } else {
        &["i", "l", "value"]
    };
    if headers != expected {
        return Err(InputError::new(
            &file,
            "header",
            headers.join(","),
            format!(
                "expected {} for --surface {}",
                expected.join(","),
                kind.name()
            ),
        ));
    }
    let columns = expected.len() - 2;
    let mut values = vec![vec![f64::NAN; n_u * n_v]; columns];
    for (line, record) in reader.records().enumerate() {
        let row = line + 2;
        let record =
            record.map_err(|e| InputError::new(&file, format!("row {row}"), "", e.to_string()))?;
        let field = |c: usize| record.get(c).unwrap_or("");
        let index = |c: usize, n: usize, name: &str| -> Result<usize, InputError> {
            let text = field(c);
            let value: usize = text.parse().map_err(|_| {
                InputError::new(
                    &file,
                    format!("row {row}, {name}"),
                    text,
                    "not a control-point index",
                )
            })?;
            if value >= n {
                return Err(InputError::new(
                    &file,
                    format!("row {row}, {name}"),
                    value,
                    format!("outside 0..{n} for this region"),
                ));
            }
            Ok(value)
        };
        let (i, l) = (index(0, n_u, "i")?, index(1, n_v, "l")?);
        for (c, target) in values.iter_mut().enumerate() {
            let text = field(2 + c);
            let value: f64 = text.parse().map_err(|_| {
                InputError::new(
                    &file,
                    format!("row {row}, {}", expected[2 + c]),
                    text,
                    "not a number",
                )
            })?;
            if !value.is_finite() {
                return Err(InputError::new(
                    &file,
                    format!("row {row}, {}", expected[2 + c]),
                    text,
                    "must be finite",
                ));
            }
            if !target[i + n_u * l].is_nan() {
                return Err(InputError::new(
                    &file,
                    format!("row {row}"),
                    format!("i = {i}, l = {l}"),
                    "this control point is given twice",
                ));
            }
            target[i + n_u * l] = value;
        }
    }
    if let Some(missing) = values[0].iter().position(|v| v.is_nan()) {
        return Err(InputError::new(
            &file,
            "control points",
            format!("i = {}, l = {}", missing % n_u, missing / n_u),
            format!(
                "missing: the region has {n_u} x {n_v} control points (chordwise x spanwise), every one needs a value"
            ),
        ));
    }
    let mut columns = values.into_iter();
    Ok(match kind {
        MovableKind::Flap => ControlNets {
            flap: columns.next(),
            aileron: None,
        },
        MovableKind::Aileron => ControlNets {
            flap: None,
            aileron: columns.next(),
        },
        MovableKind::Flaperon => ControlNets {
            flap: columns.next(),
            aileron: columns.next(),
        },
    })
}

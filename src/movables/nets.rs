//! Control nets as CSV files: header `i,l,value` for one surface (flap or aileron) or
//! `i,l,flap,aileron` for a flaperon, with `i` chordwise from 0 at the hinge line and `l`
//! spanwise from 0 at `y1`; every control point exactly once. A value is a downwash (a flow
//! angle's tangent), so it must lie within +-1. Errors name the file, the row and the column.

use super::surfaces::{ControlNets, MovableKind};
use crate::model::InputError;
use std::path::Path;

/// The largest downwash a control point may take.
const MAX_DOWNWASH: f64 = 1.0;

/// Reads a control net for a spline of `n_u x n_v` points.
pub fn read_csv(
    path: &Path,
    kind: MovableKind,
    n_u: usize,
    n_v: usize,
) -> Result<ControlNets, InputError> {
    let bytes = std::fs::read(path)
        .map_err(|e| InputError::file(path, format!("cannot read the control net: {e}")))?;
    parse_csv(&bytes, &path.display().to_string(), kind, n_u, n_v)
}

/// [`read_csv`] on the bytes of a file named `file` (for messages).
pub fn parse_csv(
    bytes: &[u8],
    file: &str,
    kind: MovableKind,
    n_u: usize,
    n_v: usize,
) -> Result<ControlNets, InputError> {
    let file = file.to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| InputError::new(&file, "header", "", e.to_string()))?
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
    let net = Net {
        file: &file,
        columns: expected,
        n_u,
        n_v,
    };
    let mut values = vec![vec![f64::NAN; n_u * n_v]; expected.len() - 2];
    for (line, record) in reader.records().enumerate() {
        let row = line + 2;
        let record =
            record.map_err(|e| InputError::new(&file, format!("row {row}"), "", e.to_string()))?;
        net.read_row(row, &record, &mut values)?;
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

/// What a row is read against.
struct Net<'a> {
    file: &'a str,
    columns: &'a [&'a str],
    n_u: usize,
    n_v: usize,
}

impl Net<'_> {
    fn error(
        &self,
        row: usize,
        column: &str,
        value: impl std::fmt::Display,
        reason: &str,
    ) -> InputError {
        InputError::new(self.file, format!("row {row}, {column}"), value, reason)
    }

    fn index(&self, row: usize, text: &str, column: &str, n: usize) -> Result<usize, InputError> {
        let value: usize = text
            .parse()
            .map_err(|_| self.error(row, column, text, "not a control-point index"))?;
        if value >= n {
            return Err(self.error(
                row,
                column,
                value,
                &format!("outside 0..{n} for this region"),
            ));
        }
        Ok(value)
    }

    /// Puts one record's values into `values` (one vector per value column).
    fn read_row(
        &self,
        row: usize,
        record: &csv::StringRecord,
        values: &mut [Vec<f64>],
    ) -> Result<(), InputError> {
        let field = |c: usize| record.get(c).unwrap_or("");
        let i = self.index(row, field(0), "i", self.n_u)?;
        let l = self.index(row, field(1), "l", self.n_v)?;
        for (c, target) in values.iter_mut().enumerate() {
            let (text, column) = (field(2 + c), self.columns[2 + c]);
            let value: f64 = text
                .parse()
                .map_err(|_| self.error(row, column, text, "not a number"))?;
            if !value.is_finite() || value.abs() > MAX_DOWNWASH {
                return Err(self.error(
                    row,
                    column,
                    text,
                    "a downwash must be a finite number within +-1",
                ));
            }
            let slot = &mut target[i + self.n_u * l];
            if !slot.is_nan() {
                return Err(InputError::new(
                    self.file,
                    format!("row {row}"),
                    format!("i = {i}, l = {l}"),
                    "this control point is given twice",
                ));
            }
            *slot = value;
        }
        Ok(())
    }
}

//! The writing shared by the study commands' folders (`downwash optimise`, `gla`, `flutter`,
//! `sweep`): a CSV of rows, a control net (`i,l,value`, which `downwash trim` reads back), a
//! text file, each refused whole if a number in it is not finite ([`super::finite`]); a region
//! as its `--region` text; and the input error of a file that cannot be written (bad input:
//! exit code 2).

use super::finite::NonFinite;
use crate::model::InputError;
use crate::movables::Region;
use serde::Serialize;
use std::path::Path;

/// The `--region` text of a region.
pub fn region_text(r: &Region) -> String {
    format!(
        "y1={},y2={},c_mov={},dy_cp={}",
        r.y1, r.y2, r.c_mov, r.dy_cp
    )
}

/// A file or folder under `--out` that cannot be written.
pub(crate) fn folder_error(path: &Path, e: impl std::fmt::Display) -> InputError {
    InputError::new(
        "command line",
        "--out",
        path.display(),
        format!("cannot write: {e}"),
    )
}

/// Writes a CSV of rows that must all be finite.
pub(crate) fn write_csv<T: Serialize>(path: &Path, rows: &[T], what: &str) -> anyhow::Result<()> {
    crate::report::finite::check(rows).map_err(|found| {
        anyhow::anyhow!("{what}: a non-finite number, {found}; nothing was written")
    })?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let text = String::from_utf8(writer.into_inner()?)?;
    std::fs::write(path, text).map_err(|e| folder_error(path, e))?;
    Ok(())
}

/// Writes the net file `folder/name`: `i,l,value` or `i,l,flap,aileron`, every control point
/// once; refused, naming the file and the control point, if a value is not finite.
pub(crate) fn write_net(
    folder: &Path,
    name: &str,
    n_u: usize,
    columns: &[&[f64]],
) -> anyhow::Result<()> {
    let labels: &[&str] = if columns.len() == 2 {
        &["flap", "aileron"]
    } else {
        &["value"]
    };
    for (column, label) in columns.iter().zip(labels) {
        crate::report::finite::check_all(column.iter().copied(), || label.to_string())
            .map_err(not_written(name))?;
    }
    let mut text = format!("i,l,{}\n", labels.join(","));
    for c in 0..columns[0].len() {
        let values: Vec<String> = columns.iter().map(|v| format!("{}", v[c])).collect();
        text += &format!("{},{},{}\n", c % n_u, c / n_u, values.join(","));
    }
    let path = folder.join(name);
    std::fs::write(&path, text).map_err(|e| folder_error(&path, e))?;
    Ok(())
}

/// Writes `text` to `path`.
pub(crate) fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).map_err(|e| folder_error(path, e))?;
    Ok(())
}

/// The error for an output `what` refused because it holds the non-finite number `found`.
pub(crate) fn not_written(what: impl std::fmt::Display) -> impl FnOnce(NonFinite) -> anyhow::Error {
    move |found| anyhow::anyhow!("{what}: a non-finite number, {found}; not written")
}

/// `value` as JSON text, or an error naming the first non-finite number in it (JSON would
/// write `null` for it).
pub(crate) fn finite_json<T: Serialize + ?Sized>(value: &T, what: &str) -> anyhow::Result<String> {
    super::finite::check(value).map_err(|found| {
        anyhow::anyhow!(
            "{what}: the result holds a non-finite number, {found}; nothing was written"
        )
    })?;
    Ok(serde_json::to_string(value)?)
}

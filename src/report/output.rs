//! The small pieces every output folder's writer shares: the error of a file that cannot be
//! written (bad input naming `--out`, exit code 2), the error of an output refused for a
//! non-finite number, a region as its `--region` text, and the control-net files
//! (`i,l,value`) that `downwash trim` reads back.

use super::finite::{self, NonFinite};
use crate::model::InputError;
use crate::movables::Region;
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

/// The error for an output `what` refused because it holds the non-finite number `found`.
pub(crate) fn not_written(what: impl std::fmt::Display) -> impl FnOnce(NonFinite) -> anyhow::Error {
    move |found| anyhow::anyhow!("{what}: a non-finite number, {found}; not written")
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
        finite::check_all(column.iter().copied(), || label.to_string())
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

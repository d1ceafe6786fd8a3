//! Parsing a complex downwash per panel (CSV `panel,re,im`, normalised by U, panels in the
//! lattice's order), what `downwash aero --reduced-frequency` solves the doublet-lattice method
//! for ([`super::dlm`]). Every error names the file, the line and the value.

use crate::model::InputError;

/// The `panel,re,im` rows of the CSV `source` (its `reader`, past its `headers`): every panel
/// once, in order, for a lattice of `n` panels.
pub fn read_downwash<R: std::io::Read>(
    (source, mut reader, headers): (String, csv::Reader<R>, csv::StringRecord),
    n: usize,
) -> Result<Vec<faer::c64>, InputError> {
    if headers.iter().collect::<Vec<_>>() != ["panel", "re", "im"] {
        return Err(InputError::new(
            &source,
            "header",
            headers.iter().collect::<Vec<_>>().join(","),
            "must be panel,re,im",
        ));
    }
    let mut w = Vec::with_capacity(n);
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| InputError::new(&source, "row", row, e.to_string()))?;
        let line = record.position().map_or(row as u64 + 2, |p| p.line());
        let field = |k: usize, name: &str| -> Result<f64, InputError> {
            let text = record.get(k).unwrap_or("");
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    InputError::new(
                        &source,
                        format!("line {line} {name}"),
                        text,
                        "not a finite number",
                    )
                })
        };
        let panel = record.get(0).unwrap_or("");
        if panel.parse::<usize>().ok() != Some(row) {
            return Err(InputError::new(
                &source,
                format!("line {line} panel"),
                panel,
                format!("expected panel {row} (every panel once, in mesh order)"),
            ));
        }
        w.push(faer::c64::new(field(1, "re")?, field(2, "im")?));
    }
    if w.len() != n {
        return Err(InputError::new(
            &source,
            "panel",
            w.len(),
            format!("the lattice has {n} panels"),
        ));
    }
    Ok(w)
}

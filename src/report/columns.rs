//! The columns of a CSV as the points of a figure's lines (`downwash plot`): per `y` column its
//! `[x, y]` points; an empty cell leaves its point out (a run that did not solve), anything
//! else that is not a finite number is an input error naming the file, the line and the column.

use crate::model::InputError;

/// Per column of `ys`, its `[x, y]` points from the CSV `source` (its `reader`, past its
/// `headers`), rows with an empty `y` cell left out.
pub fn read_columns<R: std::io::Read>(
    (source, mut reader, headers): (String, csv::Reader<R>, csv::StringRecord),
    x: &str,
    ys: &[&str],
) -> Result<Vec<Vec<[f64; 2]>>, InputError> {
    let index = |column: &str, flag: &str| {
        headers.iter().position(|h| h == column).ok_or_else(|| {
            InputError::flag(
                flag,
                column,
                format!(
                    "{source} has no such column (it has: {})",
                    headers.iter().collect::<Vec<_>>().join(", ")
                ),
            )
        })
    };
    let x_at = index(x, "--x")?;
    let y_at = ys
        .iter()
        .map(|y| index(y, "--y"))
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = vec![Vec::new(); ys.len()];
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| InputError::new(&source, "row", row, e.to_string()))?;
        let line = record.position().map_or(row as u64 + 2, |p| p.line());
        let number = |k: usize| -> Result<Option<f64>, InputError> {
            let cell = record.get(k).unwrap_or("");
            if cell.is_empty() {
                return Ok(None);
            }
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    InputError::new(
                        &source,
                        format!("line {line} {}", &headers[k]),
                        cell,
                        "not a finite number",
                    )
                })
        };
        let Some(x_value) = number(x_at)? else {
            continue;
        };
        for (points, &k) in out.iter_mut().zip(&y_at) {
            if let Some(y_value) = number(k)? {
                points.push([x_value, y_value]);
            }
        }
    }
    Ok(out)
}

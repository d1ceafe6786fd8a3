//! Reading a control schedule (`time_s,i,l,value`, what `downwash gla` writes and `downwash
//! gust --schedule` reads): every control point of a region at each knot's time, the knots
//! from `t = 0` in increasing time (they may be unevenly spaced), linear in between
//! ([`Schedule`]). Every error names the file, the line and the value.

use super::response::Schedule;
use crate::model::InputError;
use std::path::Path;

/// Reads `time_s,i,l,value`: knots from `t = 0` in increasing time (not necessarily evenly
/// spaced), every control point at each.
pub fn read_schedule(path: &Path, n_u: usize, n_v: usize) -> Result<Schedule, InputError> {
    let source = path.display().to_string();
    let bad = |line: usize, value: String, reason: &str| {
        InputError::new(&source, format!("line {line}"), value, reason.to_string())
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read the schedule: {e}")))?;
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header.trim() == "time_s,i,l,value" => {}
        other => {
            return Err(bad(
                1,
                other.map_or(String::new(), |(_, h)| h.to_string()),
                "expected the header time_s,i,l,value",
            ));
        }
    }
    let mut times: Vec<f64> = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); n_u * n_v];
    for (k, line) in lines {
        let n = k + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [t, i, l, v] = fields[..] else {
            return Err(bad(
                n,
                line.to_string(),
                "expected four fields: time_s,i,l,value",
            ));
        };
        let t: f64 = t
            .parse()
            .map_err(|_| bad(n, t.to_string(), "time_s is not a number"))?;
        let v: f64 = v
            .parse()
            .map_err(|_| bad(n, v.to_string(), "value is not a number"))?;
        let (Ok(i), Ok(l)) = (i.parse::<usize>(), l.parse::<usize>()) else {
            return Err(bad(
                n,
                format!("{i},{l}"),
                "i and l are control-point indices",
            ));
        };
        if i >= n_u || l >= n_v {
            return Err(bad(
                n,
                format!("{i},{l}"),
                &format!("the region has {n_u} x {n_v} control points (i, l counted from 0)"),
            ));
        }
        if !(t.is_finite() && v.is_finite()) {
            return Err(bad(n, line.to_string(), "time and value must be finite"));
        }
        if times.last().is_none_or(|&last| t > last) {
            times.push(t);
        }
        let knot = times.len() - 1;
        if (t - times[knot]).abs() > 1e-12 * (1.0 + t.abs()) {
            return Err(bad(n, t.to_string(), "knots must come in increasing time"));
        }
        let c = i + n_u * l;
        if values[c].len() != knot {
            return Err(bad(
                n,
                format!("{i},{l}"),
                "each control point once per knot, from the first knot on",
            ));
        }
        values[c].push(v);
    }
    if times.len() < 2 || times[0].abs() > 1e-12 {
        return Err(InputError::new(
            &source,
            "time_s",
            times.first().copied().unwrap_or(f64::NAN),
            "a schedule starts at t = 0 and has at least two knots",
        ));
    }
    if let Some(c) = values.iter().position(|v| v.len() != times.len()) {
        return Err(InputError::new(
            &source,
            "i,l",
            format!("{},{}", c % n_u, c / n_u),
            "missing at some knots: every control point needs a value at every knot",
        ));
    }
    Ok(Schedule {
        times_s: times,
        values,
    })
}

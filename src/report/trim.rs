//! What `downwash trim` and `downwash loads` write: a trim's JSON, with the movable's hinge
//! moments and the case that `downwash discretise` rebuilds ([`crate::movables::rebuild`]), and
//! the limit-load envelope's CSV.

use crate::movables::hinge::{self, HingeLoad};
use crate::movables::{Movable, MovableCase};
use crate::trim::{EnvelopeStation, ExtraOutputs, TrimResult, TrimSetup};
use std::path::{Path, PathBuf};

/// A trim's result as JSON; with a movable (its extra outputs and its recorded case), its hinge
/// moments under `load` and the case as `movable`.
pub fn trim_json(
    setup: &TrimSetup,
    result: &TrimResult,
    load: HingeLoad,
    movable: Option<(&Movable, &ExtraOutputs, MovableCase)>,
) -> serde_json::Result<serde_json::Value> {
    let mut value = serde_json::to_value(result)?;
    if let Some((m, extra, case)) = movable {
        let strips = m.hinge_moments(setup, result, load, extra);
        value["hinge_load"] = load.name().into();
        value["hinge_moment_total"] = hinge::total(&strips).into();
        value["hinge_moment_strips"] = serde_json::to_value(&strips)?;
        value["movable"] = serde_json::to_value(case)?;
    }
    Ok(value)
}

/// The model's path as `trim --out` records it: relative to the result file's folder.
pub fn model_relative_to(model: &Path, out: Option<&PathBuf>) -> PathBuf {
    let Some(out) = out else {
        return model.to_path_buf();
    };
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let folder = absolute(out)
        .parent()
        .map_or_else(|| PathBuf::from("/"), Path::to_path_buf);
    pathdiff::diff_paths(absolute(model), folder).unwrap_or_else(|| absolute(model))
}

/// The envelope as CSV: per station its bounds and the cases that set them.
pub fn envelope_csv(envelope: &[EnvelopeStation]) -> anyhow::Result<String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "eta",
        "y_m",
        "fz_min_n",
        "fz_max_n",
        "mx_min_nm",
        "mx_max_nm",
        "my_min_nm",
        "my_max_nm",
        "fz_min_case",
        "fz_max_case",
        "mx_min_case",
        "mx_max_case",
        "my_min_case",
        "my_max_case",
    ])?;
    for s in envelope {
        let bounds = [&s.fz[0], &s.fz[1], &s.mx[0], &s.mx[1], &s.my[0], &s.my[1]];
        let mut record = vec![format!("{:.6e}", s.eta), format!("{:.6e}", s.y)];
        record.extend(bounds.iter().map(|b| format!("{:.6e}", b.value)));
        record.extend(bounds.iter().map(|b| b.case.clone()));
        writer.write_record(&record)?;
    }
    Ok(String::from_utf8(writer.into_inner()?)?)
}

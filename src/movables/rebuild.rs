//! Rebuilding a movable case from a result file: `downwash trim --region ... --json` records
//! its case ([`MovableCase`]: the model, the flight point, the manoeuvre, the region and its
//! nets), and `downwash discretise` rebuilds the trim set-up and the movable from it. Every
//! error names the result file and its key.

use super::{Movable, MovableCase, MovableError, SplineSurface, SurfacePanels, lifting_surface};
use crate::model::{Aircraft, InputError};
use crate::trim::{Manoeuvre, TrimSetup};
use std::path::{Path, PathBuf};

/// The model a result records: relative to the result file's folder, else as written (relative
/// to the working directory, or absolute).
fn recorded_model(result: &Path, recorded: &Path) -> Result<PathBuf, InputError> {
    let beside = result
        .parent()
        .map_or_else(|| recorded.to_path_buf(), |dir| dir.join(recorded));
    if beside.is_file() {
        return Ok(beside);
    }
    if recorded.is_file() {
        return Ok(recorded.to_path_buf());
    }
    Err(InputError::new(
        result.display().to_string(),
        "movable.model",
        recorded.display(),
        format!(
            "no such model file, neither beside the result ({}) nor from the working directory",
            beside.display()
        ),
    ))
}

/// Reads the `movable` record of a `trim --region --json` result.
pub fn read_case(path: &Path) -> Result<MovableCase, InputError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read: {e}")))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| InputError::file(path, format!("not JSON: {e}")))?;
    serde_json::from_value(value.get("movable").cloned().unwrap_or_default()).map_err(|e| {
        InputError::new(
            &file,
            "movable",
            "",
            format!("not a result of `downwash trim --region ... --json`: {e}"),
        )
    })
}

/// Rebuilds the recorded case: the trim set-up, its flight point and manoeuvre, and the movable.
pub fn rebuild(
    path: &Path,
    case: &MovableCase,
) -> Result<(TrimSetup, usize, Manoeuvre, Movable), InputError> {
    let file = path.display().to_string();
    let model = recorded_model(path, &case.model)?;
    let aircraft = Aircraft::from_file(&model)?;
    let model_file = model.display().to_string();
    let setup = TrimSetup::new(&aircraft, &model_file, case.full, case.rigid)?;
    let manoeuvre = Manoeuvre::parse(&case.manoeuvre, case.roll_rate_deg_s.map(f64::to_radians))
        .ok_or_else(|| {
            InputError::new(
                &file,
                "movable.manoeuvre",
                &case.manoeuvre,
                "unknown manoeuvre",
            )
        })?;
    if case.flight_point == 0 || case.flight_point > aircraft.flight_points.len() {
        return Err(InputError::new(
            &file,
            "movable.flight_point",
            case.flight_point,
            format!(
                "{model_file} has {} flight points, counted from 1",
                aircraft.flight_points.len()
            ),
        ));
    }
    let (surface, _) = lifting_surface(
        &aircraft,
        Some(&case.lifting_surface),
        &file,
        "movable.lifting_surface",
    )?;
    let panels = SurfacePanels::new(setup.lattice(), surface);
    let region_error =
        |e: MovableError| InputError::new(&file, "movable.region", case.region, e.to_string());
    let spline = SplineSurface::new(case.region, case.spec.unwrap_or_default(), panels.span_m)
        .map_err(region_error)?;
    let movable = Movable::new(spline, panels, case.nets.clone()).map_err(|e| match e {
        MovableError::NetSize {
            part,
            values,
            control_points,
        } => InputError::new(
            &file,
            format!("movable.nets.{part}"),
            format!("{values} values"),
            format!(
                "the region on {model_file} has {control_points} control points (has the model changed since the trim?)"
            ),
        ),
        other => region_error(other),
    })?;
    Ok((setup, case.flight_point, manoeuvre, movable))
}

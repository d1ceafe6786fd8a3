//! Continuous movables (paper §2.2-2.3, Eqs. 8-12; DESIGN.md §4, B-spline downwash): movable
//! regions, clamped knot vectors and the Cox-de Boor basis, the sparse basis matrix on the
//! panels, flap / aileron / flaperon surfaces, hinge moments, and the step back from a
//! continuous solution to K rigid movables. It sits above the trim (a movable hands the trim a
//! fixed downwash and reads hinge moments off the trimmed state) and knows nothing about
//! optimisation solvers.

pub mod basis;
pub mod discrete;
pub mod discretise;
pub mod hinge;
pub mod knots;
pub mod movable;
pub mod nets;
pub mod rebuild;
pub mod region;
pub mod surfaces;

pub use basis::{BasisMatrix, SurfacePanels};
pub use knots::KnotVector;
pub use movable::{Movable, MovableCase};
pub use region::{Region, SplineSurface, SurfaceSpec};
pub use surfaces::{ControlNets, MovableDownwash, MovableKind, within_limits};

use crate::model::{Aircraft, InputError};

/// Which lifting surface carries a region: the one `requested`, else the structure's, else
/// "wing"; an unknown name is an error on `key` of `file`.
pub fn lifting_surface(
    aircraft: &Aircraft,
    requested: Option<&str>,
    file: &str,
    key: &str,
) -> Result<(usize, String), InputError> {
    let name = requested
        .map(str::to_string)
        .or_else(|| aircraft.structure.as_ref().map(|s| s.surface.clone()))
        .unwrap_or_else(|| "wing".to_string());
    let index = aircraft
        .surfaces
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| InputError::new(file, key, &name, "no surface has this name"))?;
    Ok((index, name))
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MovableError {
    #[error("'{0}' is not of the form key=value")]
    RegionSyntax(String),
    #[error("unknown region key '{0}'; expected y1, y2, c_mov, dy_cp")]
    RegionKey(String),
    #[error("region key {key} = '{value}' is not a number")]
    RegionValue { key: &'static str, value: String },
    #[error("region key {0} is given twice")]
    RegionRepeated(&'static str),
    #[error("more than {max} {direction} control points")]
    TooManyControlPoints { direction: &'static str, max: usize },
    #[error("the region needs {0}")]
    RegionMissing(&'static str),
    #[error("region {key} = {value}: {reason}")]
    Region {
        key: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("the {direction} degree {degree} is outside 1..=7")]
    Degree {
        direction: &'static str,
        degree: usize,
    },
    #[error("{n} {direction} control points are fewer than the {direction} degree + 1 = {}", .degree + 1)]
    TooFewControlPoints {
        direction: &'static str,
        n: usize,
        degree: usize,
    },
    #[error("the region y1 = {}, y2 = {}, c_mov = {} covers no panel", .0.y1, .0.y2, .0.c_mov)]
    EmptyRegion(Region),
    #[error("the {part} net has {values} values for {control_points} control points")]
    NetSize {
        part: &'static str,
        values: usize,
        control_points: usize,
    },
}

//! Optimisation (paper §3-5; DESIGN.md §4, Optimisation): the affine model of a movable region
//! at a flight point ([`affine`]), the HQ and MLA problems as linear programs ([`problem`],
//! with the epigraph of `|M_strip|`, the budgets of Eq. 16 and `M_beta,max` defined there),
//! their solution by a warm-started simplex ([`simplex`]) or clarabel with status, checks,
//! infeasibility diagnosis and binding constraints ([`lp`]), exact Pareto fronts and weighted-sum / epsilon points ([`pareto`]),
//! the spec of a study ([`spec`]), the study itself ([`study`]) and problem export
//! ([`export`]).
//!
//! Where the paper's SLSQP returns a local optimum of a non-smooth problem, these LPs have a
//! global optimum, which either engine returns with its duals.

pub mod affine;
pub mod export;
pub mod gla;
pub mod gla_causal;
pub mod gla_flutter;
pub mod gla_study;
pub mod lp;
pub mod operator;
pub mod outcome;
pub mod pareto;
pub mod problem;
pub mod rows;
pub mod screen;
pub mod simplex;
pub mod spec;
pub mod study;

pub use affine::AffineModel;
pub use lp::{Family, Lp, LpSolver, Sense, Solution, Status};

use crate::model::InputError;
use crate::movables::MovableError;
use crate::trim::TrimError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimiseError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Movable(#[from] MovableError),
    #[error("flight point {0}: {1}")]
    FlightPoint(usize, TrimError),
    #[error(transparent)]
    GustLoads(#[from] crate::gust::envelope::GustLoadsError),
    #[error("flight point {0}: {1}")]
    GustResponse(usize, crate::gust::ResponseError),
    #[error("flight point {0}: {1}")]
    Gust(usize, crate::gust::cs25::GustError),
    #[error("clarabel: {0}")]
    Solver(String),
    #[error("flight point {0}: {1}")]
    Sensor(usize, String),
    #[error("the optimiser works on the half model with images, not the full model")]
    FullModel,
    #[error("the optimiser needs a [structure]: MLA limits section loads")]
    NoStructure,
    #[error("the flight point has no antisymmetric set-up (roll)")]
    NoRoll,
    #[error("backend: {0}")]
    Backend(#[from] crate::backend::BackendError),
    #[error(
        "an influence product of {rows} x {columns} where the region needs {expected_rows} x {expected_columns}"
    )]
    InfluenceShape {
        rows: usize,
        columns: usize,
        expected_rows: usize,
        expected_columns: usize,
    },
}

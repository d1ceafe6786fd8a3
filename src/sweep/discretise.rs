//! The Pareto layouts as rigid movables (issue 10, item 2): each front row's continuous MLA
//! net stepped back to K = 1..=k_max rigid flaps ([`crate::movables::discretise`]: the optimal
//! K-segment fit of its spanwise downwash, converted to hinge-line deflections), and every one
//! re-trimmed in the pull-up by the full flexible trim (`trim_with`, the path of
//! `downwash trim`), not by the affine model the optimiser used. K = 0 stands for the
//! continuous movable itself, so its row checks the optimiser's numbers on an independent
//! path, and the others show what a designer loses by building K flaps instead.
//!
//! Decisions where the issue is silent: the discretised movables are reported, not
//! re-optimised or re-checked against the MLA constraints (budgets, loads); the root bending
//! moment's reduction is against the clean aircraft trimmed in the same pull-up; a front row
//! whose region covers fewer strips than K stops at its strip count.

use super::execute::{Row, SweepAircraft};
use super::spec::LoadedSweep;
use crate::movables::discretise::{Discretisation, discretise};
use crate::movables::{ControlNets, Movable, SplineSurface, SurfacePanels, SurfaceSpec};
use crate::optimise::OptimiseError;
use crate::trim::{Manoeuvre, trim_with};
use rayon::prelude::*;
use serde::Serialize;

/// One front row as K rigid movables (K = 0: the continuous movable).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiscreteRow {
    pub flight_point: usize,
    pub stage: &'static str,
    pub region_index: usize,
    pub y1: f64,
    pub y2: f64,
    pub c_mov: f64,
    pub dy_cp: f64,
    pub w_hinge: f64,
    pub w_rbm: f64,
    pub k: usize,
    pub alpha_deg: f64,
    /// Against the clean aircraft in the same pull-up.
    pub rbm_reduction_pct: f64,
    /// `M_beta,MLA` of the pull-up [N m].
    pub hinge_mla_nm: f64,
    /// The fit's weighted squared downwash error (0 for the continuous movable).
    pub fit_squared_error: f64,
    /// `eta0-eta1@deg` per rigid flap, `;`-separated (spanwise fractions, hinge deflection).
    pub flaps: String,
}

/// The discretisations of `front` (exact or refined rows with nets), in its order.
pub fn discretise_front(
    sweep: &LoadedSweep,
    front: &[&Row],
    k_max: usize,
) -> Result<Vec<DiscreteRow>, OptimiseError> {
    let SweepAircraft {
        setup,
        surface,
        points,
        ..
    } = SweepAircraft::load(sweep)?;
    let panels = SurfacePanels::new(setup.lattice(), surface);
    let clean: Vec<Option<f64>> = points
        .par_iter()
        .map(|point| {
            trim_with(&setup, point, Manoeuvre::PullUp, None)
                .ok()
                .and_then(|t| t.section_loads.first().map(|l| l.mx.abs()))
        })
        .collect();
    let per_row: Vec<Vec<DiscreteRow>> = front
        .par_iter()
        .map(|row| -> Result<Vec<DiscreteRow>, OptimiseError> {
            let (Some(net), Some(rbm_clean)) = (&row.net, clean[row.flight_point - 1]) else {
                return Ok(Vec::new());
            };
            let spline = SplineSurface::new(row.region, SurfaceSpec::default(), panels.span_m)?;
            let nets = ControlNets {
                flap: Some(net.clone()),
                aileron: None,
            };
            let movable = Movable::new(spline, panels.clone(), nets)?;
            let k = k_max.min(movable.n_strips());
            let point = &points[row.flight_point - 1];
            let result = discretise(
                &setup,
                point,
                Manoeuvre::PullUp,
                &movable,
                k,
                sweep.spec.hinge_load,
            )
            .map_err(|e| OptimiseError::FlightPoint(row.flight_point, e))?;
            Ok(rows_of(row, &result, rbm_clean))
        })
        .collect::<Result<_, _>>()?;
    Ok(per_row.into_iter().flatten().collect())
}

fn rows_of(row: &Row, result: &Discretisation, rbm_clean: f64) -> Vec<DiscreteRow> {
    let line = |k: usize, trim: &crate::movables::discretise::MovableTrim, error: f64, flaps| {
        DiscreteRow {
            flight_point: row.flight_point,
            stage: row.stage.name(),
            region_index: row.region_index,
            y1: row.region.y1,
            y2: row.region.y2,
            c_mov: row.region.c_mov,
            dy_cp: row.region.dy_cp,
            w_hinge: row.weights[0],
            w_rbm: row.weights[1],
            k,
            alpha_deg: trim.alpha_deg,
            rbm_reduction_pct: 100.0 * (1.0 - trim.root_bending_moment_nm.abs() / rbm_clean),
            hinge_mla_nm: trim.hinge_moment_total,
            fit_squared_error: error,
            flaps,
        }
    };
    let mut out = vec![line(0, &result.continuous, 0.0, String::new())];
    for d in &result.discrete {
        let flaps = d
            .movables
            .flap
            .iter()
            .flatten()
            .map(|m| format!("{:.4}-{:.4}@{:.3}", m.eta[0], m.eta[1], m.deflection_deg))
            .collect::<Vec<_>>()
            .join(";");
        out.push(line(d.k, &d.trim, d.fit_squared_error, flaps));
    }
    out
}

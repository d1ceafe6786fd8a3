//! The screen of one batch of regions at a flight point: the backend's bases and influence
//! products, each region's affine model, the HQ screen (pooled, one weighting), the MLA budgets
//! of Eq. 16 from the screened roll, and the MLA screen of every weighting; one row per region
//! and weighting.

use super::{Context, MlaParts, Row};
use crate::backend::screen::{HQ_ITERATIONS, ITERATIONS, ScreenProblem, Screened};
use crate::backend::{Backend, DenseF32, ScreenedBy};
use crate::movables::{Region, SplineSurface, SurfaceSpec};
use crate::optimise::operator::SurfaceOperator;
use crate::optimise::problem::{self, Chordwise, HINGE_UNIT_NM};
use crate::optimise::{AffineModel, OptimiseError, screen};
use crate::trim::FlightPointSetup;
use rayon::prelude::*;

/// A screened point with a worse relative violation is not counted feasible.
const FEASIBLE_VIOLATION: f64 = 1e-3;

/// A region's screening inputs at one flight point.
struct Screening {
    model: AffineModel,
    hinge_roll_nm: f64,
    data_parts: MlaParts,
}

/// Control-point values from screening variables (one per spanwise station when rigid).
fn expand(x: &[f32], group: usize, n: usize) -> Vec<f64> {
    (0..n).map(|c| f64::from(x[c / group])).collect()
}

impl Context<'_> {
    /// One batch of regions screened at `point`, one row per region and weighting.
    pub(super) fn screen_batch(
        &self,
        backend: &dyn Backend,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        h: &[DenseF32; 2],
        batch: &[(usize, Region)],
        screened_by: &mut ScreenedBy,
    ) -> Result<Vec<Row>, OptimiseError> {
        let list: Vec<Region> = batch.iter().map(|(_, r)| *r).collect();
        let bases = backend.bases(&self.panels, &list, SurfaceSpec::default())?;
        let sym = backend.influence(&h[0], &bases)?;
        let anti = backend.influence(&h[1], &bases)?;
        let models: Vec<Option<AffineModel>> = (0..batch.len())
            .into_par_iter()
            .map(|k| {
                let spline =
                    SplineSurface::new(list[k], SurfaceSpec::default(), self.panels.span_m).ok()?;
                AffineModel::from_influence(
                    &self.setup,
                    point,
                    operator,
                    spline,
                    self.panels.clone(),
                    [&sym[k], &anti[k]],
                )
                .ok()
                .map(|m| m.with_hinge_load(self.sweep.spec.hinge_load))
            })
            .collect();
        let screenings = self.screen_roll(backend, models, screened_by)?;
        self.screen_mla(backend, point, batch, &screenings, screened_by)
    }

    /// The HQ screen of each model and the MLA inputs from its roll nets.
    fn screen_roll(
        &self,
        backend: &dyn Backend,
        models: Vec<Option<AffineModel>>,
        screened_by: &mut ScreenedBy,
    ) -> Result<Vec<Option<Screening>>, OptimiseError> {
        let roll_rate = self.sweep.spec.hq.roll_rate_deg_s.to_radians();
        let chordwise = self.sweep.chordwise;
        let problems: Vec<Option<ScreenProblem>> = models
            .par_iter()
            .map(|m| {
                m.as_ref()
                    .and_then(|m| screen::hq(m, &self.limits, roll_rate, chordwise))
            })
            .collect();
        let present: Vec<ScreenProblem> = problems.iter().flatten().cloned().collect();
        let mut screened = backend
            .screen(&present, &[[1.0, 0.0]], HQ_ITERATIONS)?
            .into_iter();
        screened_by.add(backend, &present);
        let results: Vec<Option<Screened>> = problems
            .iter()
            .map(|p| {
                p.as_ref()
                    .and_then(|_| screened.next().and_then(|mut r| r.pop()))
            })
            .collect();
        Ok(models
            .into_par_iter()
            .zip(results)
            .map(|(model, result)| {
                let (model, result) = (model?, result?);
                if result.violation > FEASIBLE_VIOLATION {
                    return None;
                }
                let n = model.n_ctrl();
                let group = match chordwise {
                    Chordwise::Free => 1,
                    Chordwise::Rigid => model.spline.n_ctrl_u(),
                };
                let half = result.x.len() / 2;
                let flap = expand(&result.x[..half], group, n);
                let aileron = expand(&result.x[half..], group, n);
                let hinge_roll_nm = result.objective * HINGE_UNIT_NM;
                let data_parts = self.mla_parts(&model, &flap, &aileron)?;
                Some(Screening {
                    model,
                    hinge_roll_nm,
                    data_parts,
                })
            })
            .collect())
    }

    /// The MLA screen of every weighting, one row each.
    fn screen_mla(
        &self,
        backend: &dyn Backend,
        point: &FlightPointSetup,
        batch: &[(usize, Region)],
        screenings: &[Option<Screening>],
        screened_by: &mut ScreenedBy,
    ) -> Result<Vec<Row>, OptimiseError> {
        let problems: Vec<Option<ScreenProblem>> = screenings
            .par_iter()
            .map(|s| {
                let s = s.as_ref()?;
                screen::mla(&s.model, &self.data(&s.data_parts, s.hinge_roll_nm))
            })
            .collect();
        let weights: Vec<[f32; 2]> = self
            .weights
            .iter()
            .map(|w| [w[0] as f32, w[1] as f32])
            .collect();
        let present: Vec<ScreenProblem> = problems.iter().flatten().cloned().collect();
        let mut screened = backend.screen(&present, &weights, ITERATIONS)?.into_iter();
        screened_by.add(backend, &present);
        let results: Vec<Option<Vec<Screened>>> = problems
            .iter()
            .map(|p| p.as_ref().and_then(|_| screened.next()))
            .collect();
        let rows: Vec<Vec<Row>> = (0..batch.len())
            .into_par_iter()
            .map(|k| {
                self.weights
                    .iter()
                    .enumerate()
                    .map(|(w_i, &w)| {
                        let mut row = self.blank(point, batch[k], w);
                        let (Some(s), Some(r)) = (&screenings[k], &results[k]) else {
                            row.status = match &screenings[k] {
                                None => "no roll at the screen".into(),
                                Some(_) => "no MLA trim".into(),
                            };
                            return row;
                        };
                        let screened = &r[w_i];
                        let net = expand(&screened.x, self.group(&s.model), s.model.n_ctrl());
                        row.n_ctrl_u = s.model.spline.n_ctrl_u();
                        row.objective = Some(screened.score);
                        row.feasible = screened.violation <= FEASIBLE_VIOLATION;
                        row.status = format!("screened (violation {:.1e})", screened.violation);
                        row.hinge_roll_nm = Some(s.hinge_roll_nm);
                        let rbm_clean = s.data_parts.rbm_clean_nm;
                        if let Some((ratio, hinge)) =
                            achieved(&s.model, self.n_z(), &net, rbm_clean)
                        {
                            row.rbm_reduction_pct = Some(100.0 * (1.0 - ratio));
                            row.hinge_mla_nm = Some(hinge);
                            row.hinge_all_nm = Some(s.hinge_roll_nm + hinge);
                        }
                        row
                    })
                    .collect()
            })
            .collect();
        Ok(rows.into_iter().flatten().collect())
    }
}

/// The MLA state a control net reaches on a model: `(|RBM| / |RBM_clean|, M_beta,MLA)`, with
/// the trim solved for it.
fn achieved(model: &AffineModel, n_z: f64, net: &[f64], rbm_clean_nm: f64) -> Option<(f64, f64)> {
    let (alpha, eta) = problem::trim_symmetric(model, n_z, net)?;
    let out = model.evaluate_symmetric(n_z, alpha, eta, net);
    let hinge = (0..model.strips.len())
        .map(|j| out[model.strip_row(j)].abs())
        .sum();
    Some((out[model.rbm_row()].abs() / rbm_clean_nm, hinge))
}

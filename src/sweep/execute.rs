//! The sweep executor: for every selected flight point, the surface operator once; then, in
//! batches of regions on the backend, the bases, the influence products, each region's
//! affine model, the HQ screen (15 deg/s roll at least hinge moment), the MLA budgets of
//! Eq. 16 from the screened roll, and the MLA screen of every weighting; then the best
//! `top_k` screened regions of every weighting solved exactly (HQ in two stages, then MLA,
//! clarabel on the f64 model, as `downwash optimise` solves them); then the best exact layout
//! of every weighting refined ([`super::refine`]: SQP over `(y1, y2, c_mov)` with
//! envelope-theorem gradients from the MLA program's duals).
//!
//! A row is one (region, weighting, flight point) at the last stage it reached: `exact` for
//! the solved ones, `screen` for the rest; and one `refined` row per flight point and
//! weighting, whose region is where the SQP ended and whose `region_index` is the region it
//! started from. Rows come in a fixed order (flight point; region, weighting; then the refined
//! rows by weighting), so a run is the same whatever the thread count.
//!
//! **One hinge scale for every region.** The hinge term of Eq. 13 is divided by one scale per
//! flight point, the same for every candidate: the paper region's `M_beta,max` there
//! ([`Region::PAPER`], its HQ roll solved exactly), or the spec's `hinge_scale_nm`. The paper
//! scales its one region by that region's own `M_beta,max` (§4.2, what `downwash optimise`
//! does by default); across a trade study that would divide a big region's hinge moment by a
//! big number, so the same N m would score lower on a bigger movable and the largest region
//! would win by construction.

use super::SweepError;
use super::candidates::Shard;
use super::refine::{self, Constraints, Objective};
use super::spec::LoadedSweep;
use super::store::Journal;
use crate::backend::screen::{HQ_ITERATIONS, ITERATIONS, ScreenProblem, Screened};
use crate::backend::{Backend, DenseF32, ScreenedBy};
use crate::model::{Aircraft, MovableLimits};
use crate::movables::{Region, SplineSurface, SurfacePanels, SurfaceSpec, lifting_surface};
use crate::optimise::lp::{Lp, LpSolver, Solution};
use crate::optimise::operator::SurfaceOperator;
use crate::optimise::outcome::{HqState, hq_state, mla_state};
use crate::optimise::problem::{
    self, Chordwise, HINGE_UNIT_NM, Limits, MlaData, MlaIndex, Weights,
};
use crate::optimise::study::{flight_point_setups, solve_hq, study_setup};
use crate::optimise::{AffineModel, OptimiseError, screen};
use crate::trim::{EnvelopeStation, FlightPointSetup, TrimSetup, limit_loads_at};
use rayon::prelude::*;
use std::time::Instant;

/// Regions per backend batch (and per screen batch of the journal).
pub const BATCH: usize = 256;
/// Regions per exact batch of the journal.
pub const EXACT_BATCH: usize = 8;
/// A screened point with a worse relative violation is not counted feasible.
const FEASIBLE_VIOLATION: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    Screen,
    Exact,
    Refined,
}

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::Screen => "screen",
            Stage::Exact => "exact",
            Stage::Refined => "refined",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        [Stage::Screen, Stage::Exact, Stage::Refined]
            .into_iter()
            .find(|s| s.name() == name)
    }
}

/// One (region, weighting, flight point).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Index of the region among all candidates of the spec (not only this shard's).
    pub region_index: usize,
    pub region: Region,
    pub weights: [f64; 2],
    /// Counted from 1.
    pub flight_point: usize,
    pub q_pa: f64,
    /// The MLA objective (Eqs. 13-14, with the roll's hinge moment), or the screen's score.
    pub objective: Option<f64>,
    pub rbm_reduction_pct: Option<f64>,
    pub hinge_roll_nm: Option<f64>,
    pub hinge_mla_nm: Option<f64>,
    pub hinge_all_nm: Option<f64>,
    pub feasible: bool,
    pub status: String,
    pub stage: Stage,
    /// Exact rows: the MLA net (every control point) and the chordwise count.
    pub net: Option<Vec<f64>>,
    pub n_ctrl_u: usize,
    /// Index of the weighting in the spec's `mla.weights`.
    pub weighting: usize,
}

/// Wall times of the stages [s].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    pub setup_s: f64,
    pub screen_s: f64,
    pub exact_s: f64,
    pub refine_s: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    pub rows: Vec<Row>,
    pub times: StageTimes,
    /// Candidates (region x weighting x flight point) screened, and of those screened in this
    /// run (not taken from the journal).
    pub screened: usize,
    pub screened_now: usize,
    pub solved: usize,
    /// Layouts refined (one per flight point and weighting with a feasible exact row).
    pub refined: usize,
    pub backend: String,
    /// The screening problems of this run by the device that screened them.
    pub screened_by: ScreenedBy,
}

/// What every flight point shares.
struct Context<'a> {
    sweep: &'a LoadedSweep,
    setup: TrimSetup,
    envelope: Vec<EnvelopeStation>,
    panels: SurfacePanels,
    surface: usize,
    limits: Limits,
    weights: Vec<[f64; 2]>,
    /// The candidates' least and greatest `y1`, `y2` and `c_mov`: where a refinement may go.
    bounds: [[f64; 2]; refine::N],
    /// The hinge-moment scale of Eq. 13 at each flight point (by index, counted from 0): one
    /// for every region ([`hinge_scale_nm`]).
    hinge_scales: Vec<Option<f64>>,
}

/// What a sweep's aircraft gives every stage: the trim set-up, the movable limits, the lifting
/// surface that carries the regions and every flight point's set-up.
pub struct SweepAircraft {
    pub setup: TrimSetup,
    pub movable: MovableLimits,
    pub surface: usize,
    pub points: Vec<FlightPointSetup>,
}

impl SweepAircraft {
    pub fn load(sweep: &LoadedSweep) -> Result<Self, OptimiseError> {
        let aircraft = Aircraft::from_file(&sweep.aircraft_path)?;
        let file = sweep.aircraft_path.display().to_string();
        let (setup, movable) = study_setup(&aircraft, &file)?;
        let (surface, _) = lifting_surface(
            &aircraft,
            sweep.spec.lifting_surface.as_deref(),
            &sweep.source(),
            "lifting_surface",
        )?;
        let points = flight_point_setups(&setup, aircraft.flight_points.len())?;
        Ok(Self {
            setup,
            movable,
            surface,
            points,
        })
    }
}

fn context(sweep: &LoadedSweep) -> Result<(Context<'_>, Vec<FlightPointSetup>), OptimiseError> {
    let SweepAircraft {
        setup,
        movable,
        surface,
        points,
    } = SweepAircraft::load(sweep)?;
    let envelope = limit_loads_at(&setup, &points).map_err(|e| OptimiseError::FlightPoint(0, e))?;
    let limits = Limits {
        alpha_rad: sweep.spec.limits.alpha_deg.to_radians(),
        elevator_rad: sweep.spec.limits.elevator_deg.to_radians(),
        movable,
    };
    let mut context = Context {
        panels: SurfacePanels::new(setup.lattice(), surface),
        sweep,
        setup,
        envelope,
        surface,
        limits,
        weights: sweep.spec.mla.weights.clone(),
        bounds: parameter_bounds(&sweep.candidates.regions),
        hinge_scales: Vec::new(),
    };
    // Only the selected flight points are swept, so only they need a scale.
    context.hinge_scales = points
        .par_iter()
        .map(|point| match sweep.spec.hinge_scale_nm {
            _ if !sweep.flight_points.contains(&point.index) => Ok(None),
            Some(scale) => Ok(Some(scale)),
            None => context.paper_hinge_max_nm(point).map(Some),
        })
        .collect::<Result<_, OptimiseError>>()?;
    Ok((context, points))
}

/// What a sweep reports as it goes (the CLI draws progress bars from it).
pub trait Progress {
    /// A stage of `total` units begins: `screen fp 8` (regions) or `exact fp 8` (regions).
    fn start(&self, stage: &str, total: usize);
    /// `done` more units of the current stage are finished.
    fn advance(&self, done: usize);
    fn finish(&self);
}

/// No progress reports.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: &str, _: usize) {}
    fn advance(&self, _: usize) {}
    fn finish(&self) {}
}

/// Runs the sweep (this shard's candidates) on `backend`, recording every finished batch in
/// `journal` and taking the batches it already holds from it.
pub fn run(
    sweep: &LoadedSweep,
    backend: &dyn Backend,
    shard: Shard,
    journal: &mut dyn Journal,
) -> Result<SweepResult, SweepError> {
    run_with_progress(sweep, backend, shard, journal, &Silent)
}

/// [`run`], reporting to `progress`.
pub fn run_with_progress(
    sweep: &LoadedSweep,
    backend: &dyn Backend,
    shard: Shard,
    journal: &mut dyn Journal,
    progress: &dyn Progress,
) -> Result<SweepResult, SweepError> {
    let start = Instant::now();
    let (context, points) = context(sweep)?;
    let regions: Vec<(usize, Region)> = sweep
        .candidates
        .regions
        .iter()
        .copied()
        .enumerate()
        .filter(|(k, _)| shard.takes(*k))
        .collect();
    let mut times = StageTimes {
        setup_s: start.elapsed().as_secs_f64(),
        ..StageTimes::default()
    };
    let mut rows = Vec::new();
    let (mut screened, mut screened_now, mut solved, mut refined) = (0, 0, 0, 0);
    let mut screened_by = ScreenedBy::default();
    for &i in &sweep.flight_points {
        let clock = Instant::now();
        let point = &points[i];
        let operator = SurfaceOperator::new(&context.setup, point, context.surface);
        // The backend's f32 copies of the operator, made once for all batches.
        let h = [
            DenseF32::from_f64(&operator.symmetric),
            DenseF32::from_f64(&operator.antisymmetric),
        ];
        let mut point_rows = Vec::with_capacity(regions.len() * context.weights.len());
        progress.start(&format!("screen fp {}", i + 1), regions.len());
        for (b, batch) in regions.chunks(BATCH).enumerate() {
            let batch_rows = match journal.done(i + 1, Stage::Screen, b)? {
                Some(done) => done,
                None => {
                    let fresh = context.screen_batch(
                        backend,
                        point,
                        &operator,
                        &h,
                        batch,
                        &mut screened_by,
                    )?;
                    journal.record(i + 1, Stage::Screen, b, &fresh)?;
                    screened_now += fresh.len();
                    fresh
                }
            };
            point_rows.extend(batch_rows);
            progress.advance(batch.len());
        }
        progress.finish();
        screened += point_rows.len();
        times.screen_s += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        solved += context.solve_best(
            point,
            &operator,
            &regions,
            &mut point_rows,
            journal,
            progress,
        )?;
        times.exact_s += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let refined_rows = context.refine_best(point, &operator, &point_rows, journal, progress)?;
        refined += refined_rows.len();
        times.refine_s += clock.elapsed().as_secs_f64();
        rows.extend(point_rows);
        rows.extend(refined_rows);
    }
    Ok(SweepResult {
        rows,
        times,
        screened,
        screened_now,
        solved,
        refined,
        backend: backend.name(),
        screened_by,
    })
}

/// A region's screening inputs at one flight point.
struct Screening {
    model: AffineModel,
    hinge_roll_nm: f64,
    data_parts: MlaParts,
}

/// What `MlaData` borrows, owned.
struct MlaParts {
    budgets: Vec<[f64; 2]>,
    rbm_clean_nm: f64,
    hinge_max_nm: f64,
}

/// Control-point values from screening variables (one per spanwise station when rigid).
fn expand(x: &[f32], group: usize, n: usize) -> Vec<f64> {
    (0..n).map(|c| f64::from(x[c / group])).collect()
}

impl Context<'_> {
    fn n_z(&self) -> f64 {
        self.sweep.spec.mla.load_factor
    }

    fn data<'a>(&'a self, parts: &'a MlaParts, hinge_roll_nm: f64) -> MlaData<'a> {
        MlaData {
            limits: self.limits,
            load_factor: self.n_z(),
            budgets: &parts.budgets,
            envelope: &self.envelope,
            rbm_clean_nm: parts.rbm_clean_nm,
            hinge_roll_nm,
            hinge_max_nm: parts.hinge_max_nm,
            chordwise: self.sweep.chordwise,
        }
    }

    /// `|RBM_clean|`, the budgets of a model with roll nets `flap`, `aileron`, and the flight
    /// point's hinge scale.
    fn mla_parts(&self, model: &AffineModel, flap: &[f64], aileron: &[f64]) -> Option<MlaParts> {
        let budgets = problem::budgets(&self.limits.movable, flap, aileron);
        let zero = vec![0.0; model.n_ctrl()];
        let (a, e) = problem::trim_symmetric(model, self.n_z(), &zero)?;
        let rbm_clean_nm = model.evaluate_symmetric(self.n_z(), a, e, &zero)[model.rbm_row()].abs();
        Some(MlaParts {
            budgets,
            rbm_clean_nm,
            hinge_max_nm: self.hinge_scales[model.flight_point - 1]?,
        })
    }

    /// `M_beta,max` of the paper's region ([`Region::PAPER`]) at `point`: its HQ roll solved
    /// exactly, then `M_beta,roll` plus the reach over the budgets it leaves, as `downwash
    /// optimise` scales that region. Where the paper region has no HQ optimum (a flight point
    /// where no roll within the limits exists), the reach over the whole C_defl box stands in.
    fn paper_hinge_max_nm(&self, point: &FlightPointSetup) -> Result<f64, OptimiseError> {
        let spline = SplineSurface::new(Region::PAPER, SurfaceSpec::default(), self.panels.span_m)?;
        let model = AffineModel::new(&self.setup, point, spline, self.panels.clone())?
            .with_hinge_load(self.sweep.spec.hinge_load);
        let roll_rate = self.sweep.spec.hq.roll_rate_deg_s.to_radians();
        let (hq, index, _) = solve_hq(
            &model,
            &self.limits,
            roll_rate,
            self.sweep.chordwise,
            &self.envelope,
            |_, _, _| {},
        )?;
        let zero = vec![0.0; model.n_ctrl()];
        let (roll_nm, flap, aileron) = if hq.is_optimal() {
            let roll = hq_state(&model, &index, &hq.x);
            (roll.hinge_nm, roll.flap, roll.aileron)
        } else {
            (0.0, zero.clone(), zero)
        };
        let budgets = problem::budgets(&self.limits.movable, &flap, &aileron);
        let reach = problem::hinge_reach_nm(&model, self.n_z(), &budgets).ok_or(
            OptimiseError::FlightPoint(point.index + 1, crate::trim::TrimError::Untrimmable),
        )?;
        Ok(roll_nm + reach)
    }

    /// One batch of regions screened at `point`, one row per region and weighting.
    fn screen_batch(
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

impl Context<'_> {
    fn group(&self, model: &AffineModel) -> usize {
        match self.sweep.chordwise {
            Chordwise::Free => 1,
            Chordwise::Rigid => model.spline.n_ctrl_u(),
        }
    }

    fn blank(
        &self,
        point: &FlightPointSetup,
        (index, region): (usize, Region),
        w: [f64; 2],
    ) -> Row {
        Row {
            region_index: index,
            region,
            weights: w,
            flight_point: point.index + 1,
            q_pa: point.flight.q_pa,
            objective: None,
            rbm_reduction_pct: None,
            hinge_roll_nm: None,
            hinge_mla_nm: None,
            hinge_all_nm: None,
            feasible: false,
            status: String::new(),
            stage: Stage::Screen,
            net: None,
            n_ctrl_u: 0,
            weighting: self.weights.iter().position(|x| *x == w).unwrap_or(0),
        }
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

    /// Solves exactly the `top_k` best screened regions of every weighting; returns how many
    /// rows became exact.
    fn solve_best(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        regions: &[(usize, Region)],
        rows: &mut [Row],
        journal: &mut dyn Journal,
        progress: &dyn Progress,
    ) -> Result<usize, SweepError> {
        let n_w = self.weights.len();
        let top_k = self.sweep.top_k();
        let mut chosen = vec![vec![false; n_w]; regions.len()];
        for w_i in 0..n_w {
            let mut ranked: Vec<(f64, usize)> = (0..regions.len())
                .filter_map(|k| {
                    let row = &rows[k * n_w + w_i];
                    (row.feasible).then_some((row.objective?, k))
                })
                .collect();
            ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, k) in ranked.iter().take(top_k) {
                chosen[k][w_i] = true;
            }
        }
        let picked: Vec<usize> = (0..regions.len())
            .filter(|&k| chosen[k].contains(&true))
            .collect();
        let mut count = 0;
        progress.start(&format!("exact fp {}", point.index + 1), picked.len());
        let fp = point.index + 1;
        for (b, chunk) in picked.chunks(EXACT_BATCH).enumerate() {
            let exact_rows = match journal.done(fp, Stage::Exact, b)? {
                Some(done) => done,
                None => {
                    let solved: Vec<Vec<Option<Row>>> = chunk
                        .par_iter()
                        .map(|&k| self.exact(point, operator, regions[k], &chosen[k]))
                        .collect::<Result<_, _>>()?;
                    let fresh: Vec<Row> = solved.into_iter().flatten().flatten().collect();
                    journal.record(fp, Stage::Exact, b, &fresh)?;
                    fresh
                }
            };
            for row in exact_rows {
                let Some(k) = chunk
                    .iter()
                    .copied()
                    .find(|&k| regions[k].0 == row.region_index)
                else {
                    return Err(super::store::StoreError::Refused(format!(
                        "the journal's exact batch {b} of flight point {fp} holds region {}, which this run did not choose: the store is not this run's",
                        row.region_index
                    ))
                    .into());
                };
                let at = k * n_w + row.weighting;
                rows[at] = row;
                count += 1;
            }
            progress.advance(chunk.len());
        }
        progress.finish();
        Ok(count)
    }

    /// The exact programs of `region` at `point`: its model, its exact roll (HQ in two
    /// stages), the MLA inputs from that roll and the MLA program (weights unset); or the
    /// status of a region that has no MLA program (no HQ optimum, no MLA trim).
    fn programs(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        region: Region,
    ) -> Result<Result<Programs, String>, OptimiseError> {
        let spline = SplineSurface::new(region, SurfaceSpec::default(), self.panels.span_m)?;
        let model =
            AffineModel::from_operator(&self.setup, point, operator, spline, self.panels.clone())?
                .with_hinge_load(self.sweep.spec.hinge_load);
        let roll_rate = self.sweep.spec.hq.roll_rate_deg_s.to_radians();
        let chordwise = self.sweep.chordwise;
        let (hq, hq_index, _) = solve_hq(
            &model,
            &self.limits,
            roll_rate,
            chordwise,
            &self.envelope,
            |_, _, _| {},
        )?;
        if !hq.is_optimal() {
            return Ok(Err(format!("HQ {}", hq.status)));
        }
        let roll = hq_state(&model, &hq_index, &hq.x);
        let Some(parts) = self.mla_parts(&model, &roll.flap, &roll.aileron) else {
            return Ok(Err("no MLA trim".into()));
        };
        let unit = Weights {
            hinge: 1.0,
            rbm: 1.0,
        };
        let (lp, index) = problem::mla(&model, &self.data(&parts, roll.hinge_nm), unit, None);
        Ok(Ok(Programs {
            model,
            roll,
            parts,
            lp,
            index,
        }))
    }

    /// The MLA objective of weighting `w` on `programs`' variables, and the constant that
    /// makes its optimal value the row's objective (`w_hinge M_beta,roll / M_beta,max`).
    fn objective(&self, programs: &Programs, w: [f64; 2]) -> (Vec<f64>, f64) {
        let data = self.data(&programs.parts, programs.roll.hinge_nm);
        let weights = Weights {
            hinge: w[0],
            rbm: w[1],
        };
        let c = problem::mla_objective(&programs.lp, &programs.index, &data, weights);
        (
            c,
            w[0] * programs.roll.hinge_nm / programs.parts.hinge_max_nm,
        )
    }

    /// A region's row of weighting `w` from its MLA solution.
    fn exact_row(&self, blank: Row, programs: &Programs, solution: &Solution) -> Row {
        let mut row = Row {
            status: solution.status.to_string(),
            ..blank
        };
        if !solution.is_optimal() {
            return row;
        }
        let w = row.weights;
        let (roll, parts) = (&programs.roll, &programs.parts);
        let n_z = self.n_z();
        let s = mla_state(
            &programs.model,
            n_z,
            &programs.index,
            &solution.x,
            parts.rbm_clean_nm,
        );
        row.objective =
            Some(w[0] * (roll.hinge_nm + s.hinge_nm) / parts.hinge_max_nm + w[1] * s.rbm_ratio);
        row.rbm_reduction_pct = Some(100.0 * (1.0 - s.rbm_ratio));
        row.hinge_roll_nm = Some(roll.hinge_nm);
        row.hinge_mla_nm = Some(s.hinge_nm);
        row.hinge_all_nm = Some(roll.hinge_nm + s.hinge_nm);
        row.feasible = true;
        row.status = "optimal".into();
        row.net = Some(s.net);
        row
    }

    /// The exact HQ and MLA solutions of one region for the weightings in `which`.
    fn exact(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        (index, region): (usize, Region),
        which: &[bool],
    ) -> Result<Vec<Option<Row>>, OptimiseError> {
        let blank = |w: [f64; 2]| Row {
            stage: Stage::Exact,
            n_ctrl_u: SurfaceSpec::default().n_ctrl_u,
            ..self.blank(point, (index, region), w)
        };
        let programs = match self.programs(point, operator, region)? {
            Ok(programs) => programs,
            Err(status) => {
                return Ok(self
                    .weights
                    .iter()
                    .zip(which)
                    .map(|(w, &on)| {
                        on.then(|| Row {
                            status: status.clone(),
                            ..blank(*w)
                        })
                    })
                    .collect());
            }
        };
        let mut solver = LpSolver::new(programs.lp.clone()).map_err(OptimiseError::Solver)?;
        let mut out = Vec::with_capacity(self.weights.len());
        for (&w, &on) in self.weights.iter().zip(which) {
            if !on {
                out.push(None);
                continue;
            }
            let (objective, _) = self.objective(&programs, w);
            solver
                .set_objective(&objective)
                .map_err(OptimiseError::Solver)?;
            let solution = solver.solve();
            out.push(Some(self.exact_row(blank(w), &programs, &solution)));
        }
        Ok(out)
    }
}

/// The exact programs of a region at a flight point ([`Context::programs`]).
struct Programs {
    model: AffineModel,
    roll: HqState,
    parts: MlaParts,
    lp: Lp,
    index: MlaIndex,
}

/// The least and greatest `y1`, `y2` and `c_mov` of `regions`.
fn parameter_bounds(regions: &[Region]) -> [[f64; 2]; refine::N] {
    let mut bounds = [[f64::INFINITY, f64::NEG_INFINITY]; refine::N];
    for r in regions {
        for (b, v) in bounds.iter_mut().zip([r.y1, r.y2, r.c_mov]) {
            *b = [b[0].min(v), b[1].max(v)];
        }
    }
    bounds
}

/// The step of the differences of the data map, in fractions of span and chord: far
/// below a panel strip's width, far above the solver's tolerance.
const DATA_STEP: f64 = 1e-5;

/// The exact value of one layout's MLA program as a function of `(y1, y2, c_mov)`.
struct Layout<'a> {
    context: &'a Context<'a>,
    point: &'a FlightPointSetup,
    operator: &'a SurfaceOperator,
    start: &'a Row,
    /// The last point evaluated, its programs and its MLA solution.
    last: Option<([f64; refine::N], Programs, Solution)>,
    /// The best row so far.
    best: Option<Row>,
}

impl Layout<'_> {
    fn region(&self, theta: &[f64; refine::N]) -> Region {
        Region {
            y1: theta[0],
            y2: theta[1],
            c_mov: theta[2],
            dy_cp: self.start.region.dy_cp,
        }
    }

    /// The programs at `theta` with the weighting's objective set, if there are any.
    fn programs(&self, theta: &[f64; refine::N]) -> Option<(Programs, f64)> {
        let mut programs = self
            .context
            .programs(self.point, self.operator, self.region(theta))
            .ok()?
            .ok()?;
        let (objective, constant) = self.context.objective(&programs, self.start.weights);
        programs.lp.objective = objective;
        Some((programs, constant))
    }
}

impl Objective for Layout<'_> {
    fn value(&mut self, theta: &[f64; refine::N]) -> Option<f64> {
        self.last = None;
        let (programs, _) = self.programs(theta)?;
        let mut solver = LpSolver::new(programs.lp.clone()).ok()?;
        let solution = solver.solve();
        let blank = Row {
            stage: Stage::Refined,
            n_ctrl_u: programs.model.spline.n_ctrl_u(),
            ..self.context.blank(
                self.point,
                (self.start.region_index, self.region(theta)),
                self.start.weights,
            )
        };
        let row = self.context.exact_row(blank, &programs, &solution);
        let value = row.objective?;
        if self
            .best
            .as_ref()
            .is_none_or(|b| b.objective.is_some_and(|v| value < v))
        {
            self.best = Some(row);
        }
        self.last = Some((*theta, programs, solution));
        Some(value)
    }

    fn gradient(&mut self, theta: &[f64; refine::N]) -> Option<[f64; refine::N]> {
        if self.last.as_ref().is_none_or(|(t, _, _)| t != theta) {
            self.value(theta)?;
        }
        let (_, base, solution) = self.last.as_ref()?;
        let (x, y) = (&solution.x, &solution.duals);
        let (_, constant) = self.context.objective(base, self.start.weights);
        let value = base.lp.lagrangian(x, y) + constant;
        refine::envelope_gradient(theta, DATA_STEP, value, |t| {
            let (moved, constant) = self.programs(t)?;
            base.lp
                .same_shape(&moved.lp)
                .then(|| moved.lp.lagrangian(x, y) + constant)
        })
    }
}

impl Context<'_> {
    /// Where the refinement of `start` may go: the candidates' ranges, and the spans at which
    /// the region keeps its number of spanwise control points at its `dy_cp`.
    fn constraints(&self, start: &Region) -> Constraints {
        let span_m = self.panels.span_m;
        let spacing = start.dy_cp / span_m;
        let count = ((start.y2 - start.y1) / spacing).round();
        // `n_ctrl_v = max(3, count + 1)`: the band of spans with the same `count`.
        let margin = 1e-9;
        let span = if count <= 2.0 {
            [1e-3, 2.5 * spacing - margin]
        } else {
            [
                (count - 0.5) * spacing + margin,
                (count + 0.5) * spacing - margin,
            ]
        };
        Constraints {
            lower: self.bounds.map(|b| b[0]),
            upper: self.bounds.map(|b| b[1]),
            span,
        }
    }

    /// The refinement of `start` (an exact row): the best layout the SQP found, never worse.
    fn refine(&self, point: &FlightPointSetup, operator: &SurfaceOperator, start: &Row) -> Row {
        let mut layout = Layout {
            context: self,
            point,
            operator,
            start,
            last: None,
            best: None,
        };
        let theta = [start.region.y1, start.region.y2, start.region.c_mov];
        let constraints = self.constraints(&start.region);
        let outcome = layout.value(&theta).map(|value| {
            refine::minimise(
                &mut layout,
                theta,
                value,
                &constraints,
                self.sweep.spec.refinement.max_iter,
            )
        });
        let moved = outcome.is_some_and(|o| o.steps > 0);
        let mut row = match layout.best.take() {
            Some(best) if moved && best.objective <= start.objective => best,
            _ => Row {
                stage: Stage::Refined,
                ..start.clone()
            },
        };
        row.status = match outcome {
            Some(o) => format!(
                "optimal (refined from region {}: {} steps, {} trials)",
                start.region_index, o.steps, o.trials
            ),
            None => format!(
                "optimal (not refined: no value at region {})",
                start.region_index
            ),
        };
        row
    }

    /// Refines the best exact layout of every weighting at `point` (journal batch: the
    /// weighting's index); returns the refined rows in weighting order.
    fn refine_best(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        rows: &[Row],
        journal: &mut dyn Journal,
        progress: &dyn Progress,
    ) -> Result<Vec<Row>, SweepError> {
        if !self.sweep.spec.refinement.sqp {
            return Ok(Vec::new());
        }
        let fp = point.index + 1;
        let starts: Vec<(usize, &Row)> = (0..self.weights.len())
            .filter_map(|w_i| best_exact(rows, fp, w_i).map(|r| (w_i, r)))
            .collect();
        progress.start(&format!("refine fp {fp}"), starts.len());
        let mut out = Vec::with_capacity(starts.len());
        let mut todo = Vec::new();
        for &(w_i, start) in &starts {
            match journal.done(fp, Stage::Refined, w_i)? {
                Some(done) => {
                    if done.iter().any(|r| r.region_index != start.region_index) {
                        return Err(super::store::StoreError::Refused(format!(
                            "the journal's refinement of weighting {} at flight point {fp} started from another region than this run's best: the store is not this run's",
                            w_i + 1
                        ))
                        .into());
                    }
                    out.extend(done);
                    progress.advance(1);
                }
                None => todo.push((w_i, start)),
            }
        }
        // All at once, so that work stealing balances refinements of very different lengths.
        let fresh: Vec<(usize, Row)> = todo
            .par_iter()
            .map(|&(w_i, start)| (w_i, self.refine(point, operator, start)))
            .collect();
        for (w_i, row) in fresh {
            journal.record(fp, Stage::Refined, w_i, std::slice::from_ref(&row))?;
            out.push(row);
            progress.advance(1);
        }
        progress.finish();
        out.sort_by_key(|r| r.weighting);
        Ok(out)
    }
}

/// One flight point's exact layouts, for library use and tests: the exact value of a layout
/// for a weighting and its gradient in `(y1, y2, c_mov)` from the duals, as the refinement
/// sees them.
pub struct LayoutProbe<'a> {
    context: Context<'a>,
    point: FlightPointSetup,
    operator: SurfaceOperator,
}

impl<'a> LayoutProbe<'a> {
    /// The probe of flight point `flight_point` (from 1) of `sweep`'s aircraft.
    pub fn new(sweep: &'a LoadedSweep, flight_point: usize) -> Result<Self, SweepError> {
        let (context, mut points) = context(sweep)?;
        if !(1..=points.len()).contains(&flight_point) {
            return Err(OptimiseError::Solver(format!(
                "flight point {flight_point} of {}",
                points.len()
            ))
            .into());
        }
        let point = points.swap_remove(flight_point - 1);
        let operator = SurfaceOperator::new(&context.setup, &point, context.surface);
        Ok(Self {
            context,
            point,
            operator,
        })
    }

    fn layout<'b>(&'b self, start: &'b Row) -> Layout<'b> {
        Layout {
            context: &self.context,
            point: &self.point,
            operator: &self.operator,
            start,
            last: None,
            best: None,
        }
    }

    fn start(&self, region: Region, weights: [f64; 2]) -> Row {
        self.context.blank(&self.point, (0, region), weights)
    }

    /// The exact objective of `region` for `weights` (the row objective), if it has one.
    pub fn value(&self, region: Region, weights: [f64; 2]) -> Option<f64> {
        let start = self.start(region, weights);
        self.layout(&start)
            .value(&[region.y1, region.y2, region.c_mov])
    }

    /// The envelope-theorem gradient of [`Self::value`] in `(y1, y2, c_mov)`.
    pub fn gradient(&self, region: Region, weights: [f64; 2]) -> Option<[f64; refine::N]> {
        let start = self.start(region, weights);
        self.layout(&start)
            .gradient(&[region.y1, region.y2, region.c_mov])
    }
}

/// The best feasible exact row of weighting `w_i` at flight point `fp` (lowest objective, then
/// lowest region index).
pub fn best_exact(rows: &[Row], fp: usize, w_i: usize) -> Option<&Row> {
    rows.iter()
        .filter(|r| r.flight_point == fp && r.weighting == w_i)
        .filter(|r| r.stage == Stage::Exact && r.feasible && r.objective.is_some())
        .min_by(|a, b| {
            let value = |r: &Row| r.objective.unwrap_or(f64::INFINITY);
            value(a)
                .total_cmp(&value(b))
                .then(a.region_index.cmp(&b.region_index))
        })
}

/// The rows no other feasible exact or refined row of the same flight point beats in both RBM reduction
/// (higher) and total hinge moment (lower); in row order.
pub fn pareto(rows: &[Row]) -> Vec<&Row> {
    let candidates: Vec<&Row> = rows
        .iter()
        .filter(|r| r.stage != Stage::Screen && r.feasible)
        .filter(|r| r.rbm_reduction_pct.is_some() && r.hinge_all_nm.is_some())
        .collect();
    let key = |r: &Row| {
        (
            r.rbm_reduction_pct.unwrap_or(0.0),
            r.hinge_all_nm.unwrap_or(0.0),
        )
    };
    candidates
        .iter()
        .copied()
        .filter(|r| {
            let (gain, cost) = key(r);
            !candidates.iter().any(|o| {
                let (g, c) = key(o);
                o.flight_point == r.flight_point && g >= gain && c <= cost && (g > gain || c < cost)
            })
        })
        .collect()
}

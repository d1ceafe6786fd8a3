//! The sweep executor: for every selected flight point, the surface operator once; then, in
//! batches of regions on the backend, the bases, the influence products, each region's
//! affine model, the HQ screen (15 deg/s roll at least hinge moment), the MLA budgets of
//! Eq. 16 from the screened roll, and the MLA screen of every weighting; then the best
//! `top_k` screened regions of every weighting solved exactly (HQ in two stages, then MLA,
//! clarabel on the f64 model, as `downwash optimise` solves them); then the best exact layout
//! of every weighting refined ([`super::refine`]: SQP over `(y1, y2, c_mov)` on the slopes of
//! the layouts' polished optima along their active sets, [`layout`]). A shard refines
//! nothing: `downwash merge` refines the best layouts over all shards once
//! ([`refine_starts`]).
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
//!
//! **Gust load alleviation.** With a `[gla]` table, each region of the exact stage also gets
//! GLA's three answers over the gusts of the table
//! ([`crate::optimise::gla_study::GlaFlightPoint::study`], the one path `downwash gla` takes):
//! each gust's preview ceiling, the tuned law and, with `[gla] sensors`, the best causal
//! controller, within the budgets its exact HQ roll leaves, on the same hinge scale. The screen does not see GLA: a gust program
//! is an LP over every sample of a 32 s window, too costly per candidate, so the screen ranks
//! by the 2.5 g problem and the exact stage's regions carry the gust columns ([`GustRow`]).
//! The gust response's tables are factored once per flight point, when its first exact batch
//! needs them. Refined layouts carry none (each would need its own gust programs).

//!
//! One file per stage: [`screen`] (the backend's batches, the HQ and MLA screens), [`exact`]
//! (the best screened regions solved exactly), [`refine`] (the SQP over the best exact layouts,
//! on [`layout`]'s values and slopes) and [`report`] (the best rows and the Pareto rows of a
//! finished sweep); this module holds what they share and the driver that runs them in turn.

mod exact;
mod layout;
mod refine;
mod report;
mod roll;
mod screen;

pub use super::row::{GustRow, Row, Stage};
pub use exact::exact_order;
pub use layout::{ActiveSets, DATA_STEP, LayoutOutputs, LayoutProbe, Outputs, Sensitivity, Slope};
pub use report::{best_exact, pareto, pareto_gust};
pub use roll::roll_states;

use super::SweepError;
use super::candidates::Shard;
use super::refine as sqp;
use super::spec::LoadedSweep;
use super::store::Journal;
use crate::backend::{Backend, DenseF32, ScreenedBy};
use crate::model::MovableLimits;
use crate::movables::{Region, SplineSurface, SurfacePanels, SurfaceSpec, lifting_surface};
use crate::optimise::lp::Engine;
use crate::optimise::operator::SurfaceOperator;
use crate::optimise::outcome::hq_state;
use crate::optimise::problem::{self, Chordwise, Limits, MlaData};
use crate::optimise::study::{flight_point_setups, solve_hq, study_setup};

/// The exact engine of every program the sweep solves: clarabel, whose optimum is a function
/// of the program alone. A sweep's files must not depend on the order its programs are solved
/// in (a resumed, sharded or merged run solves them in another), and the warm-started
/// simplex's vertex on a degenerate program, and the last digits of any optimum, depend on the
/// basis it started from; the refinement's slopes and the OpenMDAO Jacobian also rest on
/// `Lp::polish` of clarabel's optimum (measured: with the simplex, `tests/sweep.rs`' merged
/// journal differed from the whole run's, and `tests/sweep_refine.rs` found the active sets
/// switching within its finite-difference step).
pub const SWEEP_ENGINE: Engine = Engine::InteriorPoint;
use crate::optimise::{AffineModel, OptimiseError};
use crate::trim::{EnvelopeStation, FlightPointSetup, TrimSetup};
use rayon::prelude::*;
use std::time::Instant;

/// Regions per backend batch (and per screen batch of the journal).
pub const BATCH: usize = 256;
/// Regions per exact batch of the journal.
pub const EXACT_BATCH: usize = 8;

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
    bounds: [[f64; 2]; sqp::N],
    /// The hinge-moment scale of Eq. 13 at each flight point (by index, counted from 0): one
    /// for every region ([`hinge_scale_nm`]).
    hinge_scales: Vec<Option<f64>>,
    /// Where the programs' data have kinks in the region's parameters (the panels' edges).
    kinks: layout::DataKinks,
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
        let aircraft = &sweep.aircraft;
        let file = sweep.aircraft_path.display().to_string();
        let (setup, movable) = study_setup(aircraft, &file)?;
        let (surface, _) = lifting_surface(
            aircraft,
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
    let envelope = sweep.spec.envelope.at(&setup, &points)?;
    let limits = Limits {
        alpha_rad: sweep.spec.limits.alpha_deg.to_radians(),
        elevator_rad: sweep.spec.limits.elevator_deg.to_radians(),
        movable,
    };
    let panels = SurfacePanels::new(setup.lattice(), surface);
    let mut context = Context {
        kinks: layout::DataKinks::new(&panels),
        panels,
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
    /// Whether the run should stop before its next batch (a Ctrl-C in the Python package):
    /// it then returns [`SweepError::Interrupted`], its finished batches kept in the journal.
    fn stop_requested(&self) -> bool {
        false
    }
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
    journal: &mut (dyn Journal + Send),
) -> Result<SweepResult, SweepError> {
    run_with_progress(sweep, backend, shard, journal, &Silent)
}

/// [`run`], reporting to `progress`.
pub fn run_with_progress(
    sweep: &LoadedSweep,
    backend: &dyn Backend,
    shard: Shard,
    journal: &mut (dyn Journal + Send),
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
            if progress.stop_requested() {
                return Err(SweepError::Interrupted);
            }
            let batch_rows = match journal.done(i + 1, Stage::Screen, b)? {
                Some(done) => {
                    check_screen_batch(&done, batch, context.weights.len(), i + 1, b)?;
                    done
                }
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
        // A shard refines nothing: the best layouts are known only over all shards, and
        // `downwash merge` refines them once.
        let starts = if shard == Shard::WHOLE {
            context.refinement_starts(&point_rows, i + 1)
        } else {
            Vec::new()
        };
        let refined_rows = context.refine_best(point, &operator, &starts, journal, progress)?;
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

/// What `MlaData` borrows, owned.
struct MlaParts {
    budgets: Vec<[f64; 2]>,
    rbm_clean_nm: f64,
    hinge_max_nm: f64,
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
            SWEEP_ENGINE,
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
            gust: None,
            refine_stop: None,
        }
    }
}

/// Refuses a screen batch from the journal that does not hold this run's rows of `batch`:
/// every region of the batch with every weighting, in order.
fn check_screen_batch(
    rows: &[Row],
    batch: &[(usize, Region)],
    weightings: usize,
    fp: usize,
    b: usize,
) -> Result<(), SweepError> {
    let expected = batch
        .iter()
        .flat_map(|&(k, _)| (0..weightings).map(move |w| (k, w)));
    let matches = rows.len() == batch.len() * weightings
        && rows
            .iter()
            .zip(expected)
            .all(|(r, (k, w))| r.region_index == k && r.weighting == w && r.flight_point == fp);
    if matches {
        Ok(())
    } else {
        Err(super::store::StoreError::Refused(format!(
            "the journal's screen batch {b} of flight point {fp} does not hold this run's regions: the store is not this run's"
        ))
        .into())
    }
}

/// The refinements of the best exact layouts: each flight point's `starts` (the best exact
/// row of each of its weightings, their weighting indices) refined, recorded in `journal` as
/// they end, and returned; for `downwash merge`, which knows the best layouts only once
/// every shard is in.
pub fn refine_starts(
    sweep: &LoadedSweep,
    starts: &[(usize, Vec<(usize, Row)>)],
    journal: &mut (dyn Journal + Send),
    progress: &dyn Progress,
) -> Result<Vec<Row>, SweepError> {
    let (context, points) = context(sweep)?;
    let mut out = Vec::new();
    for (fp, at_point) in starts {
        if at_point.is_empty() || !sweep.spec.refinement.sqp {
            continue;
        }
        let Some(point) = fp.checked_sub(1).and_then(|i| points.get(i)) else {
            return Err(
                OptimiseError::Solver(format!("flight point {fp} of {}", points.len())).into(),
            );
        };
        let operator = SurfaceOperator::new(&context.setup, point, context.surface);
        let starts: Vec<(usize, &Row)> = at_point.iter().map(|(w, r)| (*w, r)).collect();
        out.extend(context.refine_best(point, &operator, &starts, journal, progress)?);
    }
    Ok(out)
}

/// The least and greatest `y1`, `y2` and `c_mov` of `regions`.
fn parameter_bounds(regions: &[Region]) -> [[f64; 2]; sqp::N] {
    let mut bounds = [[f64::INFINITY, f64::NEG_INFINITY]; sqp::N];
    for r in regions {
        for (b, v) in bounds.iter_mut().zip([r.y1, r.y2, r.c_mov]) {
            *b = [b[0].min(v), b[1].max(v)];
        }
    }
    bounds
}

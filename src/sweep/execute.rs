//! The sweep executor: for every selected flight point, the surface operator once; then, in
//! batches of regions on the backend, the bases, the influence products, each region's
//! affine model, the HQ screen (15 deg/s roll at least hinge moment), the MLA budgets of
//! Eq. 16 from the screened roll, and the MLA screen of every weighting; then the best
//! `top_k` screened regions of every weighting solved exactly (HQ in two stages, then MLA,
//! clarabel on the f64 model, as `downwash optimise` solves them).
//!
//! A row is one (region, weighting, flight point) at the last stage it reached: `exact` for
//! the solved ones, `screen` for the rest. Rows come in a fixed order (flight point, region,
//! weighting), so a run is the same whatever the thread count.

use super::SweepError;
use super::candidates::Shard;
use super::spec::LoadedSweep;
use super::store::Journal;
use crate::backend::screen::{HQ_ITERATIONS, ITERATIONS, ScreenProblem, Screened};
use crate::backend::{Backend, DenseF32};
use crate::model::Aircraft;
use crate::movables::{Region, SplineSurface, SurfacePanels, SurfaceSpec, lifting_surface};
use crate::optimise::lp::LpSolver;
use crate::optimise::operator::SurfaceOperator;
use crate::optimise::outcome::{hq_state, mla_state};
use crate::optimise::problem::{self, Chordwise, HINGE_UNIT_NM, Limits, MlaData, Weights};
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
}

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::Screen => "screen",
            Stage::Exact => "exact",
        }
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
    pub backend: String,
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
}

fn context(sweep: &LoadedSweep) -> Result<(Context<'_>, Vec<FlightPointSetup>), OptimiseError> {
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
    let envelope = limit_loads_at(&setup, &points).map_err(|e| OptimiseError::FlightPoint(0, e))?;
    let limits = Limits {
        alpha_rad: sweep.spec.limits.alpha_deg.to_radians(),
        elevator_rad: sweep.spec.limits.elevator_deg.to_radians(),
        movable,
    };
    let context = Context {
        panels: SurfacePanels::new(setup.lattice(), surface),
        sweep,
        setup,
        envelope,
        surface,
        limits,
        weights: sweep.spec.mla.weights.clone(),
    };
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
    let (mut screened, mut screened_now, mut solved) = (0, 0, 0);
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
                    let fresh = context.screen_batch(backend, point, &operator, &h, batch)?;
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
        rows.extend(point_rows);
    }
    Ok(SweepResult {
        rows,
        times,
        screened,
        screened_now,
        solved,
        backend: backend.name(),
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

    /// `|RBM_clean|` and the MLA parts of a model with roll nets `flap`, `aileron`.
    fn mla_parts(
        &self,
        model: &AffineModel,
        flap: &[f64],
        aileron: &[f64],
        roll_nm: f64,
    ) -> Option<MlaParts> {
        let budgets = problem::budgets(&self.limits.movable, flap, aileron);
        let zero = vec![0.0; model.n_ctrl()];
        let (a, e) = problem::trim_symmetric(model, self.n_z(), &zero)?;
        let rbm_clean_nm = model.evaluate_symmetric(self.n_z(), a, e, &zero)[model.rbm_row()].abs();
        let hinge_max_nm = roll_nm + problem::hinge_reach_nm(model, self.n_z(), &budgets)?;
        Some(MlaParts {
            budgets,
            rbm_clean_nm,
            hinge_max_nm,
        })
    }

    /// One batch of regions screened at `point`, one row per region and weighting.
    fn screen_batch(
        &self,
        backend: &dyn Backend,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        h: &[DenseF32; 2],
        batch: &[(usize, Region)],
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
            })
            .collect();
        let screenings = self.screen_roll(backend, models)?;
        self.screen_mla(backend, point, batch, &screenings)
    }

    /// The HQ screen of each model and the MLA inputs from its roll nets.
    fn screen_roll(
        &self,
        backend: &dyn Backend,
        models: Vec<Option<AffineModel>>,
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
                let data_parts = self.mla_parts(&model, &flap, &aileron, hinge_roll_nm)?;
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

    /// The exact HQ and MLA solutions of one region for the weightings in `which`.
    fn exact(
        &self,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        (index, region): (usize, Region),
        which: &[bool],
    ) -> Result<Vec<Option<Row>>, OptimiseError> {
        let spline = SplineSurface::new(region, SurfaceSpec::default(), self.panels.span_m)?;
        let model =
            AffineModel::from_operator(&self.setup, point, operator, spline, self.panels.clone())?;
        let roll_rate = self.sweep.spec.hq.roll_rate_deg_s.to_radians();
        let chordwise = self.sweep.chordwise;
        let (hq, hq_index) = solve_hq(&model, &self.limits, roll_rate, chordwise, |_, _, _| {})?;
        let blank = |w: [f64; 2], status: String| Row {
            stage: Stage::Exact,
            status,
            n_ctrl_u: model.spline.n_ctrl_u(),
            ..self.blank(point, (index, region), w)
        };
        let failed = |status: String| {
            Ok(self
                .weights
                .iter()
                .zip(which)
                .map(|(w, &on)| on.then(|| blank(*w, status.clone())))
                .collect())
        };
        if !hq.is_optimal() {
            return failed(format!("HQ {}", hq.status));
        }
        let roll = hq_state(&model, &hq_index, &hq.x);
        let Some(parts) = self.mla_parts(&model, &roll.flap, &roll.aileron, roll.hinge_nm) else {
            return failed("no MLA trim".into());
        };
        let data = self.data(&parts, roll.hinge_nm);
        let (lp, mla_index) = problem::mla(
            &model,
            &data,
            Weights {
                hinge: 1.0,
                rbm: 1.0,
            },
            None,
        );
        let mut solver = LpSolver::new(lp).map_err(OptimiseError::Solver)?;
        let mut out = Vec::with_capacity(self.weights.len());
        for (&w, &on) in self.weights.iter().zip(which) {
            if !on {
                out.push(None);
                continue;
            }
            let weights = Weights {
                hinge: w[0],
                rbm: w[1],
            };
            let objective = problem::mla_objective(solver.lp(), &mla_index, &data, weights);
            solver
                .set_objective(&objective)
                .map_err(OptimiseError::Solver)?;
            let solution = solver.solve();
            let mut row = blank(w, solution.status.to_string());
            if solution.is_optimal() {
                let s = mla_state(
                    &model,
                    data.load_factor,
                    &mla_index,
                    &solution.x,
                    parts.rbm_clean_nm,
                );
                row.objective = Some(
                    w[0] * (roll.hinge_nm + s.hinge_nm) / parts.hinge_max_nm + w[1] * s.rbm_ratio,
                );
                row.rbm_reduction_pct = Some(100.0 * (1.0 - s.rbm_ratio));
                row.hinge_roll_nm = Some(roll.hinge_nm);
                row.hinge_mla_nm = Some(s.hinge_nm);
                row.hinge_all_nm = Some(roll.hinge_nm + s.hinge_nm);
                row.feasible = true;
                row.status = "optimal".into();
                row.net = Some(s.net);
            }
            out.push(Some(row));
        }
        Ok(out)
    }
}

/// The rows no other feasible exact row of the same flight point beats in both RBM reduction
/// (higher) and total hinge moment (lower); in row order.
pub fn pareto(rows: &[Row]) -> Vec<&Row> {
    let candidates: Vec<&Row> = rows
        .iter()
        .filter(|r| r.stage == Stage::Exact && r.feasible)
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

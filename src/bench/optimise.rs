//! `bench optimise` and `bench gla`: an optimise spec's study (HQ + MLA at its flight points)
//! by each exact engine in turn, then one MLA LP and one HQ LP solved cold and the exact front
//! warm at its highest-q flight point with an MLA optimum; and one GLA bound at flight point 8
//! (the 50 m up gust) with its study's stages, by each engine.

use super::time_median;
use crate::optimise::lp::{Engine, set_default_engine};
use crate::optimise::pareto::{Method, ParetoSolver};
use crate::optimise::spec::{self as optimise_spec, FlightPoints, LoadedSpec};
use crate::optimise::study::{self, StudyResult};
use crate::optimise::{Lp, LpSolver, OptimiseError, problem};
use std::path::Path;
use std::time::Instant;

/// The two exact engines `bench optimise` and `bench gla` compare, each run in turn.
pub const ENGINES: [Engine; 2] = [Engine::Simplex, Engine::InteriorPoint];

/// The runs of the study per engine: at most this many, at least one.
pub fn study_repeats(repeats: usize) -> usize {
    repeats.clamp(1, 5)
}

/// The study of `loaded` by each of [`ENGINES`], the run of median total time of
/// [`study_repeats`] each. The process's engine is `Auto` again afterwards.
pub fn time_studies(loaded: &LoadedSpec, repeats: usize) -> anyhow::Result<Vec<StudyResult>> {
    let mut results = Vec::new();
    for engine in ENGINES {
        set_default_engine(engine);
        let mut runs = Vec::new();
        for _ in 0..study_repeats(repeats) {
            runs.push(study::run(loaded, None)?);
        }
        runs.sort_by(|a, b| a.total_s.total_cmp(&b.total_s));
        results.push(runs.swap_remove(runs.len() / 2));
    }
    set_default_engine(Engine::Auto);
    Ok(results)
}

/// One LP's row: its name with its size, the engine, the median time of its cold solves [s],
/// the last solve's pivots or iterations and its engine's word.
#[derive(Debug, Clone)]
pub struct LpTiming {
    pub name: String,
    pub engine: Engine,
    pub time_s: f64,
    pub iterations: u32,
    pub status: String,
}

/// The exact front by one engine: its vertices, its time [s], its LPs and their pivots.
#[derive(Debug, Clone)]
pub struct FrontTiming {
    pub engine: Engine,
    pub vertices: usize,
    pub time_s: f64,
    pub solves: usize,
    pub pivots: u64,
}

/// `bench optimise`'s LP rows at one flight point (from 1), engine by engine.
#[derive(Debug, Clone)]
pub struct LpTimings {
    pub flight_point: usize,
    pub lps: Vec<LpTiming>,
    pub fronts: Vec<FrontTiming>,
}

/// Median time of `solves` cold solves of one LP by `engine` (a fresh solver each: the simplex
/// then starts from clarabel's optimum, crossed over) [s], with the last solve's pivots or
/// iterations and its engine's word.
fn lp_median(lp: &Lp, engine: Engine, solves: usize) -> anyhow::Result<(f64, u32, String)> {
    let mut iterations = 0;
    let mut status = String::new();
    let mut failed = None;
    let time = time_median(solves, || match LpSolver::with_engine(lp.clone(), engine) {
        Ok(mut solver) => {
            let solution = solver.solve();
            iterations = solution.iterations;
            status = solution.solver_status.clone();
            solution.is_optimal()
        }
        Err(e) => {
            failed = Some(e);
            false
        }
    });
    if let Some(e) = failed {
        anyhow::bail!(e);
    }
    Ok((time, iterations, status))
}

/// One MLA LP (`5 repeats` cold solves), one HQ LP (`repeats`) and the exact front at the
/// highest-q flight point of `result` with an MLA optimum, by each engine; `None` when no
/// flight point has one. The process's engine is `Auto` again afterwards.
pub fn time_lps(
    loaded: &LoadedSpec,
    result: &StudyResult,
    repeats: usize,
) -> anyhow::Result<Option<LpTimings>> {
    let Some(point) = result
        .points
        .iter()
        .filter(|p| p.mla.first().is_some_and(|m| m.state.is_some()))
        .max_by(|a, b| a.model.q_pa.total_cmp(&b.model.q_pa))
    else {
        return Ok(None);
    };
    let hq = point
        .hq
        .state
        .as_ref()
        .expect("an MLA optimum has an HQ optimum");
    let budgets = point.budgets.clone().unwrap_or_default();
    let data = problem::MlaData {
        limits: result.limits,
        load_factor: loaded.spec.mla.load_factor,
        budgets: &budgets,
        envelope: &result.envelope,
        rbm_clean_nm: point.rbm_clean_nm,
        hinge_roll_nm: hq.hinge_nm,
        hinge_max_nm: point.hinge_max_nm.unwrap_or(1.0),
        chordwise: loaded.chordwise(),
    };
    let weights = problem::Weights {
        hinge: 1.0,
        rbm: 1.0,
    };
    let (mla_lp, _) = problem::mla(&point.model, &data, weights, None);
    let roll = loaded.spec.hq.roll_rate_deg_s.to_radians();
    let (hq_lp, _) = problem::hq(
        &point.model,
        &result.limits,
        roll,
        loaded.chordwise(),
        &result.envelope,
    );
    let mut lps = Vec::new();
    for engine in ENGINES {
        for (name, lp, solves) in [
            (
                format!(
                    "MLA LP, {} x {} (goal <= 2 ms)",
                    mla_lp.variables.len(),
                    mla_lp.rows.len()
                ),
                &mla_lp,
                5 * repeats,
            ),
            (
                format!("HQ LP, {} x {}", hq_lp.variables.len(), hq_lp.rows.len()),
                &hq_lp,
                repeats,
            ),
        ] {
            let (time_s, iterations, status) = lp_median(lp, engine, solves)?;
            lps.push(LpTiming {
                name,
                engine,
                time_s,
                iterations,
                status,
            });
        }
    }
    let mut fronts = Vec::new();
    for engine in ENGINES {
        set_default_engine(engine);
        let start = Instant::now();
        let pivots = std::cell::Cell::new(0u64);
        let mut pareto =
            ParetoSolver::new(&point.model, data.clone()).map_err(anyhow::Error::msg)?;
        pareto.on_solve = Some(Box::new(|_, _, solution| {
            pivots.set(pivots.get() + u64::from(solution.iterations));
        }));
        let front = pareto
            .exact_front()
            .map_err(|e| anyhow::anyhow!("{}: {}", e.what, e.status))?;
        let time_s = start.elapsed().as_secs_f64();
        let vertices = front.iter().filter(|p| p.method == Method::Exact).count();
        let solves = pareto.solves();
        drop(pareto);
        fronts.push(FrontTiming {
            engine,
            vertices,
            time_s,
            solves,
            pivots: pivots.get(),
        });
    }
    set_default_engine(Engine::Auto);
    Ok(Some(LpTimings {
        flight_point: point.flight_point,
        lps,
        fronts,
    }))
}

/// `bench gla`'s spec: `spec`, or `sweeps/paper_gla.toml` where it has no `[gla]`, at flight
/// point 8 with the 50 m up gust alone.
pub fn gla_spec(spec: &Path) -> Result<LoadedSpec, crate::model::InputError> {
    let mut loaded = optimise_spec::load(spec)?;
    if loaded.spec.gla.is_none() {
        loaded = optimise_spec::load(Path::new("sweeps/paper_gla.toml"))?;
    }
    loaded.spec.flight_points = FlightPoints::List(vec![8]);
    if let Some(gla) = &mut loaded.spec.gla {
        gla.gradients_m = vec![50.0];
        gla.sign = "up".to_string();
        // The preview program and the law only: the causal program is one LP for every gust
        // of the table, timed in its own table of docs/speed.md.
        gla.sensors.clear();
    }
    Ok(loaded)
}

/// The study of [`gla_spec`]'s `loaded` once by each of [`ENGINES`], with its wall time [s].
/// The process's engine is `Auto` again afterwards.
pub fn time_gla(loaded: &LoadedSpec) -> Vec<(Engine, Result<StudyResult, OptimiseError>, f64)> {
    let mut runs = Vec::new();
    for engine in ENGINES {
        set_default_engine(engine);
        let start = Instant::now();
        let result = study::run(loaded, None);
        runs.push((engine, result, start.elapsed().as_secs_f64()));
    }
    set_default_engine(Engine::Auto);
    runs
}

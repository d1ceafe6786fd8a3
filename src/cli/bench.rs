//! `downwash bench`: wall-clock timings of the stages, printed as a table. The measurements
//! are [`crate::bench`]'s; this module picks the stage, turns the flags into its calls and
//! prints its rows. Speed is measured there and in `cargo bench`, never asserted in tests.
//!
//! `bench aero`: influence-matrix assembly, LU factorisation and one pressure solve on the
//! reference aircraft re-panelled to 920, 1840 and 4000 panels, as the half model with images
//! (half the unknowns, two horseshoes per entry) and as the explicit full model. Each time is
//! the median of `--repeats` runs on the global rayon pool.

use crate::bench::{aero, basis, flutter, gust, optimise, trim};
use crate::model::reference_aircraft;
use crate::optimise::study;
use clap::{Args, ValueEnum};
use std::io::Write;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which stage to measure.
    pub stage: Stage,
    /// Runs per measurement; the median is printed.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub repeats: i64,
    /// Mach number of the influence matrices.
    #[arg(long, default_value_t = 0.78, allow_negative_numbers = true)]
    pub mach: f64,
    /// Regions of `bench backends` (each with 11 weightings).
    #[arg(long, default_value_t = 200, allow_negative_numbers = true)]
    pub regions: i64,
    /// `bench backends`: print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// `bench backends`: which backend screens (auto: a hardware GPU adapter if there is one,
    /// else the CPU).
    #[arg(long, value_enum, default_value_t = crate::backend::select::BackendChoice::Auto)]
    pub backend: crate::backend::select::BackendChoice,
    /// The optimisation spec of `bench optimise`.
    #[arg(long, default_value = "sweeps/paper.toml")]
    pub spec: std::path::PathBuf,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Stage {
    /// AIC assembly, factorisation and a solve.
    Aero,
    /// The doublet-lattice method's oscillatory matrix (k = 0.5): assembly, complex LU and a
    /// solve, on the reference aircraft's half and full lattices.
    Dlm,
    /// The gust response at flight point 8 of the reference aircraft: factoring the flight point
    /// (modes, DLM tables, transfer functions), then the ten CS-25 gradients up and down.
    Gust,
    /// One GLA bound at flight point 8 (the 50 m up gust on the region of `--spec`'s `[gla]`,
    /// or of `sweeps/paper_gla.toml`): factoring with the region's controls, the program's
    /// size, rounds and time, the law's tuning.
    Gla,
    /// The p-k flutter sweep of the reference aircraft at flight point 8 (symmetric, 40
    /// speeds, modes to 40 Hz) and of the Goland wing: tables, then the sweep.
    Flutter,
    /// Flight-point set-up beyond the AIC, and one trim.
    Trim,
    /// Building the basis matrix B for 10^4 different regions.
    Basis,
    /// The paper study of `--spec` (HQ + MLA at its flight points), one LP, one exact front.
    Optimise,
    /// The backend's bases, influence products and screening of `--regions` regions.
    Backends,
}

pub fn run(args: &BenchArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let mach = super::mach_flag(args.mach)?;
    let repeats = super::int_flag("--repeats", args.repeats, 1)?;
    match args.stage {
        Stage::Aero => bench_aero(mach, repeats, out)?,
        Stage::Dlm => bench_dlm(mach, repeats, out)?,
        Stage::Gust => bench_gust(repeats, out)?,
        Stage::Gla => bench_gla(&args.spec, out)?,
        Stage::Flutter => bench_flutter(repeats, out)?,
        Stage::Trim => bench_trim(repeats, out)?,
        Stage::Basis => bench_basis(repeats, out)?,
        Stage::Optimise => bench_optimise(&args.spec, repeats, out)?,
        Stage::Backends => {
            let regions = super::int_flag("--regions", args.regions, 1)?;
            super::bench_backends::run(regions, args.backend, args.json, repeats, out)?
        }
    }
    Ok(())
}

fn bench_aero(mach: f64, repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    writeln!(
        out,
        "bench aero: reference aircraft, Mach {mach}, median of {} runs, {} rayon threads",
        repeats,
        rayon::current_num_threads()
    )?;
    writeln!(
        out,
        "{:>7} {:<5} {:>8} {:>12} {:>10} {:>9} {:>14} {:>10}",
        "panels",
        "model",
        "unknowns",
        "assemble ms",
        "factor ms",
        "solve ms",
        "assemble+LU ms",
        "matrix MB"
    )?;
    for panels in [920, 1840, 4000] {
        for full in [false, true] {
            let t = aero::time_aero(panels, full, mach, repeats)?;
            writeln!(
                out,
                "{:>7} {:<5} {:>8} {:>12.2} {:>10.2} {:>9.3} {:>14.2} {:>10.1}",
                t.panels,
                if t.full { "full" } else { "half" },
                t.unknowns,
                1e3 * t.assemble_s,
                1e3 * t.factor_s,
                1e3 * t.solve_s,
                1e3 * (t.assemble_s + t.factor_s),
                (t.unknowns * t.unknowns * 8) as f64 / 1e6
            )?;
        }
    }
    writeln!(
        out,
        "goals: 1840 half <= 50 ms, 4000 full <= 1500 ms (assemble + LU)"
    )?;
    Ok(())
}

fn bench_trim(repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    let t = trim::time_trim(repeats)?;
    writeln!(
        out,
        "bench trim: reference aircraft ({} panels, half model, {} structural DOFs), flight point 8, median of {repeats} runs, {} rayon threads",
        t.panels,
        t.structural_dofs,
        rayon::current_num_threads()
    )?;
    writeln!(out, "{:<56} {:>12}", "stage", "time")?;
    let rows = [
        ("AIC assembly + LU, symmetric and antisymmetric", t.aero_s),
        (
            "flight-point set-up beyond the AIC (goal <= 50 ms)",
            t.beyond_s,
        ),
        ("one trim, M1b pull-up (goal <= 1 ms)", t.pull_up_s),
        ("one trim, M2b roll and pull (goal <= 1 ms)", t.roll_pull_s),
        (
            "limit-load envelope, 9 flight points x 5 manoeuvres",
            t.envelope_s,
        ),
    ];
    for (name, seconds) in rows {
        writeln!(out, "{name:<56} {:>9.3} ms", 1e3 * seconds)?;
    }
    Ok(())
}

fn bench_basis(repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    let t = basis::time_basis(repeats)?;
    writeln!(
        out,
        "bench basis: B for {} regions on the reference wing ({} panels per half), median of {repeats} runs, {} rayon threads; {:.0} covered panels per region on average",
        t.regions,
        t.panels,
        rayon::current_num_threads(),
        t.rows_per_region
    )?;
    writeln!(
        out,
        "{:<24} {:>12} {:>16}",
        "mode", "time ms", "regions / s"
    )?;
    for (name, s) in [
        ("rayon (all threads)", t.parallel_s),
        ("one thread", t.serial_s),
    ] {
        writeln!(
            out,
            "{name:<24} {:>12.2} {:>16.0}",
            1e3 * s,
            t.regions as f64 / s
        )?;
    }
    writeln!(out, "goal: >= 100000 regions / s on 2 cores")?;
    Ok(())
}

fn bench_optimise(
    spec: &std::path::Path,
    repeats: usize,
    out: &mut dyn Write,
) -> anyhow::Result<()> {
    let loaded = crate::optimise::spec::load(spec)?;
    let results = optimise::time_studies(&loaded, repeats)?;
    let result = &results[0];
    writeln!(
        out,
        "bench optimise: {} ({} flight points, {} control points, chordwise {}), median of {} runs, {} rayon threads; each engine in turn",
        loaded.path.display(),
        result.points.len(),
        result.points.first().map_or(0, |p| p.model.n_ctrl()),
        loaded.spec.chordwise,
        optimise::study_repeats(repeats),
        rayon::current_num_threads()
    )?;
    writeln!(out, "{:<64} {:>12} {:>12}", "stage", "simplex", "clarabel")?;
    let stages = |r: &study::StudyResult| {
        let sum = |f: fn(&study::PointOutcome) -> f64| r.points.iter().map(f).sum::<f64>();
        [
            r.total_s,
            r.setup_s,
            r.envelope_s,
            sum(|p| p.seconds.affine_s),
            sum(|p| p.seconds.hq_s),
            sum(|p| p.seconds.mla_s),
        ]
    };
    let names = [
        "whole study, set-ups included (goal <= 0.5 s)",
        "  flight-point set-ups (all, in parallel)",
        "  limit-load envelope from them",
        "  affine models (sum over flight points)",
        "  HQ, two stages (sum)",
        "  MLA (sum)",
    ];
    let (simplex, clarabel) = (stages(&results[0]), stages(&results[1]));
    for (k, name) in names.iter().enumerate() {
        writeln!(
            out,
            "{name:<64} {:>9.3} ms {:>9.3} ms",
            1e3 * simplex[k],
            1e3 * clarabel[k]
        )?;
    }
    match optimise::time_lps(&loaded, result, repeats)? {
        Some(lps) => print_lps(&lps, out),
        None => {
            writeln!(out, "no flight point has an MLA optimum: no LP timings")?;
            Ok(())
        }
    }
}

/// `bench optimise`'s LP table: each LP and the exact front, by each engine.
fn print_lps(lps: &optimise::LpTimings, out: &mut dyn Write) -> anyhow::Result<()> {
    writeln!(
        out,
        "flight point {}: one LP solved cold (the simplex from clarabel's optimum, crossed over); the exact front warm",
        lps.flight_point
    )?;
    writeln!(
        out,
        "{:<44} {:>9} {:>12} {:>30}",
        "program", "engine", "time", "pivots or iterations, status"
    )?;
    for lp in &lps.lps {
        writeln!(
            out,
            "{:<44} {:>9} {:>9.3} ms {:>30}",
            lp.name,
            lp.engine.name(),
            1e3 * lp.time_s,
            format!("{}, {}", lp.iterations, lp.status)
        )?;
    }
    for front in &lps.fronts {
        writeln!(
            out,
            "{:<44} {:>9} {:>9.3} ms {:>30}",
            format!("exact front, {} vertices (goal <= 50 ms)", front.vertices),
            front.engine.name(),
            1e3 * front.time_s,
            format!(
                "{} LPs, {:.1} per LP",
                front.solves,
                front.pivots as f64 / front.solves.max(1) as f64
            )
        )?;
    }
    Ok(())
}

/// `bench gla` (see [`Stage::Gla`]): the study once per engine.
fn bench_gla(spec: &std::path::Path, out: &mut dyn Write) -> anyhow::Result<()> {
    let loaded = optimise::gla_spec(spec)?;
    let runs = optimise::time_gla(&loaded);
    let mut first = true;
    for (engine, result, total_s) in runs {
        let result = result?;
        let point = &result.points[0];
        let Some(gla) = &point.gla else {
            anyhow::bail!("flight point 8 has no HQ optimum: no GLA budgets");
        };
        let bound = &gla.cases[0].bound;
        if first {
            writeln!(
                out,
                "bench gla: {}, flight point 8, H = 50 m up, {} stations x {} knots every {:.4} s on the gust and {:.4} s after it, {} rayon threads; each engine in turn",
                loaded.path.display(),
                gla.stations.count,
                bound.schedule.as_ref().map_or(0, |s| s.values[0].len()),
                bound.spacings_s[0],
                bound.spacings_s[1],
                rayon::current_num_threads()
            )?;
            first = false;
        }
        writeln!(out, "engine: {}", engine.name())?;
        writeln!(out, "  {:<52} {:>10}", "stage", "seconds")?;
        let rows = [
            (
                "factor the gust response with the region's controls",
                gla.factor_s,
            ),
            ("  of which the region's controls", gla.controls_s),
            ("the bound (every round of the lazy rows)", bound.seconds),
            (
                "  per LP (goal <= 2 s)",
                bound.seconds / bound.rounds.max(1) as f64,
            ),
            ("tune the load-factor law", gla.tuning_s),
            ("the whole study (set-up, envelope, HQ, MLA, GLA)", total_s),
        ];
        for (what, seconds) in rows {
            writeln!(out, "  {what:<52} {seconds:>10.3}")?;
        }
        writeln!(
            out,
            "  the last program: {} variables, {} rows, {} nonzeros, {} rounds, {} pivots or iterations over them, {}; RBM objective {:.9}",
            bound.variables,
            bound.rows,
            bound.nonzeros,
            bound.rounds,
            bound.pivots,
            study::PointOutcome::status(Some(&bound.solution)),
            bound.solution.objective
        )?;
    }
    Ok(())
}

fn bench_gust(repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    let t = gust::time_gust(repeats)?;
    writeln!(
        out,
        "bench gust: reference aircraft, flight point 8 (Mach {}), {} coordinates, {} reduced frequencies, {} frequency bins, {} rayon threads",
        t.mach,
        t.coordinates,
        t.reduced_frequencies,
        t.frequency_bins,
        rayon::current_num_threads()
    )?;
    writeln!(out, "{:<44} {:>10}", "stage", "seconds")?;
    writeln!(
        out,
        "{:<44} {:>10.3}",
        "factor the flight point (once)", t.factor_s
    )?;
    writeln!(
        out,
        "{:<44} {:>10.3}",
        format!(
            "{} gusts ({} gradients, up and down), median of {}",
            2 * t.gradients,
            t.gradients,
            repeats.max(1)
        ),
        t.gusts_s
    )?;
    Ok(())
}

/// `bench dlm`: [`crate::aero::dlm::Oscillatory`] at k = 0.5 on the reference aircraft's 920
/// (half) and 1840 (full) panels: assembly (steady VLM plus the kernel increment) and the
/// complex LU with one solve, medians of `repeats`; then the gust tables' frequencies.
fn bench_dlm(mach: f64, repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    let aircraft = reference_aircraft()?;
    writeln!(
        out,
        "bench dlm: reference aircraft, Mach {mach}, k = {} (quartic, Desmarais), median of {repeats} runs, {} rayon threads, SIMD {}",
        aero::DLM_REDUCED_FREQUENCY,
        rayon::current_num_threads(),
        crate::backend::cpu::simd::SimdLevel::best().name()
    )?;
    writeln!(
        out,
        "{:>7} {:<5} {:<7} {:>12} {:>16}",
        "panels", "model", "kernel", "assemble ms", "LU + solve ms"
    )?;
    for full in [false, true] {
        for t in aero::time_dlm(&aircraft, full, mach, repeats)? {
            writeln!(
                out,
                "{:>7} {:<5} {:<7} {:>12.1} {:>16.1}",
                t.panels,
                if t.full { "full" } else { "half" },
                t.kernel,
                1e3 * t.assemble_s,
                1e3 * t.solve_s
            )?;
        }
    }
    for t in aero::time_dlm_many(&aircraft, mach, repeats)? {
        writeln!(
            out,
            "{:>7} {:<5} {:<7} {:>12.1}   per k, the gust tables' {} k in passes of 10 (assemble_many)",
            t.panels,
            "half",
            t.kernel,
            1e3 * t.per_k_s,
            t.frequencies
        )?;
    }
    writeln!(
        out,
        "PanelAero 2025.8's calc_Qjj (quartic) on the same 1840-panel full lattice: benches/peers/panelaero_dlm.py"
    )?;
    Ok(())
}

/// `bench flutter`: the p-k sweeps of [`crate::bench::flutter`].
fn bench_flutter(repeats: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    use crate::gust::modal::MAX_MODE_FREQUENCY_HZ;
    let rows = flutter::time_flutter(repeats)?;
    writeln!(
        out,
        "bench flutter: p-k sweeps of 40 speeds (a quarter to twice the flight point's), modes up to {MAX_MODE_FREQUENCY_HZ} Hz, median of {repeats}, {} rayon threads",
        rayon::current_num_threads()
    )?;
    writeln!(
        out,
        "{:<38} {:>11} {:>8} {:>10} {:>10}",
        "model", "coordinates", "k", "tables s", "sweep s"
    )?;
    for r in &rows {
        writeln!(
            out,
            "{:<38} {:>11} {:>8} {:>10.3} {:>10.3}",
            r.name, r.coordinates, r.reduced_frequencies, r.tables_s, r.sweep_s
        )?;
    }
    writeln!(
        out,
        "goal: the reference aircraft's sweep <= 1 s after its tables"
    )?;
    Ok(())
}

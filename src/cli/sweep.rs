//! `downwash sweep SPEC --out DIR`: runs a sweep ([`crate::sweep`]), recording every finished
//! batch in `DIR/results.sqlite`, then writes its outputs from that store
//! ([`crate::report::sweep_output`]) and prints the best layout of every weighting.
//!
//! **Resuming.** A store's fingerprint ([`crate::sweep::store::fingerprint`]) keys what its
//! rows depend on, and nothing else: the spec's and the model's bytes, the shard, this
//! version, and the screen ([`select::Selected::identity`]: the backend and its screen, with
//! the SIMD level where the screen is the CPU's PDHG). The processor's name is not in it, so
//! `--resume` goes on where a cluster requeues the run on another CPU model. `--resume` on a
//! folder that holds no store starts one, so that a job script can always ask for it. One run
//! at a time writes a folder ([`folder::Lock`]).

use super::optimise::{claim_output, folder_error};
use crate::backend::select::{self, BackendChoice};
use crate::model::InputError;
use crate::report::folder::{self, Manifest};
use crate::report::sweep_output::{self, RunTimes};
use crate::sweep::SweepError;
use crate::sweep::candidates::Shard;
use crate::sweep::execute;
use crate::sweep::spec;
use crate::sweep::store::{
    Store, StoreError, WORKING_FILES, fingerprint, flight_points, store_fingerprint,
};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep spec (`sweeps/layout.toml`).
    pub spec: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// The backend, over the spec's `backend`.
    #[arg(long, value_enum)]
    pub backend: Option<BackendChoice>,
    /// Run the `i`-th of `N` deterministic shares of the candidates (`i/N`, from 0).
    #[arg(long)]
    pub shard: Option<String>,
    /// Continue the sweep in `--out` (killed or finished) instead of refusing the folder; start
    /// it there if the folder holds none.
    #[arg(long)]
    pub resume: bool,
    /// Write into `--out` even if it holds files downwash did not write.
    #[arg(long)]
    pub force: bool,
    /// No progress bars (there are none either when standard error is not a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// Progress bars on standard error, with rate and ETA.
struct Bars {
    bar: std::cell::RefCell<Option<indicatif::ProgressBar>>,
}

impl execute::Progress for Bars {
    fn start(&self, stage: &str, total: usize) {
        let bar = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:>14} [{bar:30}] {pos}/{len} regions, {per_sec}, ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(stage.to_string());
        *self.bar.borrow_mut() = Some(bar);
    }

    fn advance(&self, done: usize) {
        if let Some(bar) = self.bar.borrow().as_ref() {
            bar.inc(done as u64);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.bar.borrow_mut().take() {
            bar.finish_and_clear();
        }
    }
}

/// A resume with another screen than the run began with is refused by name (the fingerprint
/// would refuse it too, but could not say why).
fn refuse_another_screen(folder: &Path, identity: &str) -> anyhow::Result<()> {
    if !folder.join(crate::sweep::store::FILE).exists() {
        return Ok(());
    }
    let store = Store::existing(folder).map_err(|e| store_error(folder, e))?;
    match store.meta("backend")? {
        Some(began) if began != identity => Err(InputError::flag(
            "--resume",
            folder.display(),
            format!(
                "this sweep began with the screen {began} and would go on with {identity}; its screened rows are the same bits only with one screen: resume with the same --backend and DOWNWASH_CPU_SCREEN (and DOWNWASH_SIMD for pdhg), or choose another --out"
            ),
        )
        .into()),
        _ => Ok(()),
    }
}

/// A refused output folder is bad input (exit code 2).
pub(super) fn store_error(folder: &Path, error: StoreError) -> anyhow::Error {
    match error {
        StoreError::Refused(why) => InputError::flag("--out", folder.display(), why).into(),
        other => other.into(),
    }
}

/// Locks `folder` for this run; another run holding it is bad input (exit code 2), named. A
/// file system without locks gets a warning, and the run goes on.
pub(super) fn lock(folder: &Path, what: &str) -> anyhow::Result<folder::Lock> {
    let lock = folder::Lock::acquire(folder, what).map_err(|e| match e {
        folder::FolderError::Io(io) => anyhow::Error::from(folder_error(folder, io)),
        other => InputError::flag("--out", folder.display(), other.to_string()).into(),
    })?;
    if !lock.held {
        eprintln!(
            "warning: {}: its file system does not lock files, so nothing keeps a second run out of it",
            folder.display()
        );
    }
    Ok(lock)
}

/// Bad input in a sweep's error: the spec's own errors, a refused folder, and a flight point's
/// failure explained as `downwash trim` explains it (divergence, stiffness, coincident panels).
pub(super) fn sweep_error(
    folder: &Path,
    sweep: &spec::LoadedSweep,
    error: SweepError,
) -> anyhow::Error {
    use crate::optimise::OptimiseError;
    match error {
        SweepError::Optimise(OptimiseError::Input(e)) => e.into(),
        SweepError::Optimise(OptimiseError::FlightPoint(n, e)) => {
            super::trim::explain(e, &sweep.aircraft_path, (n > 0).then_some(n))
        }
        SweepError::Optimise(OptimiseError::GustLoads(e)) => {
            let inertia = sweep.aircraft.mass.as_ref().and_then(|m| m.pitch_inertia);
            super::explain_gust_loads(e, &sweep.aircraft_path, inertia)
        }
        SweepError::Store(e) => store_error(folder, e),
        other => other.into(),
    }
}

pub fn run(args: &SweepArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    run_reporting(args, None, out)
}

/// [`run`], with the stages' progress going to `progress` (the Python package's bar, which
/// may also ask the run to stop) instead of a terminal bar.
pub fn run_reporting(
    args: &SweepArgs,
    progress: Option<&dyn execute::Progress>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let sweep = spec::load(&args.spec)?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::WHOLE,
    };
    let cpu = super::cpu_backend()?;
    let selected = select::select(args.backend.unwrap_or(sweep.backend), cpu).map_err(|e| {
        InputError::flag(
            "--backend",
            "gpu",
            format!("{e}; use --backend cpu or auto"),
        )
    })?;
    writeln!(out, "{}", selected.note)?;
    let folder = &args.out;
    let _lock = lock(folder, &format!("downwash sweep {}", args.spec.display()))?;
    claim_output(folder, &WORKING_FILES, args.force)?;
    let identity = selected.identity();
    let print = store_fingerprint(&fingerprint(&sweep, shard), &identity);
    let mut store = if args.resume {
        refuse_another_screen(folder, &identity)?;
        Store::resume(folder, &print)
    } else {
        Store::create(folder, &print)
    }
    .map_err(|e| store_error(folder, e))?;
    store.record_inputs(&sweep, shard, &identity)?;
    let bars: Box<dyn execute::Progress> =
        if args.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            Box::new(execute::Silent)
        } else {
            Box::new(Bars {
                bar: Default::default(),
            })
        };
    let progress = progress.unwrap_or(bars.as_ref());
    let backend = selected.backend.as_ref();
    let result = execute::run_with_progress(&sweep, backend, shard, &mut store, progress)
        .map_err(|e| sweep_error(folder, &sweep, e))?;
    store.set_meta("ran_on", &selected.ran_on())?;
    store.set_meta("complete", "true")?;
    let times = RunTimes {
        screened_now: result.screened_now,
        setup_s: result.times.setup_s,
        screen_s: result.times.screen_s,
        exact_s: result.times.exact_s,
        refine_s: result.times.refine_s,
    };
    let run = serde_json::json!({
        "backend": selected.ran_on(),
        "adapter": selected.adapter,
        "simd": selected.cpu.simd.name(),
        "cpu_screen": selected.cpu.screen.name(),
        "screened_by": result.screened_by,
    });
    finish(folder, &store, &sweep, (times, run), out)
}

/// Writes a finished sweep's outputs from its store (a run, a resumed run, a merge):
/// everything but `summary.json`'s `run` object depends on the store alone.
pub(super) fn finish(
    folder: &Path,
    store: &Store,
    sweep: &spec::LoadedSweep,
    (times, mut run): (RunTimes, serde_json::Value),
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let mut manifest =
        Manifest::open(folder, &WORKING_FILES).map_err(|e| folder_error(folder, e))?;
    let tables = sweep_output::write_tables(&mut manifest, folder, store, &flight_points(sweep))?;
    let clock = std::time::Instant::now();
    let discretised =
        sweep_output::write_discretised(&mut manifest, folder, sweep, &tables.solved)?;
    let discretise_s = clock.elapsed().as_secs_f64();
    let screens: serde_json::Value = match store.meta("screens")? {
        Some(text) => serde_json::from_str(&text)?,
        None => serde_json::Value::Null,
    };
    if let Some(object) = run.as_object_mut() {
        for (key, value) in [
            ("screened_now", serde_json::json!(times.screened_now)),
            (
                "candidates_per_s",
                serde_json::json!(times.screened_now as f64 / times.screen_s.max(1e-9)),
            ),
            ("setup_s", serde_json::json!(times.setup_s)),
            ("screen_s", serde_json::json!(times.screen_s)),
            ("exact_s", serde_json::json!(times.exact_s)),
            ("refine_s", serde_json::json!(times.refine_s)),
            ("discretise_s", serde_json::json!(discretise_s)),
        ] {
            object.insert(key.to_string(), value);
        }
    }
    let summary = serde_json::json!({
        "spec": sweep.source(),
        "regions": sweep.candidates.regions.len(),
        "regions_left_out": sweep.candidates.left_out,
        "shard": store.meta("shard")?.unwrap_or_default(),
        "weightings": sweep.spec.mla.weights.len(),
        "screened": tables.screened,
        "exact": tables.exact,
        "refined": tables.refined,
        "pareto": tables.pareto,
        "discretised": discretised,
        "screens": screens,
        "run": run,
    });
    manifest
        .write(
            "summary.json",
            super::finite_json(&summary, "summary.json")?,
        )
        .map_err(|e| folder_error(folder, e))?;
    let best = sweep_output::best_rows(sweep, &tables.solved);
    if sweep.spec.outputs.maps {
        sweep_output::best_maps(&mut manifest, folder, sweep, &best)?;
    }
    let report =
        sweep_output::write_report(&mut manifest, sweep, (&tables, &times), &best, folder)?;
    write!(out, "{report}")?;
    writeln!(out, "wrote {}", folder.join("results.csv").display())?;
    folder::record(folder).map_err(|e| folder_error(folder, e).into())
}

//! `downwash._core`: the Rust half of the Python package. It adds no physics and no second
//! implementation: [`run`] parses an argument vector with the CLI's own clap definitions and
//! runs the CLI's own command in process, returning what the command would print (its JSON
//! where it has one) and leaving its files where the command writes them; [`Layout`] is the
//! sweep refinement's probe of one flight point ([`downwash::sweep::execute::LayoutProbe`])
//! for the OpenMDAO component. The pure-Python package on top (`downwash/`) turns JSON and CSV
//! into numpy arrays, so the keys and units are the CLI's by construction.
//!
//! Errors: bad input raises `downwash.InputError` (a `ValueError`) whose message is the CLI's
//! one line without the `downwash: error: ` prefix; anything else `downwash.DownwashError` (a
//! `RuntimeError`). A panic in any call becomes a `DownwashError` naming it as an internal
//! error.
//!
//! Long calls run on a worker thread while the calling thread waits without the GIL, waking
//! every [`POLL`] to run Python's signal handlers and to forward progress to the Python
//! callback. On a Ctrl-C a sweep stops before its next batch (its finished batches stay in
//! its store, so `resume=True` goes on); any other command (seconds, as Python calls them)
//! finishes its work, which is dropped; then `KeyboardInterrupt` is raised. Waiting for the
//! worker keeps it from writing into a folder the caller is already removing; a second Ctrl-C
//! stops the wait and leaves the worker to finish in the background.

use downwash::cli::{Cli, Command, is_input_error, usage_message};
use downwash::model::InputError as CliInputError;
use downwash::movables::Region;
use downwash::sweep::execute::{LayoutOutputs, LayoutProbe, Progress};
use downwash::sweep::spec::LoadedSweep;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::Duration;

create_exception!(
    _core,
    InputError,
    PyValueError,
    "Bad input: a file, key or value the downwash CLI would refuse with exit code 2. The message is the CLI's one-line error, naming the file, the key and the value."
);
create_exception!(
    _core,
    DownwashError,
    PyRuntimeError,
    "A failure that is not bad input: a solver or an output that could not be written (the CLI's exit code 1)."
);

/// How often a waiting call looks at Python's signals and the progress queue.
const POLL: Duration = Duration::from_millis(50);

/// What a worker thread tells the waiting caller.
enum Event {
    Start(String, usize),
    Advance(usize),
    Finish,
    Done(Result<String, Failure>),
}

/// A command's failure, as the exception it becomes.
enum Failure {
    Input(String),
    Other(String),
}

impl From<Failure> for PyErr {
    fn from(failure: Failure) -> PyErr {
        match failure {
            Failure::Input(message) => InputError::new_err(message),
            Failure::Other(message) => DownwashError::new_err(message),
        }
    }
}

fn failure(error: &anyhow::Error) -> Failure {
    let message = format!("{error:#}");
    if is_input_error(error) {
        Failure::Input(message)
    } else {
        Failure::Other(message)
    }
}

/// The sweep's progress, forwarded to the waiting caller; and its stop request.
struct Reporter {
    events: Sender<Event>,
    stop: Arc<AtomicBool>,
}

impl Progress for Reporter {
    fn start(&self, stage: &str, total: usize) {
        let _ = self.events.send(Event::Start(stage.to_string(), total));
    }
    fn advance(&self, done: usize) {
        let _ = self.events.send(Event::Advance(done));
    }
    fn finish(&self) {
        let _ = self.events.send(Event::Finish);
    }
    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_string());
    format!("internal error: {what}; please report this with the call that caused it")
}

/// Waits for the worker's answer without the GIL, forwarding progress to `progress` and
/// raising a pending signal's exception (or the callback's) once the worker, asked to stop,
/// has stopped.
fn wait(
    py: Python<'_>,
    mut events: Receiver<Event>,
    stop: &AtomicBool,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    loop {
        // The receiver travels into the GIL-free closure and back (it is `Send`, not `Sync`).
        let (event, back) = py.detach(move || (events.recv_timeout(POLL), events));
        events = back;
        let forwarded = match event {
            Ok(Event::Done(result)) => return result.map_err(PyErr::from),
            Ok(Event::Start(stage, total)) => progress.map(|p| p.call1(("start", stage, total))),
            Ok(Event::Advance(done)) => progress.map(|p| p.call1(("advance", "", done))),
            Ok(Event::Finish) => progress.map(|p| p.call1(("finish", "", 0))),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                return Err(DownwashError::new_err(
                    "internal error: the worker thread ended without an answer",
                ));
            }
        };
        let interrupted = match forwarded {
            Some(Err(error)) => Some(error),
            _ => py.check_signals().err(),
        };
        if let Some(error) = interrupted {
            stop.store(true, Ordering::Relaxed);
            settle(py, events);
            return Err(error);
        }
    }
}

/// Waits for a stopping worker: a sweep finishes its batch and closes its store (so that a
/// resumed run finds it whole), another command its work. A second Ctrl-C stops waiting.
fn settle(py: Python<'_>, mut events: Receiver<Event>) {
    loop {
        let (event, back) = py.detach(move || (events.recv_timeout(POLL), events));
        events = back;
        match event {
            Ok(Event::Done(_)) | Err(RecvTimeoutError::Disconnected) => return,
            _ if py.check_signals().is_err() => return,
            _ => {}
        }
    }
}

/// Runs `downwash ARGV...` in process and returns what it prints on standard output.
///
/// `progress`, if given, is called as `progress(event, stage, count)` with `event` one of
/// `"start"` (a stage of `count` units begins), `"advance"` (`count` more are done) and
/// `"finish"`; only `sweep` reports progress.
#[pyfunction]
#[pyo3(signature = (argv, progress=None))]
fn run(py: Python<'_>, argv: Vec<String>, progress: Option<Bound<'_, PyAny>>) -> PyResult<String> {
    use clap::Parser;
    let cli = Cli::try_parse_from(std::iter::once("downwash".to_string()).chain(argv))
        .map_err(|e| InputError::new_err(usage_message(&e)))?;
    // `run` sets the engine again for every command but the sweep, which bypasses it.
    downwash::cli::set_lp_engine(cli.lp_engine, &cli.command)
        .map_err(|e| InputError::new_err(format!("{e:#}")))?;
    let (sender, events) = channel();
    let stop = Arc::new(AtomicBool::new(false));
    let reporter = Reporter {
        events: sender.clone(),
        stop: Arc::clone(&stop),
    };
    std::thread::spawn(move || {
        let mut out = Vec::new();
        let lp_engine = cli.lp_engine;
        let outcome = catch_unwind(AssertUnwindSafe(|| match cli.command {
            Command::Sweep(args) => {
                downwash::cli::sweep::run_reporting(&args, Some(&reporter), &mut out)
            }
            command => downwash::cli::run(Cli { command, lp_engine }, &mut out),
        }));
        let result = match outcome {
            Ok(Ok(())) => String::from_utf8(out)
                .map_err(|e| Failure::Other(format!("the output is not UTF-8: {e}"))),
            Ok(Err(error)) => Err(failure(&error)),
            Err(payload) => Err(Failure::Other(panic_message(payload.as_ref()))),
        };
        let _ = sender.send(Event::Done(result));
    });
    wait(py, events, &stop, progress.as_ref())
}

/// A JSON object as TOML text (a spec given to Python as a dict); `null` has no TOML form.
#[pyfunction]
fn toml_from_json(json: &str) -> PyResult<String> {
    let value: toml::Value = serde_json::from_str(json).map_err(|e| {
        InputError::new_err(format!(
            "spec: {e} (TOML has no null: leave the key out instead)"
        ))
    })?;
    toml::to_string(&value).map_err(|e| InputError::new_err(format!("spec: {e}")))
}

/// One flight point of a sweep spec, for the OpenMDAO component: the outputs of a layout's
/// exact MLA optimum (and the HQ roll it needs) and their derivatives in `(y1, y2, c_mov)`.
#[pyclass(frozen)]
struct Layout {
    probe: LayoutProbe<'static>,
    weights: Vec<[f64; 2]>,
}

#[pymethods]
impl Layout {
    /// The layout probe of flight point `flight_point` (from 1) of the sweep spec at `spec`.
    #[new]
    fn new(py: Python<'_>, spec: std::path::PathBuf, flight_point: i64) -> PyResult<Self> {
        let loaded =
            downwash::sweep::spec::load(&spec).map_err(|e| InputError::new_err(e.to_string()))?;
        let count = downwash::model::Aircraft::from_file(&loaded.aircraft_path)
            .map_err(|e| InputError::new_err(e.to_string()))?
            .flight_points
            .len();
        if !(1..=count as i64).contains(&flight_point) {
            let error = CliInputError::new(
                spec.display().to_string(),
                "flight_point",
                flight_point,
                format!("the aircraft has flight points 1 to {count}"),
            );
            return Err(InputError::new_err(error.to_string()));
        }
        let weights = loaded.spec.mla.weights.clone();
        let loaded = kept(&spec, loaded);
        let probe = py
            .detach(|| {
                catch_unwind(AssertUnwindSafe(|| {
                    LayoutProbe::new(loaded, flight_point as usize)
                }))
            })
            .map_err(|payload| DownwashError::new_err(panic_message(payload.as_ref())))?
            .map_err(|e| DownwashError::new_err(format!("{:#}", anyhow::Error::from(e))))?;
        Ok(Self { probe, weights })
    }

    /// The spec's MLA weightings `(w_hinge, w_rbm)`.
    #[getter]
    fn weights(&self) -> Vec<(f64, f64)> {
        self.weights.iter().map(|w| (w[0], w[1])).collect()
    }

    /// `(objective, rbm_ratio, hinge_all_nm, hinge_roll_nm)` of the MLA optimum of the region
    /// `(y1, y2, c_mov, dy_cp)` for `weights`, or `None` where it has none (no roll, no trim).
    fn evaluate(
        &self,
        py: Python<'_>,
        region: (f64, f64, f64, f64),
        weights: (f64, f64),
    ) -> PyResult<Option<[f64; LayoutOutputs::COUNT]>> {
        let region = checked_region(region)?;
        let outputs = unwinding(py, || self.probe.outputs(region, [weights.0, weights.1]))?;
        Ok(outputs.map(|o| o.as_array()))
    }

    /// The derivatives of [`Self::evaluate`]'s outputs in `(y1, y2, c_mov)`, `[output][input]`,
    /// by differences of step `step` along the optimum; `None` where there is no optimum.
    #[pyo3(signature = (region, weights, step=1e-6))]
    fn jacobian(
        &self,
        py: Python<'_>,
        region: (f64, f64, f64, f64),
        weights: (f64, f64),
        step: f64,
    ) -> PyResult<Option<[[f64; 3]; LayoutOutputs::COUNT]>> {
        let region = checked_region(region)?;
        if !(step.is_finite() && step > 0.0) {
            return Err(InputError::new_err(format!(
                "step = {step}: must be a positive number"
            )));
        }
        unwinding(py, || {
            self.probe
                .output_jacobian(region, [weights.0, weights.1], step)
        })
    }
}

/// `work` without the GIL, a panic in it as a `DownwashError` (not pyo3's `PanicException`,
/// which `except Exception` and OpenMDAO would not catch).
fn unwinding<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .map_err(|payload| DownwashError::new_err(panic_message(payload.as_ref())))
}

/// The loaded spec at `path`, kept for the rest of the process: a probe borrows its spec, and
/// a component lives as long as the Python session. The same spec file with the same text is
/// kept once, however many components (or `Problem.setup` calls) load it.
fn kept(path: &std::path::Path, loaded: LoadedSweep) -> &'static LoadedSweep {
    use std::sync::Mutex;
    type Kept = Vec<(std::path::PathBuf, String, &'static LoadedSweep)>;
    static KEPT: Mutex<Kept> = Mutex::new(Vec::new());
    let place = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut kept = KEPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, _, spec)) = kept.iter().find(|(p, t, _)| *p == place && *t == text) {
        return spec;
    }
    let spec: &'static LoadedSweep = Box::leak(Box::new(loaded));
    kept.push((place, text, spec));
    spec
}

fn checked_region((y1, y2, c_mov, dy_cp): (f64, f64, f64, f64)) -> PyResult<Region> {
    let region = Region {
        y1,
        y2,
        c_mov,
        dy_cp,
    };
    region
        .validate()
        .map_err(|e| InputError::new_err(format!("region {region}: {e}")))?;
    Ok(region)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Results must not depend on the thread count, as in the CLI (`aero::FAER_TASKS`).
    faer::set_global_parallelism(downwash::aero::faer_par());
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(toml_from_json, m)?)?;
    m.add_class::<Layout>()?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("DownwashError", m.py().get_type::<DownwashError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

//! The command line: clap definitions, turning flags and files into library calls, and the text
//! and JSON that users see. This is the only layer that prints; `main.rs` picks exit codes.
//!
//! Exit codes: 0 success, 2 bad input (an [`InputError`] anywhere in the error chain, or clap's
//! own usage errors), 1 anything else.

pub mod aero;
pub mod bench;
pub mod bench_backends;
pub mod check;
pub mod flutter;
pub mod gla;
pub mod gla_causal;
pub mod gust;
pub mod merge;
pub mod mesh;
pub mod modes;
pub mod movables;
pub mod optimise;
pub mod plot;
pub mod schema;
pub mod sweep;
pub mod trim;

use crate::aero::Lattice;
use crate::gust::ResponseError;
use crate::gust::modal::ModalError;
use crate::model::{Aircraft, InputError};
use crate::structure::dynamics::ModesError;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
#[command(name = "downwash", version, about = "Continuous B-spline movables on flexible wings", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// The exact LP engine: the simplex (warm-started from the last basis), clarabel's
    /// interior-point method, or auto (the simplex up to 1000 variables; clarabel for larger
    /// programs and in `sweep` and `merge`, whose results must not depend on the solving order)
    #[arg(long, global = true, value_enum, default_value_t = LpEngine::Auto)]
    pub lp_engine: LpEngine,
}

/// `--lp-engine`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LpEngine {
    Auto,
    Simplex,
    Clarabel,
}

impl From<LpEngine> for crate::optimise::lp::Engine {
    fn from(engine: LpEngine) -> Self {
        match engine {
            LpEngine::Auto => Self::Auto,
            LpEngine::Simplex => Self::Simplex,
            LpEngine::Clarabel => Self::InteriorPoint,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Write the vortex lattice of a model as JSON.
    Mesh(mesh::MeshArgs),
    /// Steady rigid aerodynamics at one Mach number and angle of attack.
    Aero(aero::AeroArgs),
    /// The B-spline downwash of a movable region on the lattice (and its plot).
    Field(movables::FieldArgs),
    /// From a continuous movable in a trim result to K rigid movables, re-trimmed.
    Discretise(movables::DiscretiseArgs),
    /// Trim the flexible aircraft in a manoeuvre at a flight point; section loads.
    Trim(trim::TrimArgs),
    /// Write the limit-load envelope over the paper's Table 5 manoeuvres and all flight points.
    Loads(trim::LoadsArgs),
    /// The CS-25 discrete gusts at a flight point: time histories, peaks, the critical gust.
    Gust(gust::GustArgs),
    /// Gust load alleviation: per flight point and CS-25 gust, the preview ceiling (the least
    /// peak root bending moment of the region's piecewise-linear schedules when the whole gust
    /// is known in advance, an exact LP: no causal controller is bound by it) and a tuned
    /// load-factor law.
    Gla(gla::GlaArgs),
    /// The normal modes of the wing's beam (clamped at the root): frequencies and shapes.
    Modes(modes::ModesArgs),
    /// p-k flutter and divergence of the clamped wing or the free aircraft over a speed sweep:
    /// V-g and V-f diagrams, the crossings.
    Flutter(flutter::FlutterArgs),
    /// The static divergence dynamic pressure at a Mach number.
    Divergence(trim::DivergenceArgs),
    /// Control effectiveness along the span (paper Eq. 17).
    Effectiveness(trim::EffectivenessArgs),
    /// The paper's HQ and MLA optimisation as exact linear programs, with Pareto fronts.
    Optimise(optimise::OptimiseArgs),
    /// Sweep candidate movable regions and weightings: screen all on a backend, solve the best
    /// exactly, map the front of RBM reduction against hinge moment.
    Sweep(sweep::SweepArgs),
    /// Write a sweep's results.csv, pareto.csv and nets/ again from its results.sqlite.
    Export(merge::ExportArgs),
    /// Combine the shards of a sharded sweep (`--shard i/N`) into what one run writes.
    Merge(merge::MergeArgs),
    /// Measure the speed of a stage and print a table.
    Bench(bench::BenchArgs),
    /// Validate a model or a spec and print what a run would do, without running it.
    Check(check::CheckArgs),
    /// Plot columns of a CSV as lines of an SVG figure (a study over several runs).
    Plot(plot::PlotArgs),
    /// Print the JSON Schema of a model, a sweep spec or an optimise spec (for editors).
    Schema(schema::SchemaArgs),
    /// Print a shell's completion script: `downwash completions bash > ~/.local/share/bash-completion/completions/downwash`.
    Completions(CompletionsArgs),
}

#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// `bash`, `zsh`, `fish`, `elvish` or `powershell`.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// The completion script of `shell` for every command and flag, from the same clap definitions
/// that parse them.
fn run_completions(args: &CompletionsArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    use clap::CommandFactory;
    let mut command = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "downwash", &mut script);
    out.write_all(&script)?;
    Ok(())
}

/// Sets the process's exact LP engine from `--lp-engine` for `command`.
pub fn set_lp_engine(lp_engine: LpEngine, command: &Command) -> anyhow::Result<()> {
    // A sweep's results must not depend on the order its programs are solved in (a resumed or
    // merged run solves them in another), and the simplex's warm start depends on that order:
    // its degenerate programs' vertices, and the last digits of every optimum, follow the
    // basis it started from. So the sweep and the merge take clarabel, whose optimum is a
    // function of the program alone.
    let order_free = matches!(command, Command::Sweep(_) | Command::Merge(_));
    let engine = match (lp_engine, order_free) {
        (LpEngine::Simplex, true) => {
            return Err(InputError::flag(
                "--lp-engine",
                "simplex",
                "a sweep's results must not depend on the order a resumed or merged run solves its programs in; the warm-started simplex's do: use auto or clarabel",
            )
            .into());
        }
        (LpEngine::Auto, true) => LpEngine::Clarabel,
        (engine, _) => engine,
    };
    crate::optimise::lp::set_default_engine(engine.into());
    Ok(())
}

/// Runs one command; output goes to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    set_lp_engine(cli.lp_engine, &cli.command)?;
    match cli.command {
        Command::Mesh(args) => mesh::run(&args, out),
        Command::Aero(args) => aero::run(&args, out),
        Command::Field(args) => movables::run_field(&args, out),
        Command::Discretise(args) => movables::run_discretise(&args, out),
        Command::Trim(args) => trim::run_trim(&args, out),
        Command::Loads(args) => trim::run_loads(&args, out),
        Command::Modes(args) => modes::run(&args, out),
        Command::Gust(args) => gust::run(&args, out),
        Command::Gla(args) => gla::run(&args, out),
        Command::Flutter(args) => flutter::run(&args, out),
        Command::Divergence(args) => trim::run_divergence(&args, out),
        Command::Effectiveness(args) => trim::run_effectiveness(&args, out),
        Command::Optimise(args) => {
            let write_gla =
                |folder: &std::path::Path,
                 spec: &crate::optimise::spec::LoadedSpec,
                 result: &crate::optimise::study::StudyResult| {
                    gla::write_gla(folder, spec, result.setup.lattice(), &result.points).map(|_| ())
                };
            optimise::run(&args, &write_gla, out)
        }
        Command::Sweep(args) => sweep::run(&args, out),
        Command::Export(args) => merge::run_export(&args, out),
        Command::Merge(args) => merge::run_merge(&args, out),
        Command::Bench(args) => bench::run(&args, out),
        Command::Completions(args) => run_completions(&args, out),
        Command::Check(args) => check::run(&args, out),
        Command::Plot(args) => plot::run(&args, out),
        Command::Schema(args) => schema::run(&args, out),
    }
}

/// True when the error comes from bad input, which exits with code 2.
pub fn is_input_error(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| cause.is::<InputError>())
}

/// clap's usage error as one line, `command line: <message and tips> (see --help)`, without
/// the usage block: what the binary prints and the Python package raises.
pub fn usage_message(error: &clap::Error) -> String {
    let text = error.to_string();
    let mut message = String::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if line.is_empty() {
            continue;
        }
        if !message.is_empty() {
            message.push_str(if message.ends_with(':') { " " } else { "; " });
        }
        message.push_str(line.trim_start_matches("error: "));
    }
    format!("command line: {message} (see --help)")
}

/// Reads a model file and builds the lattice that the command asks for.
pub(crate) fn load_lattice(path: &Path, full: bool) -> Result<(Aircraft, Lattice), InputError> {
    let aircraft = Aircraft::from_file(path)?;
    let source = path.display().to_string();
    let lattice = Lattice::new(&aircraft, full).map_err(|e| e.into_input_error(&source))?;
    Ok((aircraft, lattice))
}

/// A singular influence matrix is the model's fault (coincident panels): an input error naming
/// the model file and the panels.
pub(crate) fn explain_aero(error: &crate::aero::AeroError, file: &str) -> Option<InputError> {
    use crate::aero::AeroError;
    match error {
        AeroError::Singular { closest, .. } | AeroError::NearSingular { closest, .. } => {
            let value = closest.map_or("(the lattice)".to_string(), |(a, b, _)| {
                format!("panels {a} and {b}")
            });
            Some(InputError::new(file, "surface", value, error.to_string()))
        }
        AeroError::OnDoubletEdge { receiver, sender } => Some(InputError::new(
            file,
            "surface",
            format!("panels {receiver} and {sender}"),
            error.to_string(),
        )),
        AeroError::Mach(_) => None,
    }
}

/// The SIMD level of the CPU screening: `DOWNWASH_SIMD`'s, or the best the CPU has. A name
/// that is not a level, or a level the CPU lacks, is bad input (exit code 2).
pub(crate) fn simd_level() -> Result<crate::backend::cpu::SimdLevel, InputError> {
    use crate::backend::cpu::simd::{SIMD_VARIABLE, SimdError};
    crate::backend::cpu::SimdLevel::from_env().map_err(|error| {
        let value = match &error {
            SimdError::Unknown { value } | SimdError::Unavailable { value, .. } => value.clone(),
        };
        let reason = match &error {
            SimdError::Unknown { .. } => {
                "not a SIMD level; use scalar, avx2, avx512 or neon".into()
            }
            SimdError::Unavailable { available, .. } => {
                format!("this CPU does not have it; it has {available}")
            }
        };
        InputError::new("environment", SIMD_VARIABLE, value, reason)
    })
}

/// The CPU backend the environment asks for: `DOWNWASH_CPU_SCREEN`'s method (`simplex`, the
/// default, or `pdhg`) at [`simd_level`]'s level. A method that is not one is bad input.
pub(crate) fn cpu_backend() -> Result<crate::backend::cpu::CpuBackend, InputError> {
    use crate::backend::cpu::{CpuBackend, CpuScreen, SCREEN_VARIABLE};
    let simd = simd_level()?;
    let screen = CpuScreen::from_env().map_err(|value| {
        InputError::new(
            "environment",
            SCREEN_VARIABLE,
            value,
            "not a CPU screening method; use simplex or pdhg".to_string(),
        )
    })?;
    Ok(CpuBackend { simd, screen })
}

/// A finite number from a flag, or an error naming the flag.
pub(crate) fn finite_flag(flag: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InputError::flag(flag, value, "must be a finite number"))
    }
}

/// A Mach number the steady VLM can take.
pub(crate) fn mach_flag(value: f64) -> Result<f64, InputError> {
    if (0.0..1.0).contains(&value) {
        Ok(value)
    } else {
        Err(InputError::flag(
            "--mach",
            value,
            "must be subsonic, 0 <= M < 1 (Prandtl-Glauert VLM)",
        ))
    }
}

/// An integer flag at least `min`, as a count or an index. Flags are read as signed so that a
/// negative value gets this one-line error rather than clap's usage text.
pub(crate) fn int_flag(flag: &str, value: i64, min: i64) -> Result<usize, InputError> {
    if value < min {
        return Err(InputError::flag(
            flag,
            value,
            format!("must be at least {min}"),
        ));
    }
    usize::try_from(value).map_err(|_| InputError::flag(flag, value, "too large"))
}

/// Checks, before any work, that `path` can be written: its folder exists and takes a file.
pub(crate) fn output_path(path: &Path, flag: &str) -> Result<(), InputError> {
    let refuse = |reason: String| InputError::new("command line", flag, path.display(), reason);
    if path.is_dir() {
        return Err(refuse("is a folder; give a file name".into()));
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !folder.is_dir() {
        return Err(refuse(format!(
            "the folder {} does not exist",
            folder.display()
        )));
    }
    let probe = folder.join(format!(".downwash-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| refuse(format!("cannot write into {}: {e}", folder.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The CSV at `path` with a header row, its cells trimmed, and that header; the file's name
/// (as errors give it) first.
pub(crate) fn open_csv(
    path: &Path,
) -> Result<(String, csv::Reader<std::fs::File>, csv::StringRecord), InputError> {
    let source = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| InputError::file(path, format!("cannot read: {e}")))?;
    let headers = reader
        .headers()
        .map_err(|e| InputError::new(&source, "header", "", e.to_string()))?
        .clone();
    Ok((source, reader, headers))
}

pub(crate) use crate::report::output::not_written;

pub(crate) use crate::report::output::finite_json;

/// Writes `text` to `path` (whole or not at all: through a temporary file in the same folder,
/// renamed into place), or to `out` when there is no path.
pub(crate) fn emit(
    path: Option<&PathBuf>,
    flag: &str,
    text: &str,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let Some(path) = path else {
        out.write_all(text.as_bytes())?;
        return Ok(());
    };
    let cannot = |e: std::io::Error| {
        InputError::new(
            "command line",
            flag,
            path.display(),
            format!("cannot write: {e}"),
        )
    };
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let temporary = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&temporary, text).map_err(cannot)?;
    std::fs::rename(&temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        cannot(e)
    })?;
    Ok(())
}

/// A failure of the gust envelope as the one-line error of the flight point and key at fault.
pub(crate) fn explain_gust_loads(
    error: crate::gust::envelope::GustLoadsError,
    model: &Path,
    pitch_inertia: Option<f64>,
) -> anyhow::Error {
    use crate::gust::envelope::GustLoadsError;
    let file = model.display().to_string();
    match error {
        GustLoadsError::Gust { source, .. } => {
            InputError::new(&file, "gust", "(missing)", source.to_string()).into()
        }
        GustLoadsError::Response {
            flight_point,
            source,
        } => explain_response(
            source,
            &file,
            &format!("flight_point[{}]", flight_point - 1),
            pitch_inertia,
        ),
        GustLoadsError::Trim(e) => trim::explain(e, model, None),
    }
}

pub(crate) fn explain_response(
    error: ResponseError,
    file: &str,
    point_key: &str,
    pitch_inertia: Option<f64>,
) -> anyhow::Error {
    let input = match &error {
        ResponseError::ZeroSpeed => Some(InputError::new(
            file,
            format!("{point_key}.mach"),
            0,
            error.to_string(),
        )),
        ResponseError::Modal(ModalError::NoPitchInertia) => Some(InputError::new(
            file,
            "mass.pitch_inertia",
            "(missing)",
            "the aircraft's pitch needs its pitch inertia about the CG [kg m^2]; or give --rigid heave",
        )),
        ResponseError::Modal(ModalError::NoRollInertia) => Some(InputError::new(
            file,
            "mass.roll_inertia",
            "(missing)",
            error.to_string(),
        )),
        ResponseError::Modal(ModalError::NoStructure) => Some(InputError::new(
            file,
            "structure",
            "(missing)",
            error.to_string(),
        )),
        ResponseError::Modal(ModalError::Modes(e)) => Some(match e {
            ModesError::RigidBody { .. } => InputError::new(
                file,
                "mass.pitch_inertia",
                pitch_inertia.unwrap_or(0.0),
                format!("the free aircraft's modes: {e}"),
            ),
            _ => InputError::new(
                file,
                "structure",
                "(modes)",
                format!("the free aircraft's modes: {e}"),
            ),
        }),
        ResponseError::Aero(e) => explain_aero(e, file).or_else(|| match e {
            crate::aero::AeroError::Mach(m) => Some(InputError::new(
                file,
                format!("{point_key}.mach"),
                m,
                "the doublet-lattice method is subsonic: Mach must be below 1",
            )),
            _ => None,
        }),
    };
    input.map_or_else(|| error.into(), Into::into)
}

//! The command line: clap definitions, turning flags and files into library calls, and the text
//! and JSON that users see. This is the only layer that prints; `main.rs` picks exit codes.
//!
//! Exit codes: 0 success, 2 bad input (an [`InputError`] anywhere in the error chain, or clap's
//! own usage errors), 1 anything else.

pub mod aero;
pub mod bench;
pub mod mesh;
pub mod movables;
pub mod trim;

use crate::aero::Lattice;
use crate::model::{Aircraft, InputError};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Debug, Parser)]
#[command(name = "downwash", version, about = "Continuous B-spline movables on flexible wings", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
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
    /// The static divergence dynamic pressure at a Mach number.
    Divergence(trim::DivergenceArgs),
    /// Control effectiveness along the span (paper Eq. 17).
    Effectiveness(trim::EffectivenessArgs),
    /// Measure the speed of a stage and print a table.
    Bench(bench::BenchArgs),
}

/// Runs one command; output goes to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match cli.command {
        Command::Mesh(args) => mesh::run(&args, out),
        Command::Aero(args) => aero::run(&args, out),
        Command::Field(args) => movables::run_field(&args, out),
        Command::Discretise(args) => movables::run_discretise(&args, out),
        Command::Trim(args) => trim::run_trim(&args, out),
        Command::Loads(args) => trim::run_loads(&args, out),
        Command::Divergence(args) => trim::run_divergence(&args, out),
        Command::Effectiveness(args) => trim::run_effectiveness(&args, out),
        Command::Bench(args) => bench::run(&args, out),
    }
}

/// True when the error comes from bad input, which exits with code 2.
pub fn is_input_error(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| cause.is::<InputError>())
}

/// Reads a model file and builds the lattice that the command asks for.
pub(crate) fn load_lattice(path: &Path, full: bool) -> Result<(Aircraft, Lattice), InputError> {
    let aircraft = Aircraft::from_file(path)?;
    let source = path.display().to_string();
    let lattice = Lattice::new(&aircraft, full).map_err(|e| e.into_input_error(&source))?;
    Ok((aircraft, lattice))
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

/// Writes `text` to `path`, or to `out` when there is no path.
pub(crate) fn emit(
    path: Option<&PathBuf>,
    text: &str,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    match path {
        Some(path) => std::fs::write(path, text).map_err(|e| {
            InputError::new(
                path.display().to_string(),
                "--out",
                path.display(),
                format!("cannot write: {e}"),
            )
        })?,
        None => out.write_all(text.as_bytes())?,
    }
    Ok(())
}

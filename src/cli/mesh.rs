//! `downwash mesh`: the lattice as JSON ([`crate::report::mesh`]), in the panel order the
//! solvers use.

use super::{emit, load_lattice};
use crate::report::mesh::lattice_json;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct MeshArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// Both halves, as the explicit full model is solved (default: the half model, y >= 0).
    #[arg(long)]
    pub full: bool,
    /// Write to this file instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &MeshArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    if let Some(path) = &args.out {
        super::output_path(path, "--out")?;
    }
    let (_, lattice) = load_lattice(&args.model, args.full)?;
    let mut text = super::finite_json(&lattice_json(&lattice), "mesh")?;
    text.push('\n');
    emit(args.out.as_ref(), "--out", &text, out)
}

//! `downwash mesh`: the lattice as JSON, in the panel order the solvers use.

use super::{emit, load_lattice};
use crate::aero::{Lattice, Side, Vec3};
use clap::Args;
use serde::Serialize;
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

#[derive(Serialize)]
struct MeshJson<'a> {
    model: crate::aero::LatticeModel,
    panels: Vec<PanelJson<'a>>,
}

#[derive(Serialize)]
struct PanelJson<'a> {
    surface: &'a str,
    side: Side,
    strip: usize,
    corners: [Vec3; 4],
    l: Vec3,
    j: Vec3,
    k: Vec3,
    normal: Vec3,
    area: f64,
    chord: f64,
}

pub fn lattice_json(lattice: &Lattice) -> serde_json::Value {
    let panels = lattice
        .panels
        .iter()
        .map(|p| PanelJson {
            surface: &lattice.surface_names[p.surface],
            side: p.side,
            strip: p.strip,
            corners: p.corners,
            l: p.l,
            j: p.j,
            k: p.k,
            normal: p.normal,
            area: p.area,
            chord: p.chord,
        })
        .collect();
    serde_json::to_value(MeshJson {
        model: lattice.model,
        panels,
    })
    .expect("a lattice is plain data")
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

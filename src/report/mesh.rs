//! What `downwash mesh` prints: the lattice as JSON, in the panel order the solvers use, every
//! panel with its surface, side, strip, corners, points (`l`, `j`, `k`), normal, area and chord.

use crate::aero::{Lattice, Side, Vec3};
use serde::Serialize;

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

/// The lattice as JSON.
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

//! Section loads at monitoring stations from the element internal forces.
//!
//! Stations: 31 per wing half at `eta = s / 31`, `s = 0..30`, on the elastic axis (the root is
//! the first; the tip, which carries nothing, is left out). The load at a station is the resultant
//! of everything outboard of it, transmitted through the element that contains the station: the
//! end forces at that element's outboard node, `f_b = (K_e u_e)_b`, with the moment carried to
//! the station. Because it comes from the elements, the strut's load path is in, and so is the
//! inertia relief of the beam's masses.
//!
//! Components, in the local beam frame (`y_b` along the beam, outboard; `z_b` up; `x_b = y_b x
//! z_b`, aft on the starboard wing): `Fz` the shear along `z_b` (positive for lift outboard),
//! `Mx` the bending moment about `x_b` (positive for lift outboard), `My` the torsion about the
//! spanwise axis, nose up positive on both wings (so the port wing's loads mirror the
//! starboard's in a symmetric manoeuvre).

use super::beam::{NODE_DOFS, Structure};
use crate::geometry::Side;
use faer::Mat;
use serde::Serialize;

/// Stations per wing half (the paper's 31 cross-sections).
pub const STATIONS_PER_HALF: usize = 31;

/// One monitoring station.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Station {
    pub side: Side,
    pub eta: f64,
    /// Spanwise position of the station's point on the elastic axis [m].
    pub y: f64,
}

/// Shear, bending and torsion at one station.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SectionLoad {
    pub fz: f64,
    pub mx: f64,
    pub my: f64,
}

/// The linear map from beam displacements to section loads.
#[derive(Debug, Clone)]
pub struct SectionLoadOperator {
    pub stations: Vec<Station>,
    /// Rows `3 s + c` for station `s`, component `c` (Fz, Mx, My); columns the DOFs.
    pub rows: Mat<f64>,
}

impl SectionLoadOperator {
    pub fn new(structure: &Structure) -> Self {
        let mut stations = Vec::new();
        let mut rows_data: Vec<[Vec<(usize, f64)>; 3]> = Vec::new();
        for beam in &structure.beams {
            for s in 0..STATIONS_PER_HALF {
                let eta = s as f64 / STATIONS_PER_HALF as f64;
                let index = beam
                    .elements
                    .iter()
                    .position(|e| eta < beam.eta[e.nodes[1]] - 1e-12)
                    .unwrap_or(beam.elements.len() - 1);
                let element = &beam.elements[index];
                let (a, b) = (beam.eta[element.nodes[0]], beam.eta[element.nodes[1]]);
                let point = beam.nodes[element.nodes[0]]
                    .lerp(beam.nodes[element.nodes[1]], (eta - a) / (b - a));
                let lever = beam.nodes[element.nodes[1]] - point;
                let axes = element.axes;
                let bending_axis = axes.e1.cross(axes.e3);
                let torsion_axis = axes.e1 * beam.side.parity();
                // Component c of a station load from the outboard end force (F, M):
                // Fz = F . e3, Mx = (M + lever x F) . bending_axis, My = (M + lever x F) . torsion_axis.
                // (lever x F) . a = F . (a x lever).
                let weights = |c: usize| -> ([f64; 3], [f64; 3]) {
                    match c {
                        0 => (axes.e3.into(), [0.0; 3]),
                        1 => (bending_axis.cross(lever).into(), bending_axis.into()),
                        _ => (torsion_axis.cross(lever).into(), torsion_axis.into()),
                    }
                };
                let entries = std::array::from_fn(|c| {
                    let (on_force, on_moment) = weights(c);
                    let mut row: Vec<(usize, f64)> = Vec::new();
                    for (j, node_j) in element.nodes.iter().enumerate() {
                        for comp in 0..NODE_DOFS {
                            let Some(dof) = beam.dof(*node_j, comp) else {
                                continue;
                            };
                            let col = NODE_DOFS * j + comp;
                            let value: f64 = (0..3)
                                .map(|i| {
                                    on_force[i] * element.stiffness[6 + i][col]
                                        + on_moment[i] * element.stiffness[9 + i][col]
                                })
                                .sum();
                            row.push((dof, value));
                        }
                    }
                    row
                });
                stations.push(Station {
                    side: beam.side,
                    eta,
                    y: point.y,
                });
                rows_data.push(entries);
            }
        }
        let mut rows = Mat::zeros(3 * stations.len(), structure.n_dof);
        for (s, entries) in rows_data.iter().enumerate() {
            for (c, row) in entries.iter().enumerate() {
                for &(dof, value) in row {
                    rows[(3 * s + c, dof)] += value;
                }
            }
        }
        Self { stations, rows }
    }

    /// Section loads for the displacements `u`.
    pub fn loads(&self, u: &[f64]) -> Vec<SectionLoad> {
        (0..self.stations.len())
            .map(|s| {
                let row = |c: usize| {
                    (0..u.len())
                        .map(|d| self.rows[(3 * s + c, d)] * u[d])
                        .sum::<f64>()
                };
                SectionLoad {
                    fz: row(0),
                    mx: row(1),
                    my: row(2),
                }
            })
            .collect()
    }
}

//! From pressure coefficients to forces: panel forces, resultants and coefficients, and the
//! spanwise lift distribution.
//!
//! Panel force at `l`: `P = q A dcp N` (DESIGN.md §4). Everything here is per unit dynamic
//! pressure (`q = 1`), so forces are in m^2 and moments in m^3 until the caller multiplies by
//! `q`. Lift is the body-z force (linear theory, as the aeroelastic model uses it): `CL = F_z /
//! S_ref`; `Cm` is the moment about +y (nose up positive, with x aft and z up) about the moment
//! point over `S_ref c_ref`. In the half model the mirror half is added as the image of every
//! panel: the same force mirrored for symmetric flow, its negative for antisymmetric flow.

use super::Symmetry;
use super::lattice::{Lattice, LatticeModel};
use crate::geometry::Side;
use crate::geometry::Vec3;
use crate::model::Reference;
use serde::Serialize;

/// Force and moment of the whole aircraft per unit dynamic pressure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Resultants {
    pub force: Vec3,
    pub moment: Vec3,
}

/// Force on each panel at its load point, per unit dynamic pressure: `A dcp N`.
pub fn panel_forces(lattice: &Lattice, dcp: &[f64]) -> Vec<Vec3> {
    lattice
        .panels
        .iter()
        .zip(dcp)
        .map(|(p, &c)| p.normal * (p.area * c))
        .collect()
}

/// Total force and moment about `moment_point` over both halves of the aircraft.
pub fn resultants(
    lattice: &Lattice,
    dcp: &[f64],
    moment_point: Vec3,
    symmetry: Symmetry,
) -> Resultants {
    let image_sign = match (lattice.model, symmetry) {
        (LatticeModel::Full, _) => None,
        (LatticeModel::Half, Symmetry::Symmetric) => Some(1.0),
        (LatticeModel::Half, Symmetry::Antisymmetric) => Some(-1.0),
    };
    let mut total = Resultants::default();
    let mut add = |point: Vec3, force: Vec3| {
        total.force = total.force + force;
        total.moment = total.moment + (point - moment_point).cross(force);
    };
    for (panel, force) in lattice.panels.iter().zip(panel_forces(lattice, dcp)) {
        add(panel.l, force);
        if let Some(sign) = image_sign {
            add(panel.l.mirrored(), force.mirrored() * sign);
        }
    }
    total
}

/// Lift and pitching-moment coefficients and the centre of pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coefficients {
    #[serde(rename = "CL")]
    pub cl: f64,
    #[serde(rename = "Cm")]
    pub cm: f64,
    /// Chordwise centre of pressure [m]: `x_ref - Cm c_ref / CL`; `None` (JSON `null`) where
    /// `CL = 0` and there is none.
    pub x_cp: Option<f64>,
}

pub fn coefficients(resultants: &Resultants, reference: &Reference) -> Coefficients {
    let cl = resultants.force.z / reference.area;
    let cm = resultants.moment.y / (reference.area * reference.chord);
    let x_cp = (cl != 0.0).then(|| reference.moment_point[0] - cm * reference.chord / cl);
    Coefficients { cl, cm, x_cp }
}

/// Lift of one chordwise strip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StripLoad {
    pub surface: String,
    pub side: Side,
    /// Mid-span of the strip [m].
    pub y: f64,
    /// Local lift coefficient: lift per unit span over `q c`.
    pub cl: f64,
    /// `c_l c / c_ref`, the span loading.
    pub cl_c_cref: f64,
}

/// The spanwise lift distribution, one entry per strip of the lattice, in lattice order.
pub fn span_loads(lattice: &Lattice, dcp: &[f64], reference: &Reference) -> Vec<StripLoad> {
    lattice
        .strips
        .iter()
        .map(|strip| {
            let lift: f64 = strip
                .panels
                .clone()
                .map(|i| {
                    let p = &lattice.panels[i];
                    p.area * dcp[i] * p.normal.z
                })
                .sum();
            let cl_c = lift / strip.width;
            StripLoad {
                surface: lattice.surface_names[strip.surface].clone(),
                side: strip.side,
                y: strip.y,
                cl: cl_c / strip.chord,
                cl_c_cref: cl_c / reference.chord,
            }
        })
        .collect()
}

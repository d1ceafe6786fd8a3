//! Control effectiveness along the span (paper Eq. 17, Fig. 14): for a downwash increment on the
//! movable part (aft `chord_fraction` of the chord) of one spanwise strip of the structural
//! surface at a time, the ratio of the flexible to the rigid change of the aircraft's lift,
//! `epsilon = (dL/dw)_flex / (dL/dw)_rigid`, at fixed angle of attack (untrimmed). Negative values
//! mean control reversal.

use super::operator::FlexibleOperator;
use crate::aero::Lattice;
use crate::geometry::Side;
use faer::Mat;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct Effectiveness {
    /// Mid-span of each strip [m].
    pub y: Vec<f64>,
    pub epsilon: Vec<f64>,
    /// Lift change per unit downwash on the strip, flexible and rigid [N].
    pub lift_flexible_n: Vec<f64>,
    pub lift_rigid_n: Vec<f64>,
}

/// Effectiveness for every starboard strip of the surface `surface`.
pub fn control_effectiveness(
    lattice: &Lattice,
    operator: &FlexibleOperator,
    surface: usize,
    chord_fraction: f64,
) -> Effectiveness {
    let strips: Vec<_> = lattice
        .strips
        .iter()
        .filter(|s| s.surface == surface && s.side == Side::Right)
        .collect();
    let n = lattice.len();
    let mut w = Mat::zeros(n, strips.len());
    for (column, strip) in strips.iter().enumerate() {
        for i in strip.panels.clone() {
            w[(i, column)] = lattice.panels[i].coverage([0.0, 1.0], [1.0 - chord_fraction, 1.0]);
        }
    }
    let flexible = operator.respond(
        w.as_ref(),
        Mat::zeros(operator.n_dof(), strips.len()).as_ref(),
    );
    let mut rigid = w.clone();
    operator.vlm.dcp_in_place(rigid.as_mut(), faer::Par::Seq);
    let lift = |dcp: &Mat<f64>, column: usize| -> f64 {
        let per_half: f64 = lattice
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| p.area * p.normal.z * dcp[(i, column)])
            .sum();
        let halves = if lattice.model == crate::aero::LatticeModel::Half {
            2.0
        } else {
            1.0
        };
        halves * per_half * operator.q_pa
    };
    let lift_flexible_n: Vec<f64> = (0..strips.len()).map(|c| lift(&flexible.dcp, c)).collect();
    let lift_rigid_n: Vec<f64> = (0..strips.len()).map(|c| lift(&rigid, c)).collect();
    Effectiveness {
        y: strips.iter().map(|s| s.y).collect(),
        epsilon: lift_flexible_n
            .iter()
            .zip(&lift_rigid_n)
            .map(|(f, r)| f / r)
            .collect(),
        lift_flexible_n,
        lift_rigid_n,
    }
}

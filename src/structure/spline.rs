//! The spline between points of the aerodynamic lattice and the beam: rigid arms.
//!
//! A point is projected on the elastic axis of its side's beam; the projection moves with the
//! linear interpolation of the two nodes' translations and rotations, and the point with it
//! through a rigid arm: `u_p = u(s) + theta(s) x (r_p - r(s))`, rotation `theta(s)`. Forces go back
//! by the transpose of the same map, so the work of the aerodynamic forces on the point motions
//! equals the work of the transferred forces on the beam DOFs (virtual work is conserved).

use super::beam::{NODE_DOFS, Structure};
use crate::geometry::{Side, Vec3};

/// Where a point hangs on the structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    pub beam: usize,
    pub element: usize,
    /// Position along the element, 0 at its inboard node, 1 at its outboard node.
    pub t: f64,
    /// From the projection on the elastic axis to the point.
    pub arm: Vec3,
}

/// The motion of an attached point per unit value of one DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    pub dof: usize,
    /// Translation of the point.
    pub translation: Vec3,
    /// Rotation of the point (of the rigid arm).
    pub rotation: Vec3,
}

impl Structure {
    /// Attaches `point` to the beam on `side`; `None` when that side has no beam.
    pub fn attach(&self, point: Vec3, side: Side) -> Option<Attachment> {
        let beam_index = self.beams.iter().position(|b| b.side == side)?;
        let beam = &self.beams[beam_index];
        let candidates = beam.elements.iter().enumerate().map(|(index, element)| {
            let a = beam.nodes[element.nodes[0]];
            let t = (point - a).dot(element.axes.e1) / element.length;
            // Distance outside [0, 1] ranks the elements; inside, all rank equal and the first wins.
            let outside = if t < 0.0 {
                -t
            } else if t > 1.0 {
                t - 1.0
            } else {
                0.0
            };
            (index, t.clamp(0.0, 1.0), outside)
        });
        let (element, t, _) =
            candidates.fold(
                (0, 0.0, f64::INFINITY),
                |best, c| if c.2 < best.2 { c } else { best },
            );
        let e = &beam.elements[element];
        let on_axis = beam.nodes[e.nodes[0]].lerp(beam.nodes[e.nodes[1]], t);
        Some(Attachment {
            beam: beam_index,
            element,
            t,
            arm: point - on_axis,
        })
    }

    /// The point's motion per unit DOF, for every DOF that moves it (at most 12).
    pub fn couplings(&self, attachment: &Attachment) -> Vec<Coupling> {
        let beam = &self.beams[attachment.beam];
        let element = &beam.elements[attachment.element];
        let weights = [1.0 - attachment.t, attachment.t];
        let mut out = Vec::with_capacity(2 * NODE_DOFS);
        for (node, weight) in element.nodes.iter().zip(weights) {
            for component in 0..NODE_DOFS {
                let Some(dof) = beam.dof(*node, component) else {
                    continue;
                };
                let coupling = if component < 3 {
                    Coupling {
                        dof,
                        translation: Vec3::unit(component) * weight,
                        rotation: Vec3::default(),
                    }
                } else {
                    let axis = Vec3::unit(component - 3) * weight;
                    Coupling {
                        dof,
                        translation: axis.cross(attachment.arm),
                        rotation: axis,
                    }
                };
                out.push(coupling);
            }
        }
        out
    }

    /// Translation and rotation of an attached point for the displacements `u`.
    pub fn point_motion(&self, attachment: &Attachment, u: &[f64]) -> (Vec3, Vec3) {
        self.couplings(attachment)
            .iter()
            .fold((Vec3::default(), Vec3::default()), |(t, r), c| {
                (t + c.translation * u[c.dof], r + c.rotation * u[c.dof])
            })
    }

    /// Nodal forces (global DOF vector) equivalent to `force` acting at an attached point.
    pub fn add_point_force(&self, attachment: &Attachment, force: Vec3, nodal: &mut [f64]) {
        for c in self.couplings(attachment) {
            nodal[c.dof] += c.translation.dot(force);
        }
    }
}

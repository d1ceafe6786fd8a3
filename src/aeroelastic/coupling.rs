//! The coupling matrices between the lattice and the beam (paper Eq. 3's `w_uf` and `S_kj`).
//!
//! `rotation_to_downwash` (`D_jk T` in DESIGN.md §4): the steady downwash at panel `j` from the
//! structural displacements, `w_j = theta_k . (N_j x x̂)`, the rotation of the panel's k point
//! seen by the free stream (a nose-up rotation gives positive w). `force_to_nodes` (`T' S`): the
//! nodal forces per unit `dcp_j` at unit dynamic pressure, the transpose of the rigid-arm motion of
//! the load point `l_j` applied to the panel force `A_j N_j`. Panels of surfaces other than the
//! structural one (the tail) are rigid and have zero rows and columns. The section loads of the
//! same panel forces, clamped root node included, come from [`Coupling::pressure_to_sections`].

use crate::aero::Lattice;
use crate::geometry::Vec3;
use crate::structure::{Attachment, SectionLoadOperator, Structure};
use faer::Mat;

#[derive(Debug, Clone)]
pub struct Coupling {
    /// `n_panels x n_dof`.
    pub rotation_to_downwash: Mat<f64>,
    /// `n_dof x n_panels`.
    pub force_to_nodes: Mat<f64>,
    /// Where each structural panel's load point hangs on the beam: `(panel, attachment)`.
    pub load_points: Vec<(usize, Attachment)>,
}

impl Coupling {
    pub fn new(lattice: &Lattice, structure: &Structure) -> Self {
        let (n_a, n_s) = (lattice.len(), structure.n_dof);
        let mut coupling = Self {
            rotation_to_downwash: Mat::zeros(n_a, n_s),
            force_to_nodes: Mat::zeros(n_s, n_a),
            load_points: Vec::new(),
        };
        let Some(surface) = lattice
            .surface_names
            .iter()
            .position(|n| *n == structure.surface)
        else {
            return coupling;
        };
        let x_hat = Vec3::new(1.0, 0.0, 0.0);
        for (j, panel) in lattice
            .panels
            .iter()
            .enumerate()
            .filter(|(_, p)| p.surface == surface)
        {
            let Some(at_k) = structure.attach(panel.k, panel.side) else {
                continue;
            };
            let slope = panel.normal.cross(x_hat);
            for c in structure.couplings(&at_k) {
                coupling.rotation_to_downwash[(j, c.dof)] += c.rotation.dot(slope);
            }
            let at_l = structure
                .attach(panel.l, panel.side)
                .expect("same side as k");
            let force = panel.normal * panel.area;
            for c in structure.couplings(&at_l) {
                coupling.force_to_nodes[(c.dof, j)] += c.translation.dot(force);
            }
            coupling.load_points.push((j, at_l));
        }
        coupling
    }

    /// `3 n_stations x n_panels`: the section loads of each panel's force `A_j N_j` (unit `dcp`,
    /// unit dynamic pressure) at its load point, through the same spline as `force_to_nodes`.
    pub fn pressure_to_sections(
        &self,
        lattice: &Lattice,
        structure: &Structure,
        sections: &SectionLoadOperator,
    ) -> Mat<f64> {
        let mut map = Mat::zeros(sections.n_rows(), lattice.len());
        let mut rows = vec![0.0; sections.n_rows()];
        for (j, attachment) in &self.load_points {
            let panel = &lattice.panels[*j];
            rows.iter_mut().for_each(|r| *r = 0.0);
            sections.add_point_force(structure, attachment, panel.normal * panel.area, &mut rows);
            for (r, value) in rows.iter().enumerate() {
                map[(r, *j)] = *value;
            }
        }
        map
    }
}

//! Structural dynamics of the wing's beam: the consistent mass matrix and the normal modes of
//! the wing clamped at its root (issue 20, §3; the gust response builds on them).
//!
//! **Mass.** Each frame element contributes its consistent mass matrix
//! ([`super::frame::local_mass`]): `mass_per_length` on the translations (linear shape
//! functions along the element, the Hermite cubics of the stiffness across it),
//! `torsion_inertia_per_length` (about the elastic axis) on the twist, and `cg_offset` (the
//! centre of gravity aft of the elastic axis) coupling plunge and twist. The strut is a massless
//! bar; the root node's share belongs to the fuselage. The lumped nodal masses that the static
//! trim uses for its inertia loads stay as they are: both give the beam's mass, and the
//! consistent matrix is what converges to the continuous beam's frequencies.
//!
//! **Modes.** `K phi = omega^2 M phi`. `K` (clamped root, strut) is positive definite, `M` only
//! semi-definite (a model without torsional inertia has massless twist), so the problem is
//! solved through `K = L L'`: `A = L^-1 M L^-T` is symmetric, its eigenvalues are
//! `1 / omega^2` and its vectors `v` give `phi = L^-T v`. Massless directions have eigenvalue
//! 0: no finite frequency, and they are left out. Modes are scaled to unit generalised mass
//! (`phi' M phi = 1`) with the largest translation positive.
//!
//! **Not yet** (issue 20, §3): the free aircraft (the fuselage and tail as a rigid body with
//! mass, CG and pitch inertia, for the plunge and pitch modes). Until then only the clamped wing has
//! modes, and `downwash modes` says so when `--clamped` is left out.

use super::beam::{NODE_DOFS, Structure, assemble};
use super::frame::{local_mass, to_global};
use faer::Mat;

/// One normal mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    pub frequency_hz: f64,
    /// The free DOFs' amplitudes (global DOF order), unit generalised mass.
    pub shape: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    #[error("the clamped structure's stiffness is not positive definite")]
    Stiffness,
    #[error("the structure has no mass: every station's mass_per_length is 0")]
    NoMass,
    #[error("the eigenvalue solver did not converge")]
    Solver,
}

impl Structure {
    /// The consistent mass matrix of the free DOFs (module docs).
    pub fn mass_matrix(&self) -> Mat<f64> {
        assemble(&self.beams, self.n_dof, |e| {
            to_global(
                &local_mass(
                    e.length,
                    e.mass_per_length,
                    e.torsion_inertia_per_length,
                    // The offset is aft (+x); local_mass takes it along -e2.
                    -e.cg_offset * e.axes.e2.x,
                ),
                &e.axes,
            )
        })
    }

    /// The lowest `count` normal modes with a finite frequency, ascending.
    pub fn clamped_modes(&self, count: usize) -> Result<Vec<Mode>, ModesError> {
        let mass = self.mass_matrix();
        let n = self.n_dof;
        let llt = self
            .stiffness
            .llt(faer::Side::Lower)
            .map_err(|_| ModesError::Stiffness)?;
        let l = llt.L().to_owned();
        // A = L^-1 M L^-T: X = L^-1 M, then A = L^-1 X'.
        let mut x = mass.clone();
        l.solve_lower_triangular_in_place(x.as_mut());
        let mut a = x.transpose().to_owned();
        l.solve_lower_triangular_in_place(a.as_mut());
        let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        let eigen = a
            .self_adjoint_eigen(faer::Side::Lower)
            .map_err(|_| ModesError::Solver)?;
        let values = eigen.S().column_vector();
        let largest = (0..n).map(|i| values[i]).fold(0.0_f64, f64::max);
        if largest <= 0.0 {
            return Err(ModesError::NoMass);
        }
        let mut modes = Vec::new();
        // Eigenvalues ascend, so the lowest frequencies come last.
        for i in (0..n).rev() {
            let lambda = values[i];
            if lambda <= 1e-12 * largest || modes.len() == count {
                break;
            }
            let mut phi = eigen.U().col(i).to_owned().as_mat().to_owned();
            l.transpose().solve_upper_triangular_in_place(phi.as_mut());
            let shape: Vec<f64> = (0..n).map(|k| phi[(k, 0)]).collect();
            let generalised: f64 = (0..n)
                .map(|r| shape[r] * (0..n).map(|c| mass[(r, c)] * shape[c]).sum::<f64>())
                .sum();
            let peak = self
                .translations(&shape)
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(1.0);
            let scale = peak.signum() / generalised.sqrt();
            modes.push(Mode {
                frequency_hz: 1.0 / (lambda.sqrt() * std::f64::consts::TAU),
                shape: shape.iter().map(|v| v * scale).collect(),
            });
        }
        Ok(modes)
    }

    /// Every translation entry of a shape (components 0..3 of each node).
    fn translations<'a>(&self, shape: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        shape
            .iter()
            .enumerate()
            .filter(|(k, _)| k % NODE_DOFS < 3)
            .map(|(_, v)| *v)
    }
}

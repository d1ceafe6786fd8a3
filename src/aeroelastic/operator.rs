//! The flexible operator of one flight point (Mach, q) and symmetry (DESIGN.md §4):
//!
//! `(K - q T' S Q D T) u = q T' S Q w + F`,  `dcp = Q (w + D T u)`,
//!
//! with `Q = Qjj` the steady VLM, `D T` the coupling `rotation_to_downwash`, `T' S`
//! `force_to_nodes`, and `F` structural loads (inertia). The aeroelastic stiffness is factored
//! once; every response is then two triangular solves on the aerodynamic side and one on the
//! structural side. Divergence: the smallest `q > 0` that makes `K - q K_a` singular, from the
//! real positive eigenvalues `lambda` of `K^-1 K_a` (`q_D = 1 / lambda_max`); a flight point at or
//! beyond it is refused.
//!
//! Without coupling (`--rigid`) the aerodynamics ignore the deformation (`dcp = Q w`) while the
//! structure still deforms under the loads, so section loads of the rigid aircraft come out of
//! the same elements.

use super::AeroelasticError;
use super::coupling::Coupling;
use crate::aero::SteadyVlm;
use crate::structure::Structure;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Mat, MatRef, Par};

/// `Qjj D T`, `n_panels x n_dof`, per flight Mach number and symmetry.
pub fn pressure_per_displacement(vlm: &SteadyVlm, coupling: &Coupling) -> Mat<f64> {
    let mut qw = coupling.rotation_to_downwash.clone();
    vlm.dcp_in_place(qw.as_mut(), crate::aero::faer_par());
    qw
}

/// The divergence dynamic pressure [Pa] for an aerodynamic stiffness per unit q, `K_a = T' S Q D
/// T`, or `None` when no real positive eigenvalue exists (no static divergence).
pub fn divergence_q(
    structure: &Structure,
    aero_stiffness: MatRef<'_, f64>,
) -> Result<Option<f64>, AeroelasticError> {
    let llt = structure
        .stiffness
        .llt(faer::Side::Lower)
        .map_err(|_| AeroelasticError::Structure)?;
    let m = llt.solve(aero_stiffness);
    let eigenvalues = m.eigenvalues().map_err(|_| AeroelasticError::Eigen)?;
    let largest = eigenvalues
        .iter()
        .filter(|l| l.re > 0.0 && l.im.abs() <= 1e-9 * l.re.max(1e-300))
        .map(|l| l.re)
        .fold(0.0_f64, f64::max);
    Ok((largest > 0.0).then(|| 1.0 / largest))
}

/// A factored flexible operator.
pub struct FlexibleOperator {
    pub mach: f64,
    pub q_pa: f64,
    pub vlm: SteadyVlm,
    flexible: Option<FlexiblePart>,
}

struct FlexiblePart {
    /// `Qjj D T` when the aerodynamics feel the deformation, else `None`.
    qw: Option<Mat<f64>>,
    force_to_nodes: Mat<f64>,
    stiffness: PartialPivLu<f64>,
    n_dof: usize,
}

/// Pressures and displacements of a batch of load cases (one per column).
#[derive(Debug, Clone)]
pub struct Response {
    /// `n_panels x cases`.
    pub dcp: Mat<f64>,
    /// `n_dof x cases` (zero rows when there is no structure).
    pub u: Mat<f64>,
}

impl FlexibleOperator {
    /// A rigid aircraft: pressures only.
    pub fn rigid(vlm: SteadyVlm, q_pa: f64) -> Self {
        Self {
            mach: vlm.mach,
            q_pa,
            vlm,
            flexible: None,
        }
    }

    /// The operator at dynamic pressure `q_pa`; `coupled = false` keeps the aerodynamics rigid
    /// while the structure deforms. Refuses `q_pa` at or past divergence.
    pub fn new(
        vlm: SteadyVlm,
        structure: &Structure,
        coupling: &Coupling,
        q_pa: f64,
        coupled: bool,
    ) -> Result<Self, AeroelasticError> {
        let mut k = structure.stiffness.clone();
        let qw = if coupled {
            let qw = pressure_per_displacement(&vlm, coupling);
            let aero_stiffness = &coupling.force_to_nodes * &qw;
            if let Some(q_divergence) = divergence_q(structure, aero_stiffness.as_ref())? {
                if q_pa >= q_divergence {
                    return Err(AeroelasticError::Divergence {
                        q_pa,
                        q_divergence_pa: q_divergence,
                        mach: vlm.mach,
                    });
                }
                if q_pa >= super::NEAR_DIVERGENCE * q_divergence {
                    return Err(AeroelasticError::NearDivergence {
                        q_pa,
                        q_divergence_pa: q_divergence,
                        mach: vlm.mach,
                        amplification: 1.0 / (1.0 - q_pa / q_divergence),
                    });
                }
            }
            k -= &aero_stiffness * q_pa;
            Some(qw)
        } else {
            None
        };
        let flexible = FlexiblePart {
            qw,
            force_to_nodes: coupling.force_to_nodes.clone(),
            stiffness: k.partial_piv_lu(),
            n_dof: structure.n_dof,
        };
        Ok(Self {
            mach: vlm.mach,
            q_pa,
            vlm,
            flexible: Some(flexible),
        })
    }

    pub fn n_dof(&self) -> usize {
        self.flexible.as_ref().map_or(0, |f| f.n_dof)
    }

    /// Responses to downwash columns `w` (`n_panels x cases`) and structural load columns
    /// `loads` (`n_dof x cases`, ignored without structure).
    pub fn respond(&self, w: MatRef<'_, f64>, loads: MatRef<'_, f64>) -> Response {
        let mut dcp = w.to_owned();
        self.vlm.dcp_in_place(dcp.as_mut(), Par::Seq);
        let Some(flex) = &self.flexible else {
            return Response {
                u: Mat::zeros(0, w.ncols()),
                dcp,
            };
        };
        let mut rhs = &flex.force_to_nodes * &dcp * self.q_pa;
        rhs += loads;
        let u = flex.stiffness.solve(&rhs);
        if let Some(qw) = &flex.qw {
            dcp += qw * &u;
        }
        Response { dcp, u }
    }
}

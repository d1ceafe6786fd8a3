//! From an LP solution back to the physical state. Only the nets are taken from the LP: alpha
//! and eta are re-solved from the 2 x 2 trim and p from the rolling-moment balance of the nets,
//! and the hinge and root bending moments are evaluated on the affine model (not read off the
//! epigraph variables). So what is reported is the exactly trimmed state of the nets, which is
//! what `downwash trim` reproduces; the LP's own trim variables satisfy its equality rows only
//! to the solver's tolerance, and a hinge moment nulled by a reflex amplifies that.

use super::affine::{AffineModel, ROLL};
use super::problem::{HqIndex, MLA_WINGS, MlaIndex, trim_symmetric};

/// The trimmed 1 g roll of an HQ optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct HqState {
    pub alpha: f64,
    pub eta: f64,
    pub p: f64,
    pub flap: Vec<f64>,
    pub aileron: Vec<f64>,
    /// `M_beta,roll`: `sum |M_strip|` over both wings [N m].
    pub hinge_nm: f64,
    /// Mx at the starboard root [N m].
    pub rbm_nm: f64,
    /// Strip hinge moments `(y, M)`, starboard then port (negative y).
    pub strips: Vec<(f64, f64)>,
}

/// The trimmed pull-up of an MLA optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct MlaState {
    pub alpha: f64,
    pub eta: f64,
    pub net: Vec<f64>,
    /// `M_beta,MLA`: `sum |M_strip|` over the starboard wing [N m].
    pub hinge_nm: f64,
    pub rbm_nm: f64,
    /// `|RBM| / |RBM_clean|`.
    pub rbm_ratio: f64,
}

pub fn hq_state(model: &AffineModel, index: &HqIndex, x: &[f64]) -> HqState {
    let flap = index.flap.values(x);
    let aileron = index.aileron.values(x);
    let (alpha, eta) = trim_symmetric(model, 1.0, &flap).unwrap_or((x[index.alpha], x[index.eta]));
    let a = &model.antisymmetric;
    let roll: f64 = aileron
        .iter()
        .enumerate()
        .map(|(c, w)| a[(ROLL, 1 + c)] * w)
        .sum();
    let p = if a[(ROLL, 0)] != 0.0 {
        -roll / a[(ROLL, 0)]
    } else {
        x[index.p]
    };
    let symmetric = model.evaluate_symmetric(1.0, alpha, eta, &flap);
    let antisymmetric = model.evaluate_antisymmetric(p, &aileron);
    let mut strips = Vec::with_capacity(2 * model.strips.len());
    for parity in [1.0, -1.0] {
        for (j, strip) in model.strips.iter().enumerate() {
            let r = model.strip_row(j);
            strips.push((parity * strip.y, symmetric[r] + parity * antisymmetric[r]));
        }
    }
    let r = model.rbm_row();
    HqState {
        alpha,
        eta,
        p,
        hinge_nm: strips.iter().map(|(_, m)| m.abs()).sum(),
        rbm_nm: symmetric[r] + antisymmetric[r],
        strips,
        flap,
        aileron,
    }
}

pub fn mla_state(
    model: &AffineModel,
    n_z: f64,
    index: &MlaIndex,
    x: &[f64],
    rbm_clean_nm: f64,
) -> MlaState {
    let net = index.net.values(x);
    let (alpha, eta) = trim_symmetric(model, n_z, &net).unwrap_or((x[index.alpha], x[index.eta]));
    let out = model.evaluate_symmetric(n_z, alpha, eta, &net);
    let rbm_nm = out[model.rbm_row()];
    MlaState {
        alpha,
        eta,
        hinge_nm: MLA_WINGS
            * (0..model.strips.len())
                .map(|j| out[model.strip_row(j)].abs())
                .sum::<f64>(),
        rbm_nm,
        rbm_ratio: rbm_nm.abs() / rbm_clean_nm,
        net,
    }
}

//! Assembly of the steady aerodynamic influence matrix.
//!
//! `D[i][j]` is the normalwash at collocation point `j_i` induced by a unit circulation on
//! panel `j`'s horseshoe; in the half model it includes the mirror image of that horseshoe,
//! added for symmetric and subtracted for antisymmetric flow. What is assembled is
//! `A = D diag(c / 2)`, so that the flow-tangency condition `D Gamma + U w = 0` with
//! `Gamma = dcp U c / 2` reads `A dcp = -w`: `Qjj = -A^-1` (DESIGN.md §4, paper Eq. 2).
//!
//! Compressibility follows Prandtl-Glauert (Göthert's rule): the geometry is stretched to
//! `x / beta` and solved as incompressible, with the physical panel chord in `Gamma = dcp U c / 2`,
//! which gives the `1 / beta` of the pressures implicitly. This is also PanelAero's convention.
//! The normalwash of a perturbation velocity `(u', v, w)` computed in stretched coordinates is
//! `n_x u' / beta + n_y v + n_z w`, since `u = u' / beta`.
//!
//! The matrix is column-major and filled column by column in parallel (one column is one
//! horseshoe), in the one buffer that the LU factorisation then overwrites.

use super::lattice::{Lattice, LatticeModel};
use super::vortex::horseshoe;
use super::{AeroError, Symmetry};
use crate::geometry::Vec3;
use rayon::prelude::*;

/// `1 / beta` for a subsonic Mach number, or an error.
pub fn inverse_beta(mach: f64) -> Result<f64, AeroError> {
    if !(0.0..1.0).contains(&mach) {
        return Err(AeroError::Mach(mach));
    }
    Ok(1.0 / (1.0 - mach * mach).sqrt())
}

struct Receiver {
    point: Vec3,
    /// The normal with its x component divided by beta (see the module docs).
    weights: Vec3,
}

struct Source {
    a: Vec3,
    b: Vec3,
    half_chord: f64,
}

/// Fills `out` (column-major, `n x n`) with `A = D diag(c / 2)`.
pub fn assemble_into(
    lattice: &Lattice,
    mach: f64,
    symmetry: Symmetry,
    out: &mut [f64],
) -> Result<(), AeroError> {
    let n = lattice.len();
    assert_eq!(out.len(), n * n, "influence buffer must be n x n");
    let inv_beta = inverse_beta(mach)?;
    let receivers: Vec<Receiver> = lattice
        .panels
        .iter()
        .map(|p| Receiver {
            point: p.j.stretched(inv_beta),
            weights: Vec3::new(p.normal.x * inv_beta, p.normal.y, p.normal.z),
        })
        .collect();
    let sources: Vec<Source> = lattice
        .panels
        .iter()
        .map(|p| Source {
            a: p.vortex[0].stretched(inv_beta),
            b: p.vortex[1].stretched(inv_beta),
            half_chord: 0.5 * p.chord,
        })
        .collect();
    let image_sign = match (lattice.model, symmetry) {
        (LatticeModel::Full, _) => None,
        (LatticeModel::Half, Symmetry::Symmetric) => Some(1.0),
        (LatticeModel::Half, Symmetry::Antisymmetric) => Some(-1.0),
    };
    out.par_chunks_mut(n)
        .zip(sources.par_iter())
        .for_each(|(column, source)| {
            // The image of a horseshoe a -> b is mirror(b) -> mirror(a): the port twin of the panel
            // with the same lift direction for the same circulation.
            let (image_a, image_b) = (source.b.mirrored(), source.a.mirrored());
            for (entry, receiver) in column.iter_mut().zip(&receivers) {
                let mut velocity = horseshoe(receiver.point, source.a, source.b);
                if let Some(sign) = image_sign {
                    velocity = velocity + horseshoe(receiver.point, image_a, image_b) * sign;
                }
                *entry = velocity.dot(receiver.weights) * source.half_chord;
            }
        });
    Ok(())
}

/// `D` itself (normalwash per unit circulation), column-major; for tests and diagnostics.
pub fn normalwash_influence(
    lattice: &Lattice,
    mach: f64,
    symmetry: Symmetry,
) -> Result<Vec<f64>, AeroError> {
    let n = lattice.len();
    let mut matrix = vec![0.0; n * n];
    assemble_into(lattice, mach, symmetry, &mut matrix)?;
    for (column, panel) in matrix.chunks_mut(n).zip(&lattice.panels) {
        let scale = 2.0 / panel.chord;
        column.iter_mut().for_each(|v| *v *= scale);
    }
    Ok(matrix)
}

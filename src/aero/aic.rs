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
//! horseshoe), in the one buffer that the LU factorisation then overwrites. Within a column the
//! receivers go a SIMD vector at a time (pulp's runtime dispatch: AVX-512, AVX2, NEON or
//! scalar), with the same operations as the scalar Biot-Savart functions and no fused
//! multiply-adds, so the matrix is bit for bit the same at every SIMD width.

use super::lattice::{Lattice, LatticeModel};
use super::vortex::{Lanes, horseshoe_lanes};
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
    let receivers = ReceiverLanes::new(&receivers);
    let arch = pulp::Arch::new();
    out.par_chunks_mut(n)
        .zip(sources.par_iter())
        .for_each(|(column, source)| {
            arch.dispatch(Column {
                receivers: &receivers,
                source,
                image_sign,
                column,
            })
        });
    Ok(())
}

/// The receivers coordinate by coordinate, for whole SIMD vectors of them.
struct ReceiverLanes {
    point: [Vec<f64>; 3],
    weights: [Vec<f64>; 3],
}

impl ReceiverLanes {
    fn new(receivers: &[Receiver]) -> Self {
        let coordinate = |f: &dyn Fn(&Receiver) -> f64| receivers.iter().map(f).collect();
        Self {
            point: [
                coordinate(&|r| r.point.x),
                coordinate(&|r| r.point.y),
                coordinate(&|r| r.point.z),
            ],
            weights: [
                coordinate(&|r| r.weights.x),
                coordinate(&|r| r.weights.y),
                coordinate(&|r| r.weights.z),
            ],
        }
    }
}

/// One column of `A`: one source's horseshoe (and its image) at every receiver, a SIMD vector
/// of receivers at a time ([`horseshoe_lanes`], bit for bit the scalar
/// [`super::vortex::horseshoe`]).
struct Column<'a> {
    receivers: &'a ReceiverLanes,
    source: &'a Source,
    image_sign: Option<f64>,
    column: &'a mut [f64],
}

impl pulp::WithSimd for Column<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Column {
            receivers,
            source,
            image_sign,
            column,
        } = self;
        // The image of a horseshoe a -> b is mirror(b) -> mirror(a): the port twin of the panel
        // with the same lift direction for the same circulation.
        let (image_a, image_b) = (source.b.mirrored(), source.a.mirrored());
        let half_chord = simd.splat_f64s(source.half_chord);
        let lanes = S::F64_LANES;
        for (k, entries) in column.chunks_mut(lanes).enumerate() {
            let range = k * lanes..k * lanes + entries.len();
            let load = |values: &[f64]| simd.partial_load_f64s(&values[range.clone()]);
            let [px, py, pz] = &receivers.point;
            let point = Lanes {
                x: load(px),
                y: load(py),
                z: load(pz),
            };
            let mut velocity = horseshoe_lanes(simd, point, source.a, source.b);
            if let Some(sign) = image_sign {
                let image = horseshoe_lanes(simd, point, image_a, image_b);
                let sign = simd.splat_f64s(sign);
                let add = |u, v| simd.add_f64s(u, simd.mul_f64s(v, sign));
                velocity = Lanes {
                    x: add(velocity.x, image.x),
                    y: add(velocity.y, image.y),
                    z: add(velocity.z, image.z),
                };
            }
            let [wx, wy, wz] = &receivers.weights;
            let normalwash = simd.add_f64s(
                simd.add_f64s(
                    simd.mul_f64s(velocity.x, load(wx)),
                    simd.mul_f64s(velocity.y, load(wy)),
                ),
                simd.mul_f64s(velocity.z, load(wz)),
            );
            simd.partial_store_f64s(entries, simd.mul_f64s(normalwash, half_chord));
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::vortex::horseshoe;

    /// The vector columns, at the widest level this CPU has and at pulp's scalar level, equal
    /// the scalar Biot-Savart functions entry by entry, bit for bit, with and without images,
    /// compressible; the receivers include a panel's own collocation point and points on the
    /// symmetry plane and on trailing legs (the cores).
    #[test]
    fn vector_columns_are_the_scalar_horseshoes_bit_for_bit() {
        let aircraft = crate::model::reference_aircraft().unwrap();
        let lattice = Lattice::half(&aircraft).unwrap();
        let inv_beta = inverse_beta(0.78).unwrap();
        let mut receivers: Vec<Receiver> = lattice
            .panels
            .iter()
            .take(37)
            .map(|p| Receiver {
                point: p.j.stretched(inv_beta),
                weights: Vec3::new(p.normal.x * inv_beta, p.normal.y, p.normal.z),
            })
            .collect();
        let first = &lattice.panels[0];
        for point in [
            first.vortex[0].stretched(inv_beta) + Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(first.j.x, 0.0, first.j.z),
        ] {
            receivers.push(Receiver {
                point,
                weights: Vec3::new(0.1, -0.2, 0.97),
            });
        }
        let lanes = ReceiverLanes::new(&receivers);
        for (panel, sign) in lattice
            .panels
            .iter()
            .take(5)
            .zip([None, Some(1.0), Some(-1.0)].iter().cycle())
        {
            let source = Source {
                a: panel.vortex[0].stretched(inv_beta),
                b: panel.vortex[1].stretched(inv_beta),
                half_chord: 0.5 * panel.chord,
            };
            let expected: Vec<f64> = receivers
                .iter()
                .map(|r| {
                    let mut v = horseshoe(r.point, source.a, source.b);
                    if let Some(sign) = sign {
                        v = v + horseshoe(r.point, source.b.mirrored(), source.a.mirrored())
                            * *sign;
                    }
                    v.dot(r.weights) * source.half_chord
                })
                .collect();
            let fill = |at_scalar: bool| {
                let mut column = vec![f64::NAN; receivers.len()];
                let job = Column {
                    receivers: &lanes,
                    source: &source,
                    image_sign: *sign,
                    column: &mut column,
                };
                if at_scalar {
                    pulp::WithSimd::with_simd(job, pulp::Scalar::new());
                } else {
                    pulp::Arch::new().dispatch(job);
                }
                column
            };
            for at_scalar in [false, true] {
                let column = fill(at_scalar);
                for (k, (a, b)) in column.iter().zip(&expected).enumerate() {
                    assert_eq!(a.to_bits(), b.to_bits(), "receiver {k}: {a} vs {b}");
                }
            }
        }
    }
}

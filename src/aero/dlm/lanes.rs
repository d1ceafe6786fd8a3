//! The DLM's columns a SIMD vector of receivers at a time (issue 33): the same equations as
//! [`super::increments`] (module docs of [`super`]), reorganised so that every step is one
//! vector operation on a lane per receiver, at whatever width pulp dispatches to.
//!
//! For one sending doublet line (and its image) and a vector of receivers:
//! 1. the receivers in the line's frame, and the quartic's integration weights. Beyond
//!    [`FAR_FIELD`] half-widths (nearly every pair on an aircraft) the 16-point Gauss-Legendre
//!    rule of [`super::doublet::far_moments`] is folded into the quartic's weights once per line:
//!    `g_k = sum_i W_ki / q_i` with `W_ki = w_i e L_k(x_i)` (`L_k` the Lagrange polynomials of
//!    the quartic's five points, `q_i` the squared distance to the i-th node), one division
//!    per node instead of the moments and five quartic fits. The few lanes nearer the line
//!    take the closed forms of [`Pair::new`] (scalar), which also reports the plane's
//!    divergent edge.
//! 2. per quartic point, the kernel's frequency-independent part (the geometry, `u1`, and the
//!    fit's exponentials `exp(-p_n u)`, which are powers of the first: with Desmarais'
//!    `p_n = 2^n b` each is the square of the one before, with Laschka's `p_n = n c` the
//!    product of the one before and the first, so one [`exp_neg`] serves all twelve);
//! 3. per frequency, `K1`, `K2` as [`super::kernel::KernelGeometry::at`] gives them: both branches of
//!    `u1` computed and selected (half the pairs lie behind the sender), two [`sin_cos`].
//!
//! Each lane's arithmetic is the same at every width (fused multiply-adds round once anywhere;
//! no horizontal sums), so the matrix is bit for bit the same on AVX-512, AVX2, NEON and scalar
//! machines (`tests`: the scalar level, AVX2 and the widest this CPU has, bit for bit);
//! against the scalar [`super::increments`] it agrees to round-off (`tests`: within 1e-12 of
//! each column's largest entry).

use super::doublet::{
    DoubletLine, FAR_FIELD, GAUSS_16, PLANAR, Pair, QUARTIC_POINTS, Receiver, quartic,
};
use super::kernel::{Approximation, MAX_TERMS};

use faer::c64;
use pulp::Simd;

mod kernel;
mod ops;

use kernel::KernelLanes;
use ops::{Complex, Ops};

/// The receivers coordinate by coordinate, for whole vectors of them.
pub(super) struct ReceiverLanes {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    cos_dihedral: Vec<f64>,
    sin_dihedral: Vec<f64>,
    receivers: Vec<Receiver>,
}

impl ReceiverLanes {
    pub(super) fn new(receivers: &[Receiver]) -> Self {
        let coordinate = |f: fn(&Receiver) -> f64| receivers.iter().map(f).collect();
        Self {
            x: coordinate(|r| r.point.x),
            y: coordinate(|r| r.point.y),
            z: coordinate(|r| r.point.z),
            cos_dihedral: coordinate(|r| r.cos_dihedral),
            sin_dihedral: coordinate(|r| r.sin_dihedral),
            receivers: receivers.to_vec(),
        }
    }

    pub(super) fn len(&self) -> usize {
        self.x.len()
    }
}

/// The fit's exponents and coefficients, and how its exponentials follow from the first.
#[derive(Clone, Copy)]
struct Fit {
    p: [f64; MAX_TERMS],
    a: [f64; MAX_TERMS],
    /// `p_(n+1) = 2 p_n` (Desmarais), or `p_(n+1) = p_n + p_1` (Laschka).
    doubling: bool,
}

impl Fit {
    fn of(fit: Approximation) -> Self {
        let (mut p, mut a) = ([0.0; MAX_TERMS], [0.0; MAX_TERMS]);
        for (n, (p_n, a_n)) in fit.terms().enumerate() {
            p[n] = p_n;
            a[n] = a_n;
        }
        let doubling = matches!(fit, Approximation::Desmarais);
        // Padding terms (Laschka's twelfth) keep the ladder's exponent and a zero coefficient.
        for n in fit.terms().count()..MAX_TERMS {
            p[n] = if doubling {
                2.0 * p[n - 1]
            } else {
                p[n - 1] + p[0]
            };
        }
        Self { p, a, doubling }
    }
}

/// The far field's weights per unit half-width: `W[k][i] = w_i L_k(x_i)` over the 16 nodes
/// (module docs), so that `g_k = e sum_i W[k][i] / q_i`.
fn far_weights() -> [[f64; 16]; 5] {
    let mut nodes = [(0.0, 0.0); 16];
    for (i, (x, w)) in GAUSS_16.iter().enumerate() {
        nodes[2 * i] = (-x, *w);
        nodes[2 * i + 1] = (*x, *w);
    }
    std::array::from_fn(|k| {
        let mut unit = [0.0; 5];
        unit[k] = 1.0;
        // The quartic through the unit values (half-width 1), evaluated at each node.
        let c = quartic(unit, 1.0);
        std::array::from_fn(|i| {
            let (x, w) = nodes[i];
            w * (c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * c[4]))))
        })
    })
}

/// The 16 nodes' positions per unit half-width, in the order of [`far_weights`].
fn far_nodes() -> [f64; 16] {
    std::array::from_fn(|i| {
        let x = GAUSS_16[i / 2].0;
        if i % 2 == 0 { -x } else { x }
    })
}

/// One sending panel's column: its line (and its image's, with the sign of the image) against
/// every receiver at every frequency, added into `column` (frequency-major,
/// `[f * n + receiver]`). `Err(receiver)` where a receiver sits on the plane's divergent edge
/// of a line ([`super::increment`]).
pub(super) struct Column<'a> {
    pub receivers: &'a ReceiverLanes,
    pub lines: &'a [(DoubletLine, f64)],
    pub frequencies: &'a [f64],
    pub mach: f64,
    pub fit: Approximation,
    pub column: &'a mut [c64],
}

impl pulp::WithSimd for Column<'_> {
    type Output = Result<(), usize>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Result<(), usize> {
        let Column {
            receivers,
            lines,
            frequencies,
            mach,
            fit,
            column,
        } = self;
        let n = receivers.len();
        let m = frequencies.len();
        let fit = Fit::of(fit);
        let weights = far_weights();
        let nodes = far_nodes();
        let width = S::F64_LANES;
        let zero = simd.splat_f64s(0.0);
        let nothing = Complex { re: zero, im: zero };
        // Per frequency, the lanes' sums.
        let mut sums = vec![nothing; m];
        let mut line_sums = vec![nothing; m];
        let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
        for start in (0..n).step_by(width) {
            let count = width.min(n - start);
            sums.fill(nothing);
            for (line, sign) in lines {
                line_sums.fill(nothing);
                let chunk = Chunk {
                    simd,
                    receivers,
                    start,
                    count,
                };
                let added = chunk.add_line(
                    line,
                    &weights,
                    &nodes,
                    mach,
                    &fit,
                    frequencies,
                    &mut line_sums,
                );
                if added.is_err() {
                    // The first receiver on an edge in the scalar kernel's order (receiver by
                    // receiver, each against every line), so the error names the same one at
                    // every width.
                    let on_edge = (start..start + count).find(|&receiver| {
                        lines.iter().any(|(line, _)| {
                            Pair::new(&receivers.receivers[receiver], line).is_none()
                        })
                    });
                    return Err(on_edge.expect("a receiver of this vector is on an edge"));
                }
                let sign = simd.splat_f64s(*sign);
                for (total, line) in sums.iter_mut().zip(&line_sums) {
                    total.re = simd.mul_add_f64s(line.re, sign, total.re);
                    total.im = simd.mul_add_f64s(line.im, sign, total.im);
                }
            }
            for (f, sum) in sums.iter().enumerate() {
                simd.partial_store_f64s(&mut re[..width], sum.re);
                simd.partial_store_f64s(&mut im[..width], sum.im);
                for lane in 0..count {
                    column[f * n + start + lane] += c64::new(re[lane], im[lane]);
                }
            }
        }
        Ok(())
    }
}

/// One vector of receivers, `start..start + count`.
struct Chunk<'a, S: Simd> {
    simd: S,
    receivers: &'a ReceiverLanes,
    start: usize,
    count: usize,
}

impl<S: Simd> Chunk<'_, S> {
    #[inline(always)]
    fn load(&self, values: &[f64]) -> S::f64s {
        self.simd
            .partial_load_f64s(&values[self.start..self.start + self.count])
    }

    /// [`super::increments`] of `line` for these receivers, added to `sums` (per frequency).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_line(
        &self,
        line: &DoubletLine,
        weights: &[[f64; 16]; 5],
        nodes: &[f64; 16],
        mach: f64,
        fit: &Fit,
        frequencies: &[f64],
        sums: &mut [Complex<S>],
    ) -> Result<(), usize> {
        let simd = self.simd;
        let v = Ops(simd);
        let e = line.half_width;
        let (cs, ss) = (v.splat(line.cos_dihedral), v.splat(line.sin_dihedral));
        let r = self.receivers;
        let dx = v.sub(self.load(&r.x), v.splat(line.mid.x));
        let dy = v.sub(self.load(&r.y), v.splat(line.mid.y));
        let dz = v.sub(self.load(&r.z), v.splat(line.mid.z));
        let y = v.add(v.mul(dy, cs), v.mul(dz, ss));
        let z = v.sub(v.mul(dz, cs), v.mul(dy, ss));
        let (rc, rs) = (self.load(&r.cos_dihedral), self.load(&r.sin_dihedral));
        let cos_rel = v.add(v.mul(rc, cs), v.mul(rs, ss));
        let sin_rel = v.sub(v.mul(rs, cs), v.mul(rc, ss));
        let planar = simd.less_than_or_equal_f64s(v.abs(z), v.splat(PLANAR * e));
        let z = v.select(planar, v.splat(0.0), z);
        let z2 = v.mul(z, z);
        let distance2 = v.add(v.mul(y, y), z2);
        let far = simd.greater_than_f64s(distance2, v.splat((FAR_FIELD * e).powi(2)));
        let scale = line.chord / (8.0 * std::f64::consts::PI);
        // The far field's weights for every lane.
        let (mut g1, mut g2) = ([v.splat(0.0); 5], [v.splat(0.0); 5]);
        for (i, node) in nodes.iter().enumerate() {
            let along = v.sub(v.splat(node * e), y);
            let inverse = v.div(v.splat(1.0), v.fma(along, along, z2));
            let inverse2 = v.mul(inverse, inverse);
            for k in 0..5 {
                let w = v.splat(weights[k][i] * e);
                g1[k] = v.fma(w, inverse, g1[k]);
                g2[k] = v.fma(w, inverse2, g2[k]);
            }
        }
        let planar_scale = v.mul(v.splat(scale), cos_rel);
        for k in 0..5 {
            g1[k] = v.mul(g1[k], planar_scale);
            g2[k] = v.select(planar, v.splat(0.0), g2[k]);
        }
        // The lanes near the line: the closed forms, one lane at a time.
        let mut far_lanes = [0.0; 8];
        simd.partial_store_f64s(
            &mut far_lanes[..S::F64_LANES],
            v.select(far, v.splat(1.0), v.splat(0.0)),
        );
        if far_lanes[..self.count].contains(&0.0) {
            let (mut g1_lanes, mut g2_lanes) = ([[0.0; 8]; 5], [[0.0; 8]; 5]);
            for k in 0..5 {
                simd.partial_store_f64s(&mut g1_lanes[k][..S::F64_LANES], g1[k]);
                simd.partial_store_f64s(&mut g2_lanes[k][..S::F64_LANES], g2[k]);
            }
            for lane in (0..self.count).filter(|&lane| far_lanes[lane] == 0.0) {
                let receiver = self.start + lane;
                let pair = Pair::new(&r.receivers[receiver], line).ok_or(receiver)?;
                for k in 0..5 {
                    g1_lanes[k][lane] = pair.g1[k];
                    g2_lanes[k][lane] = pair.g2[k];
                }
            }
            for k in 0..5 {
                g1[k] = simd.partial_load_f64s(&g1_lanes[k][..S::F64_LANES]);
                g2[k] = simd.partial_load_f64s(&g2_lanes[k][..S::F64_LANES]);
            }
        }
        let kernel = KernelLanes { v, mach, fit };
        for (k, fraction) in QUARTIC_POINTS.iter().enumerate() {
            let eta = fraction * e;
            let x0 = v.sub(dx, v.splat(eta * line.tan_sweep));
            let across = v.sub(y, v.splat(eta));
            let r1 = v.sqrt(v.fma(across, across, z2));
            let w2 = v.mul(
                v.mul(v.mul(g2[k], v.splat(scale)), z),
                v.sub(v.mul(z, cos_rel), v.mul(across, sin_rel)),
            );
            let geometry = kernel.geometry(x0, r1);
            for (sum, &frequency) in sums.iter_mut().zip(frequencies) {
                let (k1, k2) = kernel.at(&geometry, frequency);
                let d1_re = v.sub(k1.re, geometry.k10);
                let d2_re = v.sub(k2.re, geometry.k20);
                sum.re = v.fma(d1_re, g1[k], v.fma(d2_re, w2, sum.re));
                sum.im = v.fma(k1.im, g1[k], v.fma(k2.im, w2, sum.im));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Kernel, Oscillatory, increments};
    use super::*;
    use crate::aero::{Lattice, Symmetry};

    /// The scalar kernel's column of `sender` (its line and, in a half model, its image's with
    /// `sign`).
    fn scalar_column(
        receivers: &[Receiver],
        lines: &[(DoubletLine, f64)],
        frequencies: &[f64],
        mach: f64,
        fit: Approximation,
    ) -> Vec<c64> {
        let n = receivers.len();
        let mut expected = vec![c64::new(0.0, 0.0); frequencies.len() * n];
        for (receiver, r) in receivers.iter().enumerate() {
            for (line, sign) in lines {
                let mut out = vec![c64::new(0.0, 0.0); frequencies.len()];
                increments(r, line, frequencies, mach, fit, &mut out).unwrap();
                for (f, value) in out.iter().enumerate() {
                    expected[f * n + receiver] += *value * *sign;
                }
            }
        }
        expected
    }

    /// Columns of the reference aircraft's half model (its images symmetric) and of
    /// `tests/fixtures/dihedral_tail.toml` (dihedral, sweep, taper and a tail above the wing;
    /// 55 panels a side, so vectors with a partial tail; full, and half with antisymmetric
    /// images; every sender), at Mach 0 to 0.8, several frequencies at once, both fits: at
    /// pulp's scalar level, at AVX2 where the CPU has it, and at its widest level, equal to
    /// each other bit for bit, and to the scalar [`increments`] within 1e-12 of the column's
    /// largest entry.
    #[test]
    fn vector_columns_are_the_scalar_increments() {
        let reference = crate::model::reference_aircraft().unwrap();
        let fixture = crate::model::Aircraft::from_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/dihedral_tail.toml"
        )))
        .unwrap();
        let half = Lattice::half(&reference).unwrap();
        let n_half = half.len();
        let reference_senders = [0, 37, n_half / 2, n_half - 1];
        let cases = [
            (
                Lattice::half(&reference).unwrap(),
                Some(1.0),
                reference_senders.to_vec(),
            ),
            (
                Lattice::new(&fixture, true).unwrap(),
                None,
                (0..110).collect(),
            ),
            (
                Lattice::half(&fixture).unwrap(),
                Some(-1.0),
                (0..55).collect(),
            ),
        ];
        let frequencies = [0.004, 0.3, 1.7];
        let settings = [
            (0.0, Approximation::Desmarais),
            (0.8, Approximation::Desmarais),
            (0.78, Approximation::Laschka),
            (0.5, Approximation::Desmarais),
        ];
        for (lattice, image, senders) in &cases {
            let receivers: Vec<Receiver> = lattice.panels.iter().map(Receiver::of).collect();
            let lanes = ReceiverLanes::new(&receivers);
            let n = receivers.len();
            for (i, &sender) in senders.iter().enumerate() {
                let (mach, fit) = settings[i % settings.len()];
                let panel = &lattice.panels[sender];
                let mut lines = vec![(DoubletLine::of(panel, false), 1.0)];
                if let Some(sign) = image {
                    lines.push((DoubletLine::of(panel, true), *sign));
                }
                let expected = scalar_column(&receivers, &lines, &frequencies, mach, fit);
                let mut by_level = Vec::new();
                for level in ["scalar", "avx2", "widest"] {
                    let mut column = vec![c64::new(0.0, 0.0); frequencies.len() * n];
                    let job = Column {
                        receivers: &lanes,
                        lines: &lines,
                        frequencies: &frequencies,
                        mach,
                        fit,
                        column: &mut column,
                    };
                    let filled = match level {
                        "scalar" => Some(pulp::WithSimd::with_simd(job, pulp::Scalar::new())),
                        #[cfg(target_arch = "x86_64")]
                        "avx2" => pulp::x86::V3::try_new().map(|v3| pulp::Simd::vectorize(v3, job)),
                        "widest" => Some(pulp::Arch::new().dispatch(job)),
                        _ => None,
                    };
                    if let Some(result) = filled {
                        result.unwrap();
                        by_level.push((level, column));
                    }
                }
                let largest = expected.iter().map(|v| v.norm()).fold(0.0, f64::max);
                let (_, first) = &by_level[0];
                for (level, column) in &by_level {
                    for (e, (value, scalar)) in column.iter().zip(first).enumerate() {
                        assert_eq!(
                            (value.re.to_bits(), value.im.to_bits()),
                            (scalar.re.to_bits(), scalar.im.to_bits()),
                            "sender {sender}, entry {e}: {level} {value} against scalar {scalar}"
                        );
                    }
                }
                for (e, (value, x)) in first.iter().zip(&expected).enumerate() {
                    assert!(
                        (value - x).norm() <= 1e-12 * largest,
                        "{n} panels, sender {sender}, entry {e}: {value} against the scalar \
                         kernel's {x}"
                    );
                }
            }
        }
        // The matrices through the public path, both kernels.
        let lattice = &cases[1].0;
        let frequency = [0.7];
        let assemble = |kernel| {
            Oscillatory::assemble_many_with(
                lattice,
                0.6,
                &frequency,
                Symmetry::Symmetric,
                Approximation::Desmarais,
                kernel,
            )
            .unwrap()
            .remove(0)
            .matrix
        };
        let (lanes, scalar) = (assemble(Kernel::Lanes), assemble(Kernel::Scalar));
        let n = lattice.len();
        let largest = (0..n * n)
            .map(|i| scalar[(i % n, i / n)].norm())
            .fold(0.0, f64::max);
        for i in 0..n * n {
            let (r, c) = (i % n, i / n);
            assert!((lanes[(r, c)] - scalar[(r, c)]).norm() <= 1e-12 * largest);
        }
    }
}

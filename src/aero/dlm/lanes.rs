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
use crate::aero::lane_math::{exp_neg, sin_cos};
use faer::c64;
use pulp::Simd;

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

/// pulp's operations as methods that are always inlined: a closure that LLVM leaves as a call
/// is compiled without the caller's target features, and each vector operation in it becomes a
/// call too (measured: a third of the kernel's time).
#[derive(Clone, Copy)]
struct Ops<S: Simd>(S);

/// A complex vector.
#[derive(Clone, Copy)]
struct Complex<S: Simd> {
    re: S::f64s,
    im: S::f64s,
}

impl<S: Simd> Ops<S> {
    #[inline(always)]
    fn splat(self, v: f64) -> S::f64s {
        self.0.splat_f64s(v)
    }
    #[inline(always)]
    fn add(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.add_f64s(a, b)
    }
    #[inline(always)]
    fn sub(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.sub_f64s(a, b)
    }
    #[inline(always)]
    fn mul(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.mul_f64s(a, b)
    }
    #[inline(always)]
    fn div(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.div_f64s(a, b)
    }
    /// `a b + c`, rounded once.
    #[inline(always)]
    fn fma(self, a: S::f64s, b: S::f64s, c: S::f64s) -> S::f64s {
        self.0.mul_add_f64s(a, b, c)
    }
    /// `c - a b`, rounded once.
    #[inline(always)]
    fn fnma(self, a: S::f64s, b: S::f64s, c: S::f64s) -> S::f64s {
        self.0.negate_mul_add_f64s(a, b, c)
    }
    #[inline(always)]
    fn neg(self, a: S::f64s) -> S::f64s {
        self.0.neg_f64s(a)
    }
    #[inline(always)]
    fn sqrt(self, a: S::f64s) -> S::f64s {
        self.0.sqrt_f64s(a)
    }
    #[inline(always)]
    fn abs(self, a: S::f64s) -> S::f64s {
        self.0.abs_f64s(a)
    }
    #[inline(always)]
    fn select(self, mask: S::m64s, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.select_f64s(mask, a, b)
    }
    #[inline(always)]
    fn pick(self, mask: S::m64s, a: Complex<S>, b: Complex<S>) -> Complex<S> {
        Complex {
            re: self.select(mask, a.re, b.re),
            im: self.select(mask, a.im, b.im),
        }
    }
    /// `a b`, complex.
    #[inline(always)]
    fn times(self, a: Complex<S>, b: Complex<S>) -> Complex<S> {
        Complex {
            re: self.fnma(a.im, b.im, self.mul(a.re, b.re)),
            im: self.fma(a.re, b.im, self.mul(a.im, b.re)),
        }
    }
    /// `a conj(b)`, complex.
    #[inline(always)]
    fn times_conj(self, a: Complex<S>, b: Complex<S>) -> Complex<S> {
        self.times(
            a,
            Complex {
                re: b.re,
                im: self.neg(b.im),
            },
        )
    }
    /// `retard r - phase conj(i)`, `r` real: a reflected integral (behind the sender).
    #[inline(always)]
    fn reflected(
        self,
        retard: Complex<S>,
        r: S::f64s,
        phase: Complex<S>,
        i: Complex<S>,
    ) -> Complex<S> {
        let phased = self.times_conj(phase, i);
        Complex {
            re: self.sub(self.mul(retard.re, r), phased.re),
            im: self.sub(self.mul(retard.im, r), phased.im),
        }
    }
    /// `a r`, `r` real.
    #[inline(always)]
    fn scaled(self, a: Complex<S>, r: S::f64s) -> Complex<S> {
        Complex {
            re: self.mul(a.re, r),
            im: self.mul(a.im, r),
        }
    }
    /// Whether any lane of `mask` is set (a mask's layout differs by level, a bool, a bit or a
    /// lane of ones; as 1.0 or 0.0 it is the same everywhere).
    #[inline(always)]
    fn any(self, mask: S::m64s) -> bool {
        let flagged = self.select(mask, self.splat(1.0), self.splat(0.0));
        self.0.reduce_max_f64s(flagged) > 0.0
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

/// The kernel at a vector of `(x0, r1)`.
struct KernelLanes<'a, S: Simd> {
    v: Ops<S>,
    mach: f64,
    fit: &'a Fit,
}

/// [`super::kernel::KernelGeometry`] for a vector of points.
struct GeometryLanes<S: Simd> {
    x0: S::f64s,
    r1: S::f64s,
    /// Lanes on the sending line's axis (`r1 = 0`), and their limits' `K10`, `K20`.
    axis: S::m64s,
    k10: S::f64s,
    k20: S::f64s,
    u1: S::f64s,
    u: S::f64s,
    behind: S::m64s,
    /// Whether any lane is behind the sender or on its axis: where none is (the receivers
    /// ahead of it, about half the vectors), the reflection and the retardation's own `sincos`
    /// are not computed.
    reflects: bool,
    f_u: S::f64s,
    u_cubed_root: S::f64s,
    m_r1_r_root: S::f64s,
    k2_phase: S::f64s,
    k2_tail: S::f64s,
    a_decayed: [S::f64s; MAX_TERMS],
}

impl<S: Simd> KernelLanes<'_, S> {
    #[inline(always)]
    fn geometry(&self, x0: S::f64s, r1: S::f64s) -> GeometryLanes<S> {
        let v = self.v;
        let simd = v.0;
        let mach = v.splat(self.mach);
        let beta2 = v.splat(1.0 - self.mach * self.mach);
        let (zero, one, two) = (v.splat(0.0), v.splat(1.0), v.splat(2.0));
        // As `kernel`: below 1e-12 m (or that fraction of x0) r1 is 0; such lanes compute
        // with r1 = 1 and take the limit at the end.
        let axis = simd.less_than_or_equal_f64s(r1, v.mul(v.splat(1e-12), v.add(v.abs(x0), one)));
        let r1 = v.select(axis, one, r1);
        let r1_2 = v.mul(r1, r1);
        let r = v.sqrt(v.fma(beta2, r1_2, v.mul(x0, x0)));
        let u1 = v.div(v.sub(v.mul(mach, r), x0), v.mul(beta2, r1));
        let u = v.abs(u1);
        let u1_2 = v.mul(u1, u1);
        let root = v.sqrt(v.add(one, u1_2));
        let root3 = v.mul(v.mul(root, root), root);
        let m_r1_r = v.div(v.mul(mach, r1), r);
        let x0_r = v.div(x0, r);
        let r_2 = v.mul(r, r);
        let beta2_r1_2_r_2 = v.div(v.mul(beta2, r1_2), r_2);
        let ahead_of_axis = simd.greater_than_f64s(x0, zero);
        let k10 = v.select(axis, v.select(ahead_of_axis, two, zero), v.add(one, x0_r));
        let k20 = v.select(
            axis,
            v.select(ahead_of_axis, v.splat(-4.0), zero),
            v.fnma(x0_r, v.add(two, beta2_r1_2_r_2), v.splat(-2.0)),
        );
        let k2_tail = v.div(
            v.mul(
                m_r1_r,
                v.fma(
                    v.add(one, u1_2),
                    beta2_r1_2_r_2,
                    v.add(two, v.div(v.mul(v.mul(mach, r1), u1), r)),
                ),
            ),
            root3,
        );
        let fit = self.fit;
        let first = exp_neg(simd, v.mul(v.splat(fit.p[0]), u));
        let mut power = first;
        let mut a_decayed = [zero; MAX_TERMS];
        for (n, decayed) in a_decayed.iter_mut().enumerate() {
            if n > 0 {
                power = v.mul(power, if fit.doubling { power } else { first });
            }
            *decayed = v.mul(v.splat(fit.a[n]), power);
        }
        let behind = simd.less_than_f64s(u1, zero);
        GeometryLanes {
            reflects: v.any(simd.or_m64s(behind, axis)),
            x0,
            r1,
            axis,
            k10,
            k20,
            u1,
            u,
            behind,
            f_u: v.sub(one, v.div(u, root)),
            u_cubed_root: v.div(u, root3),
            m_r1_r_root: v.div(m_r1_r, root),
            k2_phase: v.div(v.mul(v.mul(mach, mach), r1_2), v.mul(r_2, root)),
            k2_tail,
            a_decayed,
        }
    }

    /// `(K1, K2)` with their retardation at `omega / U = frequency`.
    #[inline(always)]
    fn at(&self, g: &GeometryLanes<S>, frequency: f64) -> (Complex<S>, Complex<S>) {
        let v = self.v;
        let (zero, one, two) = (v.splat(0.0), v.splat(1.0), v.splat(2.0));
        let k1 = v.mul(v.splat(frequency), g.r1);
        let k1_2 = v.mul(k1, k1);
        // d_n = 1 / (p_n^2 + k1^2) for every n with two divisions (Montgomery's batch
        // inversion: the running products, one reciprocal, then back), each denominator first
        // divided by 1 + k1^2 so that the products stay within 1e-43..1e38 at any k1.
        let normaliser = v.div(one, v.add(one, k1_2));
        let p = |n: usize| self.fit.p[n];
        let mut scaled = [zero; MAX_TERMS];
        let mut running = [zero; MAX_TERMS];
        for n in 0..MAX_TERMS {
            let p_n = v.splat(p(n));
            scaled[n] = v.mul(v.fma(p_n, p_n, k1_2), normaliser);
            running[n] = if n == 0 {
                scaled[0]
            } else {
                v.mul(running[n - 1], scaled[n])
            };
        }
        let mut inverse = v.div(one, running[MAX_TERMS - 1]);
        let mut d = [zero; MAX_TERMS];
        for n in (1..MAX_TERMS).rev() {
            d[n] = v.mul(v.mul(inverse, running[n - 1]), normaliser);
            inverse = v.mul(inverse, scaled[n]);
        }
        d[0] = v.mul(inverse, normaliser);
        // With 1 / s_n = (p_n - i k1) d_n and 1 / s_n^2 = ((p_n^2 - k1^2) - 2 i p_n k1) d_n^2,
        // the sums of I0 and J0 (decayed coefficients c_n) need four real sums, and the
        // reflection's (plain a_n, at u = 0) two.
        let (mut c_pd, mut c_d, mut c_w, mut c_pd2, mut a_d, mut a_w) =
            (zero, zero, zero, zero, zero, zero);
        for (n, &d_n) in d.iter().enumerate() {
            let pd = v.mul(v.splat(p(n)), d_n);
            let pd2 = v.mul(pd, d_n);
            // (p^2 - k1^2) d^2 = 2 p^2 d^2 - d.
            let w = v.fma(v.add(pd, pd), pd, v.neg(d_n));
            let c = g.a_decayed[n];
            c_pd = v.fma(c, pd, c_pd);
            c_d = v.fma(c, d_n, c_d);
            c_w = v.fma(c, w, c_w);
            c_pd2 = v.fma(c, pd2, c_pd2);
            if g.reflects {
                let a = v.splat(self.fit.a[n]);
                a_d = v.fma(a, d_n, a_d);
                a_w = v.fma(a, w, a_w);
            }
        }
        let third = v.splat(1.0 / 3.0);
        // I1 = f - i k1 s0, I2 = ((2 + i k1 u) f - u (1 + u^2)^(-3/2) - i k1 s0 + k1^2 s1) / 3
        // without their phase, with s0 = (c_pd, -k1 c_d) and s1 = u s0 + (c_w, -2 k1 c_pd2).
        let i1 = Complex {
            re: v.fnma(k1_2, c_d, g.f_u),
            im: v.neg(v.mul(k1, c_pd)),
        };
        let s1_re = v.fma(g.u, c_pd, c_w);
        let s1_im = v.neg(v.mul(k1, v.fma(g.u, c_d, v.add(c_pd2, c_pd2))));
        let i2 = Complex {
            re: v.mul(
                v.fma(
                    k1_2,
                    v.sub(s1_re, c_d),
                    v.sub(v.add(g.f_u, g.f_u), g.u_cubed_root),
                ),
                third,
            ),
            im: v.mul(
                v.fma(k1_2, s1_im, v.mul(k1, v.fma(g.u, g.f_u, v.neg(c_pd)))),
                third,
            ),
        };
        let retard_angle = v.mul(v.splat(-frequency), g.x0);
        let (phase_sin, phase_cos) = sin_cos(v.0, v.fnma(k1, g.u1, retard_angle));
        let phase = Complex {
            re: phase_cos,
            im: phase_sin,
        };
        let ahead = (v.times(phase, i1), v.times(phase, i2));
        if !g.reflects {
            return self.kernel(g, phase, k1, ahead);
        }
        // Behind the sender (u1 < 0): 2 Re I~(0) retarded, less the phase times conj I~(|u1|);
        // 2 Re I~(0) with u = 0 and f = 1 is 2 (1 - k1^2 a_d) and 2 (2 - k1^2 a_d + k1^2 a_w) / 3.
        let (retard_sin, retard_cos) = sin_cos(v.0, retard_angle);
        let retard = Complex {
            re: retard_cos,
            im: retard_sin,
        };
        let real_0_i1 = v.mul(two, v.fnma(k1_2, a_d, one));
        let real_0_i2 = v.mul(v.mul(two, v.fma(k1_2, v.sub(a_w, a_d), two)), third);
        let behind = (
            v.reflected(retard, real_0_i1, phase, i1),
            v.reflected(retard, real_0_i2, phase, i2),
        );
        let (k1_out, k2_out) = self.kernel(
            g,
            phase,
            k1,
            (
                v.pick(g.behind, behind.0, ahead.0),
                v.pick(g.behind, behind.1, ahead.1),
            ),
        );
        // On the axis: the limits times the retardation.
        (
            v.pick(g.axis, v.scaled(retard, g.k10), k1_out),
            v.pick(g.axis, v.scaled(retard, g.k20), k2_out),
        )
    }

    /// `K1 = I1 + phase M r1 / (R root)` and `K2 = -3 I2 - i k1 phase k2_phase - phase k2_tail`
    /// from the phased `(I1, I2)`.
    #[inline(always)]
    fn kernel(
        &self,
        g: &GeometryLanes<S>,
        phase: Complex<S>,
        k1: S::f64s,
        (big_i1, big_i2): (Complex<S>, Complex<S>),
    ) -> (Complex<S>, Complex<S>) {
        let v = self.v;
        let k1_out = Complex {
            re: v.fma(phase.re, g.m_r1_r_root, big_i1.re),
            im: v.fma(phase.im, g.m_r1_r_root, big_i1.im),
        };
        let k1_k2_phase = v.mul(k1, g.k2_phase);
        let minus_three = v.splat(-3.0);
        let k2_out = Complex {
            re: v.fnma(
                phase.re,
                g.k2_tail,
                v.fma(minus_three, big_i2.re, v.mul(k1_k2_phase, phase.im)),
            ),
            im: v.fnma(
                phase.im,
                g.k2_tail,
                v.fnma(k1_k2_phase, phase.re, v.mul(minus_three, big_i2.im)),
            ),
        };
        (k1_out, k2_out)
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

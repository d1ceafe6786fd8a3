//! Landahl's kernel for a vector of points (`KernelLanes`): the geometry that every
//! frequency shares, then `K1` and `K2` per frequency, the equations of
//! [`super::super::kernel`] lane by lane.

use super::super::kernel::MAX_TERMS;
use super::Fit;
use super::ops::{Complex, Ops};
use crate::aero::lane_math::{exp_neg, sin_cos};
use pulp::Simd;

/// The kernel at a vector of `(x0, r1)`.
pub(super) struct KernelLanes<'a, S: Simd> {
    pub(super) v: Ops<S>,
    pub(super) mach: f64,
    pub(super) fit: &'a Fit,
}

/// [`super::kernel::KernelGeometry`] for a vector of points.
pub(super) struct GeometryLanes<S: Simd> {
    pub(super) x0: S::f64s,
    pub(super) r1: S::f64s,
    /// Lanes on the sending line's axis (`r1 = 0`), and their limits' `K10`, `K20`.
    axis: S::m64s,
    pub(super) k10: S::f64s,
    pub(super) k20: S::f64s,
    pub(super) u1: S::f64s,
    pub(super) u: S::f64s,
    pub(super) behind: S::m64s,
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
    pub(super) fn geometry(&self, x0: S::f64s, r1: S::f64s) -> GeometryLanes<S> {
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
    pub(super) fn at(&self, g: &GeometryLanes<S>, frequency: f64) -> (Complex<S>, Complex<S>) {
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
    pub(super) fn kernel(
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

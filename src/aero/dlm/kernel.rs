//! Landahl's oscillatory kernel (module docs of [`super`], "The kernel" and "I1 and I2"):
//! the fits of `1 - u / sqrt(1 + u^2)` by exponentials ([`Approximation`]), the integrals `I1`
//! and `I2` in closed form, `K1` and `K2` at one point ([`kernel`]), and the geometry of a
//! point that many frequencies share (`KernelGeometry`).

use faer::c64;

/// How `1 - u / sqrt(1 + u^2)` is approximated by exponentials `sum a_n exp(-p_n u)` (u >= 0)
/// in `I1` and `I2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Approximation {
    /// Desmarais 1982 (NASA TM-84502): 12 terms, `p_n = 2^n b`, `b = 0.009054814793`; the one
    /// Rodden, Taylor and McIntosh 1998 adopted with the quartic, and the default. Its error is
    /// below 2.6e-5 (`tests`).
    Desmarais,
    /// Laschka 1963: 11 terms, `p_n = n c`, `c = 0.372` (Rodden 1968's), error below 1.35e-3.
    Laschka,
}

impl Approximation {
    /// The exponents `p_n` and coefficients `a_n`.
    pub(super) fn terms(self) -> impl Iterator<Item = (f64, f64)> {
        let (coefficients, exponent): (&'static [f64], fn(usize) -> f64) = match self {
            Approximation::Laschka => (&LASCHKA_A, |n| n as f64 * LASCHKA_C),
            Approximation::Desmarais => (&DESMARAIS_A, |n| 2f64.powi(n as i32) * DESMARAIS_B),
        };
        (1..).zip(coefficients).map(move |(n, a)| (exponent(n), *a))
    }

    /// The fit of `1 - u / sqrt(1 + u^2)` at `u >= 0`.
    pub fn fit(self, u: f64) -> f64 {
        self.terms().map(|(p, a)| a * (-p * u).exp()).sum()
    }
}

/// Desmarais' coefficients and base exponent (NASA TM-84502, 1982).
const DESMARAIS_B: f64 = 0.009_054_814_793;
const DESMARAIS_A: [f64; 12] = [
    0.000_319_759_140,
    -0.000_055_461_471,
    0.002_726_074_362,
    0.005_749_551_566,
    0.031_455_895_072,
    0.106_031_126_212,
    0.406_838_011_567,
    0.798_112_357_155,
    -0.417_749_229_098,
    0.077_480_713_894,
    -0.012_677_284_771,
    0.001_787_032_960,
];

/// Laschka's coefficients and exponent step (as tabulated by Rodden et al. 1971).
const LASCHKA_C: f64 = 0.372;
const LASCHKA_A: [f64; 11] = [
    0.241_861_98,
    -2.791_802_7,
    24.991_079,
    -111.591_96,
    271.435_49,
    -305.752_88,
    -41.183_63,
    545.985_37,
    -644.781_55,
    328.727_55,
    -64.279_511,
];

/// `1 - u / sqrt(1 + u^2)`.
pub(super) fn f(u: f64) -> f64 {
    1.0 - u / (1.0 + u * u).sqrt()
}

/// `I1(u1, k1)` and `I2(u1, k1)` (module docs), for any `u1` and `k1 >= 0`.
pub fn integrals(u1: f64, k1: f64, fit: Approximation) -> [c64; 2] {
    if u1 >= 0.0 {
        return integrals_ahead(u1, k1, fit);
    }
    let [a0, b0] = integrals_ahead(0.0, k1, fit);
    let [a, b] = integrals_ahead(-u1, k1, fit);
    [
        c64::new(2.0 * a0.re, 0.0) - a.conj(),
        c64::new(2.0 * b0.re, 0.0) - b.conj(),
    ]
}

/// [`integrals`] for `u1 >= 0`.
///
/// With `f' = -(1 + u^2)^(-3/2)`, by parts: `I1 = e^(-i k1 u1) f(u1) - i k1 I0`. With
/// `(1 + u^2)^(-5/2) = (2/3)(1 + u^2)^(-3/2) + (1/3) d/du [u (1 + u^2)^(-3/2)]` and once more by
/// parts, `3 I2 = e^(-i k1 u1) ((2 + i k1 u1) f(u1) - u1 (1 + u1^2)^(-3/2)) - i k1 I0 + k1^2 J0`.
/// The exponentials give `I0 = e^(-i k1 u1) sum a_n e^(-p_n u1) / (p_n + i k1)` and
/// `J0 = e^(-i k1 u1) sum a_n e^(-p_n u1) (u1 / (p_n + i k1) + 1 / (p_n + i k1)^2)`.
pub(super) fn integrals_ahead(u1: f64, k1: f64, fit: Approximation) -> [c64; 2] {
    let phase = c64::new(0.0, -k1 * u1).exp();
    let (mut i0, mut j0) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
    for (p, a) in fit.terms() {
        let s = c64::new(p, k1);
        let term = a * (-p * u1).exp() / s;
        i0 += term;
        j0 += term * (u1 + 1.0 / s);
    }
    let (i0, j0) = (phase * i0, phase * j0);
    let ik1 = c64::new(0.0, k1);
    let fu = f(u1);
    let i1 = phase * fu - ik1 * i0;
    let root = (1.0 + u1 * u1).sqrt();
    let i2 = (phase * ((2.0 + ik1 * u1) * fu - u1 / (root * root * root)) - ik1 * i0
        + k1 * k1 * j0)
        / 3.0;
    [i1, i2]
}

/// The kernel's numerator factors at one receiving point from one sending point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelFactors {
    /// `K1 exp(-i omega x0 / U)` and `K2 exp(-i omega x0 / U)`.
    pub k1: c64,
    pub k2: c64,
    /// The steady `K10` and `K20`.
    pub k10: f64,
    pub k20: f64,
}

/// `K1`, `K2` with their retardation, and `K10`, `K20`, at `(x0, r1)` for `omega / U =
/// frequency` [1/m] and Mach `mach` (module docs). `r1 = 0` takes the limit: behind the sending
/// point (`x0 > 0`) `K1 = 2`, `K2 = -4` times the retardation; ahead of it 0.
pub fn kernel(x0: f64, r1: f64, frequency: f64, mach: f64, fit: Approximation) -> KernelFactors {
    let beta2 = 1.0 - mach * mach;
    let retard = c64::new(0.0, -frequency * x0).exp();
    // Lengths are in metres: below 1e-12 m (or that fraction of x0) r1 is 0.
    if r1 <= 1e-12 * (x0.abs() + 1.0) {
        let (k10, k20) = if x0 > 0.0 { (2.0, -4.0) } else { (0.0, 0.0) };
        return KernelFactors {
            k1: retard * k10,
            k2: retard * k20,
            k10,
            k20,
        };
    }
    let r = (x0 * x0 + beta2 * r1 * r1).sqrt();
    let k1 = frequency * r1;
    let u1 = (mach * r - x0) / (beta2 * r1);
    let [i1, i2] = integrals(u1, k1, fit);
    let root = (1.0 + u1 * u1).sqrt();
    let phase = c64::new(0.0, -k1 * u1).exp();
    let m_r1_r = mach * r1 / r;
    let big_k1 = i1 + phase * (m_r1_r / root);
    let big_k2 = -3.0 * i2
        - c64::new(0.0, k1) * phase * (mach * mach * r1 * r1 / (r * r * root))
        - phase
            * (m_r1_r * ((1.0 + u1 * u1) * beta2 * r1 * r1 / (r * r) + 2.0 + mach * r1 * u1 / r)
                / (root * root * root));
    KernelFactors {
        k1: retard * big_k1,
        k2: retard * big_k2,
        k10: 1.0 + x0 / r,
        k20: -2.0 - (x0 / r) * (2.0 + beta2 * r1 * r1 / (r * r)),
    }
}

/// The most terms an [`Approximation`] has (Desmarais' twelve); shorter fits are padded with
/// zero coefficients.
pub(super) const MAX_TERMS: usize = 12;

/// The part of [`kernel`] that does not depend on the frequency, for one `(x0, r1)`: the
/// geometry, `u1`, and the fit's exponentials `a_n exp(-p_n |u1|)`, which a table of many
/// reduced frequencies shares ([`Oscillatory::assemble_many`]). [`Self::at`] then costs one or
/// two `sincos` and twelve reciprocals per frequency instead of [`kernel`]'s three or four
/// `sincos` and twelve to twenty-four `exp`.
pub(super) struct KernelGeometry {
    pub(super) x0: f64,
    pub(super) r1: f64,
    pub(super) k10: f64,
    pub(super) k20: f64,
    /// `None` on the sending line's axis (`r1 = 0`, [`kernel`]'s limit).
    off_axis: Option<OffAxis>,
}

struct OffAxis {
    pub(super) u1: f64,
    /// `|u1|`, `f(|u1|)` and `|u1| (1 + u1^2)^(-3/2)`.
    pub(super) u: f64,
    pub(super) f_u: f64,
    pub(super) u_cubed_root: f64,
    /// `M r1 / R`, `sqrt(1 + u1^2)`, `M^2 r1^2 / (R^2 root)` and the last term's factor of K2.
    pub(super) m_r1_r: f64,
    pub(super) root: f64,
    pub(super) k2_phase: f64,
    pub(super) k2_tail: f64,
    /// `p_n`, `a_n` and `a_n exp(-p_n |u1|)`.
    pub(super) p: [f64; MAX_TERMS],
    pub(super) a: [f64; MAX_TERMS],
    pub(super) a_decayed: [f64; MAX_TERMS],
}

impl KernelGeometry {
    pub(super) fn new(x0: f64, r1: f64, mach: f64, fit: Approximation) -> Self {
        let beta2 = 1.0 - mach * mach;
        if r1 <= 1e-12 * (x0.abs() + 1.0) {
            let (k10, k20) = if x0 > 0.0 { (2.0, -4.0) } else { (0.0, 0.0) };
            return Self {
                x0,
                r1,
                k10,
                k20,
                off_axis: None,
            };
        }
        let r = (x0 * x0 + beta2 * r1 * r1).sqrt();
        let u1 = (mach * r - x0) / (beta2 * r1);
        let u = u1.abs();
        let root = (1.0 + u1 * u1).sqrt();
        let m_r1_r = mach * r1 / r;
        let (mut p, mut a, mut a_decayed) = ([1.0; MAX_TERMS], [0.0; MAX_TERMS], [0.0; MAX_TERMS]);
        for (n, (p_n, a_n)) in fit.terms().enumerate() {
            p[n] = p_n;
            a[n] = a_n;
            a_decayed[n] = a_n * (-p_n * u).exp();
        }
        Self {
            x0,
            r1,
            k10: 1.0 + x0 / r,
            k20: -2.0 - (x0 / r) * (2.0 + beta2 * r1 * r1 / (r * r)),
            off_axis: Some(OffAxis {
                u1,
                u,
                f_u: f(u),
                u_cubed_root: u / (root * root * root),
                m_r1_r,
                root,
                k2_phase: mach * mach * r1 * r1 / (r * r * root),
                k2_tail: m_r1_r
                    * ((1.0 + u1 * u1) * beta2 * r1 * r1 / (r * r) + 2.0 + mach * r1 * u1 / r)
                    / (root * root * root),
                p,
                a,
                a_decayed,
            }),
        }
    }

    /// `(K1, K2)` with their retardation at `omega / U = frequency`, as [`kernel`] gives them.
    ///
    /// Every term of `I1`, `I2` for `u1 >= 0` carries the phase `exp(-i k1 u1)`
    /// ([`integrals_ahead`]), and so does the reflected part for `u1 < 0`: `I(u1) = 2 Re I~(0)
    /// - exp(-i k1 u1) conj I~(|u1|)`, with `I~` the integrals without their phase. So one
    /// `sincos` of `omega (x0 + r1 u1) / U` serves the whole kernel, and a second, of the
    /// retardation alone, the reflection's `2 Re I~(0)`.
    pub(super) fn at(&self, frequency: f64) -> (c64, c64) {
        let retard_angle = -frequency * self.x0;
        let Some(g) = &self.off_axis else {
            let retard = c64::new(retard_angle.cos(), retard_angle.sin());
            return (retard * self.k10, retard * self.k20);
        };
        let k1 = frequency * self.r1;
        let (mut inv_re, mut inv_im) = ([0.0; MAX_TERMS], [0.0; MAX_TERMS]);
        for n in 0..MAX_TERMS {
            let d = 1.0 / (g.p[n] * g.p[n] + k1 * k1);
            inv_re[n] = g.p[n] * d;
            inv_im[n] = -k1 * d;
        }
        // The sums of I0 and J0 without their phase, `sum c_n / s_n` and `sum c_n (u + 1 / s_n)
        // / s_n` with `s_n = p_n + i k1`.
        let sums = |c: &[f64; MAX_TERMS], u: f64| {
            let (mut s0, mut s1) = ([0.0; 2], [0.0; 2]);
            for n in 0..MAX_TERMS {
                let (t_re, t_im) = (c[n] * inv_re[n], c[n] * inv_im[n]);
                s0[0] += t_re;
                s0[1] += t_im;
                let shifted = u + inv_re[n];
                s1[0] += t_re * shifted - t_im * inv_im[n];
                s1[1] += t_re * inv_im[n] + t_im * shifted;
            }
            (s0, s1)
        };
        let (s0, s1) = sums(&g.a_decayed, g.u);
        let ik1 = c64::new(0.0, k1);
        let phase_free = |u: f64, f_u: f64, u_cubed_root: f64, s0: [f64; 2], s1: [f64; 2]| {
            let (s0, s1) = (c64::new(s0[0], s0[1]), c64::new(s1[0], s1[1]));
            let i1 = f_u - ik1 * s0;
            let i2 = ((2.0 + ik1 * u) * f_u - u_cubed_root - ik1 * s0 + k1 * k1 * s1) / 3.0;
            [i1, i2]
        };
        let [i1, i2] = phase_free(g.u, g.f_u, g.u_cubed_root, s0, s1);
        let angle = retard_angle - k1 * g.u1;
        let phased = c64::new(angle.cos(), angle.sin());
        // (I1, I2) times the retardation.
        let (i1, i2) = if g.u1 >= 0.0 {
            (phased * i1, phased * i2)
        } else {
            let (z0, z1) = sums(&g.a, 0.0);
            let [a0, b0] = phase_free(0.0, 1.0, 0.0, z0, z1);
            let retard = c64::new(retard_angle.cos(), retard_angle.sin());
            (
                retard * (2.0 * a0.re) - phased * i1.conj(),
                retard * (2.0 * b0.re) - phased * i2.conj(),
            )
        };
        let k1_out = i1 + phased * (g.m_r1_r / g.root);
        let k2_out = -3.0 * i2 - ik1 * phased * g.k2_phase - phased * g.k2_tail;
        (k1_out, k2_out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `int_a^b g` by composite Gauss-Legendre (5 points on each of `n` intervals).
    pub(super) fn quadrature(a: f64, b: f64, n: usize, g: impl Fn(f64) -> c64) -> c64 {
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let h = (b - a) / n as f64;
        let mut sum = c64::new(0.0, 0.0);
        for i in 0..n {
            let mid = a + (i as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                sum += g(mid + 0.5 * h * x) * (0.5 * h * w);
            }
        }
        sum
    }

    /// Each fit is within its stated accuracy of `f` on `u >= 0` (to u = 1000, beyond which
    /// both and `f` are below 1e-6), and its coefficients sum to `f(0) = 1` within it.
    #[test]
    fn the_fits_match_the_function_they_replace() {
        for (fit, bound) in [
            (Approximation::Laschka, 1.35e-3),
            (Approximation::Desmarais, 2.6e-5),
        ] {
            let worst = (0..1_000_000)
                .map(|i| {
                    let u = i as f64 * 1e-3;
                    (fit.fit(u) - f(u)).abs()
                })
                .fold(0.0, f64::max);
            assert!(worst < bound, "{fit:?}: {worst}");
            assert!((fit.fit(0.0) - 1.0).abs() < bound, "{fit:?}");
        }
    }

    /// I1 and I2 against direct quadrature of their definitions (to u = 400, where the
    /// integrands' tails are below 1e-7), for u1 on both sides of 0 and k1 from 0 to 3: within
    /// what Laschka's fit costs, `(1 + k1 + k1^2) 1.35e-3 / c`.
    #[test]
    fn i1_and_i2_equal_their_integrals() {
        for &u1 in &[-3.0, -0.7, 0.0, 0.4, 2.5] {
            for &k1 in &[0.0, 0.1, 0.8, 3.0] {
                let [i1, i2] = integrals(u1, k1, Approximation::Laschka);
                for (p, value) in [(1.5, i1), (2.5, i2)] {
                    let exact = quadrature(u1, 400.0, 4_000, |u| {
                        c64::new(0.0, -k1 * u).exp() / (1.0 + u * u).powf(p)
                    });
                    let tolerance = (1.0 + k1 + k1 * k1) * 1.35e-3 / LASCHKA_C;
                    assert!(
                        (value - exact).norm() < tolerance,
                        "u1 {u1}, k1 {k1}, power {p}: {value} against {exact}"
                    );
                }
            }
        }
    }

    /// At k1 = 0 the integrals are exact: `I1 = f(u1)` and `I2 = (2 f(u1) - u1 (1 + u1^2)^(-3/2))
    /// / 3` (the same by-parts identities, with nothing left to approximate).
    #[test]
    fn the_steady_integrals_are_closed_forms() {
        for &u1 in &[-2.0, -0.3, 0.0, 0.6, 4.0] {
            let [i1, i2] = integrals(u1, 0.0, Approximation::Desmarais);
            let root = (1.0 + u1 * u1).sqrt();
            let i2_exact = (2.0 * f(u1) - u1 / (root * root * root)) / 3.0;
            // For u1 < 0 via the reflection: I(u1) = 2 I(0) - I(-u1), with f(0) = 1.
            assert!(
                (i1.re - f(u1)).abs() < 1e-12 && i1.im.abs() < 1e-12,
                "{u1}: {i1}"
            );
            assert!(
                (i2.re - i2_exact).abs() < 1e-12 && i2.im.abs() < 1e-12,
                "{u1}: {i2}"
            );
        }
    }

    /// Landahl's kernel at omega = 0 is the steady one: K1 = 1 + x0 / R and
    /// K2 = -2 - (x0 / R)(2 + beta^2 r1^2 / R^2), ahead of, beside and behind the sending point,
    /// at Mach 0 and 0.8 (the algebra in the module docs' identity `sqrt(1 + u1^2) =
    /// (R - M x0) / (beta^2 r1)`).
    #[test]
    fn the_kernel_at_zero_frequency_is_the_steady_kernel() {
        for &mach in &[0.0, 0.5, 0.8] {
            for &(x0, r1) in &[(-3.0, 0.5), (0.0, 1.0), (0.7, 0.2), (5.0, 1.5), (0.3, 4.0)] {
                let k = kernel(x0, r1, 0.0, mach, Approximation::Desmarais);
                let scale = 1.0 + k.k20.abs();
                assert!((k.k1.re - k.k10).abs() < 1e-12, "{mach} {x0} {r1}: {k:?}");
                assert!(
                    (k.k2.re - k.k20).abs() < 1e-12 * scale,
                    "{mach} {x0} {r1}: {k:?}"
                );
                assert!(k.k1.im.abs() < 1e-12 && k.k2.im.abs() < 1e-12);
            }
        }
    }

    /// The shared-geometry kernel of the multi-frequency assembly gives the scalar kernel's
    /// values (the same equations reordered: one phase for every term, the reflection for
    /// `u1 < 0` without its own `exp`), on and off the axis, ahead of and behind the sender.
    #[test]
    fn the_kernel_of_many_frequencies_is_the_scalar_kernel() {
        for fit in [Approximation::Desmarais, Approximation::Laschka] {
            for &mach in &[0.0, 0.6, 0.85] {
                for &(x0, r1) in &[(-3.0, 0.5), (0.0, 1.0), (0.7, 0.2), (5.0, 1.5), (2.0, 0.0)] {
                    let geometry = KernelGeometry::new(x0, r1, mach, fit);
                    for &frequency in &[0.0, 0.05, 0.4, 2.5] {
                        let reference = kernel(x0, r1, frequency, mach, fit);
                        let (k1, k2) = geometry.at(frequency);
                        let scale = 1.0 + reference.k2.norm();
                        assert!(
                            (k1 - reference.k1).norm() < 1e-12 * scale,
                            "{k1} {reference:?}"
                        );
                        assert!(
                            (k2 - reference.k2).norm() < 1e-12 * scale,
                            "{k2} {reference:?}"
                        );
                        assert_eq!((geometry.k10, geometry.k20), (reference.k10, reference.k20));
                    }
                }
            }
        }
    }

    /// Far ahead of the sending point the kernel vanishes (no upstream influence at M < 1);
    /// far behind it on its own line it tends to the limits `K1 = 2`, `K2 = -4` with the
    /// retardation `exp(-i omega x0 / U)`; and the r1 -> 0 limit is continuous.
    #[test]
    fn the_kernel_s_limits() {
        let fit = Approximation::Desmarais;
        let ahead = kernel(-1e4, 1.0, 0.3, 0.6, fit);
        assert!(
            ahead.k1.norm() < 1e-3 && ahead.k2.norm() < 1e-3,
            "{ahead:?}"
        );
        let x0 = 2.0;
        let near = kernel(x0, 1e-7, 0.3, 0.6, fit);
        let on = kernel(x0, 0.0, 0.3, 0.6, fit);
        let retard = c64::new(0.0, -0.3 * x0).exp();
        assert!((on.k1 - retard * 2.0).norm() < 1e-12);
        assert!((near.k1 - on.k1).norm() < 1e-5, "{near:?} against {on:?}");
        assert!((near.k2 - on.k2).norm() < 1e-5, "{near:?} against {on:?}");
    }
}

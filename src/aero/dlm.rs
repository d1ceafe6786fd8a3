//! The doublet-lattice method (DLM, issue 20; DESIGN.md §4b): the oscillatory kernel of the
//! subsonic lifting-surface integral equation, whose increment over the steady kernel the DLM
//! adds to the vortex lattice (the steady part stays the VLM's horseshoes).
//!
//! This part is the kernel itself, in Landahl's closed form (Landahl 1967, "Kernel function for
//! nonplanar oscillating surfaces in a subsonic flow", AIAA J. 5(5); as written in Rodden,
//! Giesing and Kálmán 1972, AGARD-CP-80, and Rodden, Taylor and McIntosh 1998, J. Aircraft
//! 35(5)). For a receiving point at `(x0, y0, z0)` from a sending point, with `r1 = sqrt(y0^2 +
//! z0^2)`, `beta^2 = 1 - M^2`, `R = sqrt(x0^2 + beta^2 r1^2)`, `k1 = omega r1 / U` and
//! `u1 = (M R - x0) / (beta^2 r1)`, the kernel is
//! `K = exp(-i omega x0 / U) (K1 T1 / r1^2 + K2 T2 / r1^4)` with
//!
//! - `K1 = I1 + M r1 e^(-i k1 u1) / (R sqrt(1 + u1^2))`,
//! - `K2 = -3 I2 - i k1 M^2 r1^2 e^(-i k1 u1) / (R^2 sqrt(1 + u1^2)) - (M r1 / R) e^(-i k1 u1)
//!   ((1 + u1^2) beta^2 r1^2 / R^2 + 2 + M r1 u1 / R) / (1 + u1^2)^(3/2)`,
//! - `I1 = int_u1^inf e^(-i k1 u) (1 + u^2)^(-3/2) du`, `I2` the same with the power `-5/2`,
//!
//! and `T1`, `T2` the dihedral factors of the two boxes. At `omega = 0` it is the steady kernel,
//! `K10 = 1 + x0 / R`, `K20 = -2 - (x0 / R)(2 + beta^2 r1^2 / R^2)`.
//!
//! **I1 and I2.** Integrating by parts twice reduces both to
//! `I0 = int_u1^inf e^(-i k1 u) f(u) du` and `J0 = int_u1^inf u e^(-i k1 u) f(u) du` with
//! `f = 1 - u / sqrt(1 + u^2)` (derived in the comments of [`integrals`]), and `f` is replaced
//! by Laschka's eleven exponentials (Laschka 1963, the approximation Nastran's DLM uses), which
//! integrate in closed form; its error is at most 1.35e-3 (`tests` measure it). For `u1 < 0`,
//! the evenness of `(1 + u^2)^(-p)` gives `I(u1) = 2 Re I(0) - conj I(-u1)`.
//!
//! The sign convention is `e^(+i omega t)`: a quantity `A e^(i omega t)`, so the kernel's
//! retardation is `e^(-i omega x0 / U)`. Frequencies here are `omega / U` [1/m]; the CLI's
//! reduced frequency is Nastran's `k = omega c_ref / (2 U)`.

use faer::c64;

/// Laschka's fit `1 - u / sqrt(1 + u^2) ~ sum_n a_n exp(-n c u)` for `u >= 0` (n = 1..11).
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
fn f(u: f64) -> f64 {
    1.0 - u / (1.0 + u * u).sqrt()
}

/// Laschka's fit of [`f`], for `u >= 0`.
pub fn laschka(u: f64) -> f64 {
    LASCHKA_A
        .iter()
        .enumerate()
        .map(|(n, a)| a * (-((n + 1) as f64) * LASCHKA_C * u).exp())
        .sum()
}

/// `I1(u1, k1)` and `I2(u1, k1)` (module docs), for any `u1` and `k1 >= 0`.
pub fn integrals(u1: f64, k1: f64) -> [c64; 2] {
    if u1 >= 0.0 {
        return integrals_ahead(u1, k1);
    }
    let [a0, b0] = integrals_ahead(0.0, k1);
    let [a, b] = integrals_ahead(-u1, k1);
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
/// Laschka's terms give `I0 = e^(-i k1 u1) sum a_n e^(-n c u1) / (n c + i k1)` and
/// `J0 = e^(-i k1 u1) sum a_n e^(-n c u1) (u1 / (n c + i k1) + 1 / (n c + i k1)^2)`.
fn integrals_ahead(u1: f64, k1: f64) -> [c64; 2] {
    let phase = c64::new(0.0, -k1 * u1).exp();
    let (mut i0, mut j0) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
    for (n, a) in LASCHKA_A.iter().enumerate() {
        let s = c64::new((n + 1) as f64 * LASCHKA_C, k1);
        let term = a * (-((n + 1) as f64) * LASCHKA_C * u1).exp() / s;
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
pub fn kernel(x0: f64, r1: f64, frequency: f64, mach: f64) -> KernelFactors {
    let beta2 = 1.0 - mach * mach;
    let retard = c64::new(0.0, -frequency * x0).exp();
    if r1 <= 1e-12 * x0.abs().max(1e-300) {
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
    let [i1, i2] = integrals(u1, k1);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `int_a^b g` by composite Gauss-Legendre (5 points on each of `n` intervals).
    fn quadrature(a: f64, b: f64, n: usize, g: impl Fn(f64) -> c64) -> c64 {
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

    /// Laschka's fit is within its published accuracy of `f` everywhere on `u >= 0`, and
    /// its coefficients sum to `f(0) = 1` within it.
    #[test]
    fn laschka_fits_the_function_it_replaces() {
        let worst = (0..30_000)
            .map(|i| {
                let u = i as f64 * 1e-3;
                (laschka(u) - f(u)).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1.35e-3, "{worst}");
        assert!((LASCHKA_A.iter().sum::<f64>() - 1.0).abs() < 2e-5);
    }

    /// I1 and I2 against direct quadrature of their definitions (to u = 400, where the
    /// integrands' tails are below 1e-7), for u1 on both sides of 0 and k1 from 0 to 3: within
    /// what Laschka's fit costs, `(1 + k1 + k1^2) 1.35e-3 / c`.
    #[test]
    fn i1_and_i2_equal_their_integrals() {
        for &u1 in &[-3.0, -0.7, 0.0, 0.4, 2.5] {
            for &k1 in &[0.0, 0.1, 0.8, 3.0] {
                let [i1, i2] = integrals(u1, k1);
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
            let [i1, i2] = integrals(u1, 0.0);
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
                let k = kernel(x0, r1, 0.0, mach);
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

    /// Far ahead of the sending point the kernel vanishes (no upstream influence at M < 1);
    /// far behind it on its own line it tends to the limits `K1 = 2`, `K2 = -4` with the
    /// retardation `exp(-i omega x0 / U)`; and the r1 -> 0 limit is continuous.
    #[test]
    fn the_kernel_s_limits() {
        let ahead = kernel(-1e4, 1.0, 0.3, 0.6);
        assert!(
            ahead.k1.norm() < 1e-3 && ahead.k2.norm() < 1e-3,
            "{ahead:?}"
        );
        let x0 = 2.0;
        let near = kernel(x0, 1e-7, 0.3, 0.6);
        let on = kernel(x0, 0.0, 0.3, 0.6);
        let retard = c64::new(0.0, -0.3 * x0).exp();
        assert!((on.k1 - retard * 2.0).norm() < 1e-12);
        assert!((near.k1 - on.k1).norm() < 1e-5, "{near:?} against {on:?}");
        assert!((near.k2 - on.k2).norm() < 1e-5, "{near:?} against {on:?}");
    }
}

//! The doublet-lattice method (DLM, issue 20; DESIGN.md §4b): the oscillatory kernel of the
//! subsonic lifting-surface integral equation, whose increment over the steady kernel the DLM
//! adds to the vortex lattice (the steady part stays the VLM's horseshoes), integrated along
//! each box's doublet line ([`increment`]) and assembled into `A(k) = A_VLM + A_inc(k)`
//! ([`Oscillatory`], `A(k) dcp = -w`, the VLM's convention).
//!
//! **The kernel**, in Landahl's closed form (Landahl 1967, "Kernel function for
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
//! `f = 1 - u / sqrt(1 + u^2)` (derived in the comments of `integrals_ahead`), and `f` is replaced
//! by a sum of exponentials ([`Approximation`]: Desmarais' twelve, which Rodden, Taylor and
//! McIntosh 1998 adopted and PanelAero's quartic DLM uses, error below 2.6e-5; or Laschka's
//! eleven, 1.35e-3), which integrate in closed form. For `u1 < 0`, the evenness of
//! `(1 + u^2)^(-p)` gives `I(u1) = 2 Re I(0) - conj I(-u1)`.
//!
//! **The box integral** (Rodden, Taylor and McIntosh 1998): the numerators
//! `P1 = (K1 e^(-i omega x0 / U) - K10) T1` and `P2 = (K2 e^(-i omega x0 / U) - K20) T2` are
//! fitted by quartics through five points of the doublet line (its ends, quarter points and
//! middle), whose integrals against `1 / r1^2` and `1 / r1^4` are taken in closed form near the
//! line, as finite parts within the box's plane (`|z| <= 1e-3 e`, where the non-planar term
//! vanishes), and by 16-point Gauss-Legendre beyond two half-widths, where the closed forms'
//! recurrences would cancel (both integrate the same quartic). `A_inc = c_box / (8 pi) (int P1 /
//! r1^2 + int P2 / r1^4)`, with the sign that makes `A(k)` continuous with the VLM's `A`;
//! `tests/dlm_reference.rs` checks it against PanelAero to 1e-6 (measured 1e-10).
//!
//! **Evaluation.** [`Oscillatory::assemble_many`] evaluates the kernel a SIMD vector of
//! receivers at a time ([`lanes`], issue 33: the same equations, about 10x faster on one table
//! and 6x on passes of ten), and [`increments`] one receiver at a time: the reference the
//! vector kernel is tested against, and [`Kernel::Scalar`] for `bench dlm`.
//!
//! The sign convention is `e^(+i omega t)`: a quantity `A e^(i omega t)`, so the kernel's
//! retardation is `e^(-i omega x0 / U)`. Frequencies here are `omega / U` [1/m]; the CLI's
//! reduced frequency is Nastran's `k = omega c_ref / (2 U)`.

mod lanes;

use super::lattice::{Lattice, LatticeModel, Panel};
use super::{AeroError, Symmetry};
use crate::geometry::Vec3;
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
    fn terms(self) -> impl Iterator<Item = (f64, f64)> {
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
fn f(u: f64) -> f64 {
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
fn integrals_ahead(u1: f64, k1: f64, fit: Approximation) -> [c64; 2] {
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
const MAX_TERMS: usize = 12;

/// The part of [`kernel`] that does not depend on the frequency, for one `(x0, r1)`: the
/// geometry, `u1`, and the fit's exponentials `a_n exp(-p_n |u1|)`, which a table of many
/// reduced frequencies shares ([`Oscillatory::assemble_many`]). [`Self::at`] then costs one or
/// two `sincos` and twelve reciprocals per frequency instead of [`kernel`]'s three or four
/// `sincos` and twelve to twenty-four `exp`.
struct KernelGeometry {
    x0: f64,
    r1: f64,
    k10: f64,
    k20: f64,
    /// `None` on the sending line's axis (`r1 = 0`, [`kernel`]'s limit).
    off_axis: Option<OffAxis>,
}

struct OffAxis {
    u1: f64,
    /// `|u1|`, `f(|u1|)` and `|u1| (1 + u1^2)^(-3/2)`.
    u: f64,
    f_u: f64,
    u_cubed_root: f64,
    /// `M r1 / R`, `sqrt(1 + u1^2)`, `M^2 r1^2 / (R^2 root)` and the last term's factor of K2.
    m_r1_r: f64,
    root: f64,
    k2_phase: f64,
    k2_tail: f64,
    /// `p_n`, `a_n` and `a_n exp(-p_n |u1|)`.
    p: [f64; MAX_TERMS],
    a: [f64; MAX_TERMS],
    a_decayed: [f64; MAX_TERMS],
}

impl KernelGeometry {
    fn new(x0: f64, r1: f64, mach: f64, fit: Approximation) -> Self {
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
    fn at(&self, frequency: f64) -> (c64, c64) {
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

/// A box's doublet line in its own frame: the 1/4-chord line's midpoint, half-width `e` in the
/// box's plane, sweep `tan(Lambda)`, dihedral `gamma` (its spanwise unit vector is
/// `(tan Lambda, cos gamma, sin gamma)` per unit of `eta`), and the box's chord.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubletLine {
    pub mid: Vec3,
    pub half_width: f64,
    pub tan_sweep: f64,
    pub cos_dihedral: f64,
    pub sin_dihedral: f64,
    pub chord: f64,
}

/// A receiving point: the box's 3/4-chord point and its dihedral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receiver {
    pub point: Vec3,
    pub cos_dihedral: f64,
    pub sin_dihedral: f64,
}

/// The spanwise unit vector of a box with upward normal `n`: `n x x` in the y-z plane, so that
/// (x, spanwise, n) is right-handed whichever side of the aircraft the box is on.
fn dihedral_of(normal: Vec3) -> (f64, f64) {
    let (c, s) = (normal.z, -normal.y);
    let norm = (c * c + s * s).sqrt();
    (c / norm, s / norm)
}

impl DoubletLine {
    /// The line of `panel`'s bound vortex, mirrored to the port side when `mirrored`.
    pub fn of(panel: &Panel, mirrored: bool) -> Self {
        let flip = |v: Vec3| if mirrored { v.mirrored() } else { v };
        let (a, b) = (flip(panel.vortex[0]), flip(panel.vortex[1]));
        let normal = flip(panel.normal);
        let (cos_dihedral, sin_dihedral) = dihedral_of(normal);
        let span = |v: Vec3| v.y * cos_dihedral + v.z * sin_dihedral;
        let (minus, plus) = if span(b) >= span(a) { (a, b) } else { (b, a) };
        let half_width = 0.5 * ((plus.y - minus.y).powi(2) + (plus.z - minus.z).powi(2)).sqrt();
        Self {
            mid: minus.lerp(plus, 0.5),
            half_width,
            tan_sweep: (plus.x - minus.x) / (2.0 * half_width),
            cos_dihedral,
            sin_dihedral,
            chord: panel.chord,
        }
    }

    fn point_at(&self, eta: f64) -> Vec3 {
        Vec3::new(
            self.mid.x + eta * self.tan_sweep,
            self.mid.y + eta * self.cos_dihedral,
            self.mid.z + eta * self.sin_dihedral,
        )
    }
}

impl Receiver {
    pub fn of(panel: &Panel) -> Self {
        let (cos_dihedral, sin_dihedral) = dihedral_of(panel.normal);
        Self {
            point: panel.j,
            cos_dihedral,
            sin_dihedral,
        }
    }
}

/// The five points of the quartic fit along a doublet line, in units of its half-width.
const QUARTIC_POINTS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];

/// A receiving point farther than this many half-widths from the line's midpoint is integrated
/// by Gauss-Legendre quadrature instead of the closed forms, whose recurrences lose digits to
/// cancellation far away (both integrate the same quartic exactly, to round-off).
const FAR_FIELD: f64 = 2.0;

/// A receiving point this close to the sending box's plane (relative to its half-width) is in
/// it: the planar integrals are taken as finite parts and the non-planar term vanishes
/// (Rodden, Taylor and McIntosh 1998; Nastran's value).
const PLANAR: f64 = 1e-3;

/// In the plane, a receiving point closer than this (relative to the half-width) to the end of
/// a doublet line's extension has no finite increment (see [`increment`]).
const EDGE_CORE: f64 = 1e-3;

/// The coefficients `[A, B, C, D, E]` of the quartic through `values` at
/// [`QUARTIC_POINTS`] times `e`.
fn quartic(values: [f64; 5], e: f64) -> [f64; 5] {
    let [p0, p1, p2, p3, p4] = values;
    let h = 0.5 * e;
    let (s1, s2) = ((p1 + p3) * 0.5 - p2, (p0 + p4) * 0.5 - p2);
    let (o1, o2) = ((p3 - p1) * 0.5, (p4 - p0) * 0.5);
    [
        p2,
        (o1 * 8.0 - o2) / (6.0 * h),
        (s1 * 16.0 - s2) / (12.0 * h * h),
        (o2 - o1 * 2.0) / (6.0 * h * h * h),
        (s2 - s1 * 4.0) / (12.0 * h * h * h * h),
    ]
}

/// The weights `g_k` with `int P(eta) w(eta) d eta = sum_k g_k P(eta_k)` for every quartic `P`
/// through the values at [`QUARTIC_POINTS`], from the moments `moments[n] = int eta^n w d eta`:
/// the quartic's coefficients are linear in its values, so the integral is too.
fn quartic_weights(moments: [f64; 5], e: f64) -> [f64; 5] {
    std::array::from_fn(|k| {
        let mut unit = [0.0; 5];
        unit[k] = 1.0;
        quartic(unit, e)
            .iter()
            .zip(&moments)
            .map(|(c, m)| c * m)
            .sum()
    })
}

/// `F_n = int_-e^e eta^n / ((eta - y)^2 + z^2) d eta` and `H_n` with the square of the
/// denominator, n = 0..4, in closed form (a finite part where `z = 0` and `|y| < e`; at
/// `z = 0`, `|y| = e` it diverges, which [`increment`] keeps it from). With
/// `eta^2 = Q + 2 y eta - (y^2 + z^2)`: `F_n = int eta^(n-2) + 2 y F_(n-1) - (y^2 + z^2) F_(n-2)`,
/// and `H_n = -dF_n / d(z^2)`: `H_n = 2 y H_(n-1) + F_(n-2) - (y^2 + z^2) H_(n-2)`.
fn line_integrals(y: f64, z: f64, e: f64) -> ([f64; 5], [f64; 5]) {
    let s = z * z;
    let (ta, tb) = (-e - y, e - y);
    let moment = |m: usize| {
        if m.is_multiple_of(2) {
            2.0 * e.powi(m as i32 + 1) / (m as f64 + 1.0)
        } else {
            0.0
        }
    };
    let mut f = [0.0; 5];
    let mut h = [0.0; 5];
    if s == 0.0 {
        f[0] = 1.0 / ta - 1.0 / tb;
    } else {
        let az = z.abs();
        f[0] = ((tb / az).atan() - (ta / az).atan()) / az;
        h[0] = (tb / (tb * tb + s) - ta / (ta * ta + s)) / (2.0 * s) + f[0] / (2.0 * s);
        h[1] = -0.5 / (tb * tb + s) + 0.5 / (ta * ta + s) + y * h[0];
    }
    f[1] = y * f[0] + 0.5 * ((tb * tb + s) / (ta * ta + s)).ln();
    let r2 = y * y + s;
    for n in 2..5 {
        f[n] = moment(n - 2) + 2.0 * y * f[n - 1] - r2 * f[n - 2];
        if s != 0.0 {
            h[n] = 2.0 * y * h[n - 1] + f[n - 2] - r2 * h[n - 2];
        }
    }
    (f, h)
}

/// The moments `int_-e^e eta^n / ((eta - y)^2 + z^2)^power d eta`, n = 0..4, by 16-point
/// Gauss-Legendre: the far field, where the integrand is smooth.
fn far_moments(y: f64, z: f64, e: f64, power: i32) -> [f64; 5] {
    let mut moments = [0.0; 5];
    for (x, w) in GAUSS_16.iter() {
        for sign in [-1.0, 1.0] {
            let eta = sign * x * e;
            let q = (eta - y) * (eta - y) + z * z;
            let weight = w * e / if power == 1 { q } else { q * q };
            let mut power_of_eta = 1.0;
            for m in &mut moments {
                *m += weight * power_of_eta;
                power_of_eta *= eta;
            }
        }
    }
    moments
}

/// The positive nodes and weights of 16-point Gauss-Legendre on [-1, 1].
const GAUSS_16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

/// The DLM increment of the normalwash at `receiver` per unit `dcp` on the box of `line`, in
/// the units of the steady matrix `A = D diag(c / 2)` (`A dcp = -w`):
/// `chord / (8 pi) int (P1 / r1^2 + P2 / r1^4) d eta`, with `P1 = (K1 - K10) T1` and
/// `P2 = (K2 - K20) T2` (retardation included) fitted by quartics in `eta` (Rodden, Taylor and
/// McIntosh 1998). `frequency` is `omega / U` [1/m]; `fit` approximates `I1` and `I2`. `None`
/// where the receiver lies in the box's plane on the extension of the line's end, where the
/// finite part diverges (as `1 / (e - |y|)`).
pub fn increment(
    receiver: &Receiver,
    line: &DoubletLine,
    frequency: f64,
    mach: f64,
    fit: Approximation,
) -> Option<c64> {
    let mut out = [c64::new(0.0, 0.0)];
    increments(receiver, line, &[frequency], mach, fit, &mut out)?;
    Some(out[0])
}

/// [`increment`] at every frequency of `frequencies`, added to `out` (one per frequency). The
/// geometry, the kernel's exponentials and the quartic's integration weights do not depend on
/// the frequency and are computed once.
pub fn increments(
    receiver: &Receiver,
    line: &DoubletLine,
    frequencies: &[f64],
    mach: f64,
    fit: Approximation,
    out: &mut [c64],
) -> Option<()> {
    assert_eq!(out.len(), frequencies.len(), "one increment per frequency");
    let Pair {
        y,
        z,
        cos_rel,
        sin_rel,
        g1,
        g2,
    } = Pair::new(receiver, line)?;
    let e = line.half_width;
    let scale = line.chord / (8.0 * std::f64::consts::PI);
    for (k, fraction) in QUARTIC_POINTS.iter().enumerate() {
        let eta = fraction * e;
        let at = line.point_at(eta);
        let x0 = receiver.point.x - at.x;
        let r1 = ((y - eta) * (y - eta) + z * z).sqrt();
        let geometry = KernelGeometry::new(x0, r1, mach, fit);
        let w2 = g2[k] * scale * z * (z * cos_rel - (y - eta) * sin_rel);
        for (value, &frequency) in out.iter_mut().zip(frequencies) {
            let (k1, k2) = geometry.at(frequency);
            *value += (k1 - geometry.k10) * g1[k];
            if w2 != 0.0 {
                *value += (k2 - geometry.k20) * w2;
            }
        }
    }
    Some(())
}

/// What one receiver and one doublet line share at every frequency: the receiver in the
/// line's frame (`y` along it, `z` normal to its plane, 0 within [`PLANAR`]), the relative
/// dihedral, and the quartic's integration weights: `g1` (with `chord / (8 pi)` and the
/// planar factor `cos_rel`) against `1 / r1^2`, `g2` against `1 / r1^4` (0 in the plane).
struct Pair {
    y: f64,
    z: f64,
    cos_rel: f64,
    sin_rel: f64,
    g1: [f64; 5],
    g2: [f64; 5],
}

impl Pair {
    /// `None` where the receiver lies in the box's plane on the extension of the line's end
    /// ([`increment`]).
    fn new(receiver: &Receiver, line: &DoubletLine) -> Option<Self> {
        let e = line.half_width;
        let d = receiver.point - line.mid;
        let (cs, ss) = (line.cos_dihedral, line.sin_dihedral);
        let y = d.y * cs + d.z * ss;
        let mut z = d.z * cs - d.y * ss;
        // The dihedral of the receiver relative to the sender.
        let cos_rel = receiver.cos_dihedral * cs + receiver.sin_dihedral * ss;
        let sin_rel = receiver.sin_dihedral * cs - receiver.cos_dihedral * ss;
        let planar = z.abs() <= PLANAR * e;
        if planar {
            z = 0.0;
            // In the plane, a receiving point on the extension of the line's end (coplanar
            // surfaces with staggered strips) makes the finite part diverge.
            if (y.abs() - e).abs() < EDGE_CORE * e {
                return None;
            }
        }
        // int P1 / r1^2 = sum_k g1_k P1(eta_k), and likewise P2 with 1 / r1^4.
        let far = y * y + z * z > (FAR_FIELD * e).powi(2);
        let (f_moments, h_moments) = if far {
            (far_moments(y, z, e, 1), far_moments(y, z, e, 2))
        } else {
            line_integrals(y, z, e)
        };
        let scale = line.chord / (8.0 * std::f64::consts::PI);
        Some(Self {
            y,
            z,
            cos_rel,
            sin_rel,
            g1: quartic_weights(f_moments, e).map(|g| g * scale * cos_rel),
            g2: if planar {
                [0.0; 5]
            } else {
                quartic_weights(h_moments, e)
            },
        })
    }
}

/// How the kernel's increments are evaluated: both give the same matrix to round-off
/// (`lanes::tests`), and `bench dlm` times them side by side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// A SIMD vector of receivers at a time ([`lanes`]): the default.
    Lanes,
    /// One receiver at a time through [`increments`]: the reference, and the code before
    /// issue 33.
    Scalar,
}

/// The oscillatory influence matrix at one reduced frequency: `A(k) = A_VLM + A_inc(k)`
/// (complex, column-major), with the half model's images as the VLM takes them.
pub struct Oscillatory {
    pub matrix: faer::Mat<c64>,
    /// `omega / U` [1/m].
    pub frequency: f64,
    pub mach: f64,
}

impl Oscillatory {
    /// Assembles `A(k)` for `frequency = omega / U` [1/m]: the steady matrix of
    /// [`super::Influence`] plus [`increment`] for every pair, columns in parallel. At
    /// `frequency = 0` the increment is zero (`K1 = K10`, `K2 = K20`) and is not computed.
    pub fn assemble(
        lattice: &Lattice,
        mach: f64,
        frequency: f64,
        symmetry: Symmetry,
        fit: Approximation,
    ) -> Result<Self, AeroError> {
        let mut one = Self::assemble_many(lattice, mach, &[frequency], symmetry, fit)?;
        Ok(one.remove(0))
    }

    /// [`Self::assemble`] at every frequency of `frequencies`, in one pass over the pairs of
    /// panels: what does not depend on the frequency (the geometry, the kernel's exponentials,
    /// the steady matrix) is computed once for all of them, a SIMD vector of receivers at a
    /// time ([`Kernel::Lanes`]).
    pub fn assemble_many(
        lattice: &Lattice,
        mach: f64,
        frequencies: &[f64],
        symmetry: Symmetry,
        fit: Approximation,
    ) -> Result<Vec<Self>, AeroError> {
        Self::assemble_many_with(lattice, mach, frequencies, symmetry, fit, Kernel::Lanes)
    }

    /// [`Self::assemble_many`] with the kernel evaluated by `kernel`.
    pub fn assemble_many_with(
        lattice: &Lattice,
        mach: f64,
        frequencies: &[f64],
        symmetry: Symmetry,
        fit: Approximation,
        kernel: Kernel,
    ) -> Result<Vec<Self>, AeroError> {
        use rayon::prelude::*;
        let steady = super::Influence::assemble(lattice, mach, symmetry)?;
        let n = lattice.len();
        let receivers: Vec<Receiver> = lattice.panels.iter().map(Receiver::of).collect();
        let receiver_lanes = lanes::ReceiverLanes::new(&receivers);
        let image = match (lattice.model, symmetry) {
            (LatticeModel::Full, _) => None,
            (LatticeModel::Half, Symmetry::Symmetric) => Some(1.0),
            (LatticeModel::Half, Symmetry::Antisymmetric) => Some(-1.0),
        };
        let oscillating: Vec<f64> = frequencies.iter().copied().filter(|f| *f != 0.0).collect();
        let m = oscillating.len();
        let arch = pulp::Arch::new();
        // Per sending panel: its column's increments, frequency-major (`[f * n + receiver]`).
        let columns: Vec<Vec<c64>> = lattice
            .panels
            .par_iter()
            .enumerate()
            .map(|(sender, panel)| {
                let mut column = vec![c64::new(0.0, 0.0); m * n];
                if m == 0 {
                    return Ok(column);
                }
                let mut lines = vec![(DoubletLine::of(panel, false), 1.0)];
                if let Some(sign) = image {
                    lines.push((DoubletLine::of(panel, true), sign));
                }
                let edge = |receiver| AeroError::OnDoubletEdge { receiver, sender };
                match kernel {
                    Kernel::Lanes => arch
                        .dispatch(lanes::Column {
                            receivers: &receiver_lanes,
                            lines: &lines,
                            frequencies: &oscillating,
                            mach,
                            fit,
                            column: &mut column,
                        })
                        .map_err(edge)?,
                    Kernel::Scalar => {
                        let mut one = vec![c64::new(0.0, 0.0); m];
                        for (receiver, r) in receivers.iter().enumerate() {
                            for (line, sign) in &lines {
                                one.fill(c64::new(0.0, 0.0));
                                increments(r, line, &oscillating, mach, fit, &mut one)
                                    .ok_or_else(|| edge(receiver))?;
                                for (f, value) in one.iter().enumerate() {
                                    column[f * n + receiver] += *value * *sign;
                                }
                            }
                        }
                    }
                }
                Ok(column)
            })
            .collect::<Result<_, AeroError>>()?;
        let a = steady.matrix();
        let mut next = 0;
        Ok(frequencies
            .iter()
            .map(|&frequency| {
                let matrix = if frequency == 0.0 {
                    faer::Mat::from_fn(n, n, |r, c| c64::new(a[(r, c)], 0.0))
                } else {
                    let f = next;
                    next += 1;
                    faer::Mat::from_fn(n, n, |r, c| {
                        c64::new(a[(r, c)], 0.0) + columns[c][f * n + r]
                    })
                };
                Self {
                    matrix,
                    frequency,
                    mach,
                }
            })
            .collect())
    }

    /// `dcp = -A(k)^-1 w` for one complex downwash per panel.
    ///
    /// # Panics
    /// When `w` does not have one value per panel (the CLI checks the file first).
    pub fn dcp(&self, w: &[c64]) -> Vec<c64> {
        use faer::linalg::solvers::Solve;
        assert_eq!(w.len(), self.matrix.nrows(), "one downwash per panel");
        let rhs = faer::Mat::from_fn(w.len(), 1, |i, _| -w[i]);
        let x = self.matrix.partial_piv_lu().solve(&rhs);
        (0..w.len()).map(|i| x[(i, 0)]).collect()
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

//! The box integral (module docs of [`super`], "The box integral"): a box's doublet line and
//! a receiving point in its frame, the quartic fit of the kernel's numerators through five
//! points of the line, its integrals against `1 / r1^2` and `1 / r1^4` (closed forms near the
//! line, Gauss-Legendre beyond [`FAR_FIELD`] half-widths), and the scalar increments
//! ([`increment`], [`increments`]) the vector kernel is tested against.

use super::kernel::{Approximation, KernelGeometry};
use crate::aero::lattice::Panel;
use crate::geometry::Vec3;
use faer::c64;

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
pub(super) const QUARTIC_POINTS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];

/// A receiving point farther than this many half-widths from the line's midpoint is integrated
/// by Gauss-Legendre quadrature instead of the closed forms, whose recurrences lose digits to
/// cancellation far away (both integrate the same quartic exactly, to round-off).
pub(super) const FAR_FIELD: f64 = 2.0;

/// A receiving point this close to the sending box's plane (relative to its half-width) is in
/// it: the planar integrals are taken as finite parts and the non-planar term vanishes
/// (Rodden, Taylor and McIntosh 1998; Nastran's value).
pub(super) const PLANAR: f64 = 1e-3;

/// In the plane, a receiving point closer than this (relative to the half-width) to the end of
/// a doublet line's extension has no finite increment (see [`increment`]).
const EDGE_CORE: f64 = 1e-3;

/// The coefficients `[A, B, C, D, E]` of the quartic through `values` at
/// [`QUARTIC_POINTS`] times `e`.
pub(super) fn quartic(values: [f64; 5], e: f64) -> [f64; 5] {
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
pub(super) fn far_moments(y: f64, z: f64, e: f64, power: i32) -> [f64; 5] {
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
pub(super) const GAUSS_16: [(f64, f64); 8] = [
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
pub(super) struct Pair {
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) cos_rel: f64,
    pub(super) sin_rel: f64,
    pub(super) g1: [f64; 5],
    pub(super) g2: [f64; 5],
}

impl Pair {
    /// `None` where the receiver lies in the box's plane on the extension of the line's end
    /// ([`increment`]).
    pub(super) fn new(receiver: &Receiver, line: &DoubletLine) -> Option<Self> {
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

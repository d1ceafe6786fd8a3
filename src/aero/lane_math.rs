//! `exp(-x)` and `sin`, `cos` a SIMD vector at a time, for the DLM kernel's lanes
//! ([`super::dlm`]'s `lanes`).
//!
//! pulp's [`Simd`] has arithmetic, comparisons and selects but no transcendental functions, and
//! the DLM kernel needs one exponential per kernel point and two `sincos` per frequency. Both
//! are written here with arithmetic alone, so they run at every level pulp dispatches to
//! (AVX-512, AVX2, NEON, scalar), lane by lane with the same operations, so a lane's value does
//! not depend on the SIMD width (a fused multiply-add rounds once wherever it runs: in the
//! vector units, in the FPU's `fma`, or in the C library's software `fma` at pulp's scalar level
//! on an x86 CPU without FMA, which is correct and slow).
//!
//! - **Rounding to an integer** adds and subtracts `1.5 * 2^52`: within `|x| < 2^51` the sum's
//!   last place is 1, so the addition rounds `x` to the nearest integer (ties to even).
//! - **`exp(-x)`**, `0 <= x <= 700`: `x = n ln 2 + r` with `n` the nearest integer, `ln 2` in a
//!   32-bit head and a tail so that `n ln2_head` is exact (Cody and Waite 1980), `|r| <= ln 2 / 2`;
//!   `exp(-r)` by its Taylor series to the 13th power (truncation below 4e-18), and `2^-n` as a
//!   product of exact powers `2^-(2^j)` chosen by `n`'s ten binary digits (pulp has no integer
//!   shifts to build the exponent's bits). Beyond 700 the value is 0 (it is below 1e-304).
//! - **`sin` and `cos`**, `|x| < 1e6`: `x = n pi/2 + r` with `pi/2` in three parts (two of 33
//!   bits, so `n` times each is exact for `|n| < 2^20`), `|r| <= pi/4`; Taylor series to the 17th
//!   and 18th powers (truncation below 1e-19), and the quadrant `n mod 4` choosing and signing
//!   them. The quadrant is `n - 4 round(n / 4 - 3/8)`: `n / 4 - 3/8` lies an eighth or more
//!   from a half-integer for every integer `n`, so the rounding is `floor(n / 4)` without ties,
//!   negative `n` included.
//!
//! `tests` check both against the standard library's functions over their ranges.

use pulp::Simd;

/// `1.5 * 2^52`: see the module docs.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `ln 2` as a 32-bit head and the rest (both exact binary fractions of `ln 2`).
const LN2_HEAD: f64 = 0.693_147_180_369_123_8;
const LN2_TAIL: f64 = 1.908_214_929_270_587_7e-10;
const INV_LN2: f64 = std::f64::consts::LOG2_E;

/// `pi / 2` in three parts, the first two of 33 bits.
const HALF_PI_1: f64 = 1.570_796_326_734_125_6;
const HALF_PI_2: f64 = 6.077_100_506_303_966e-11;
const HALF_PI_3: f64 = 2.022_266_248_795_950_6e-21;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;

/// Where `exp(-x)` is taken as 0.
const EXP_ZERO_BEYOND: f64 = 700.0;

/// `x` rounded to the nearest integer, for `|x| < 2^51`.
#[inline(always)]
fn round<S: Simd>(simd: S, x: S::f64s) -> S::f64s {
    let magic = simd.splat_f64s(ROUND_MAGIC);
    simd.sub_f64s(simd.add_f64s(x, magic), magic)
}

/// `sum_n coefficients[n] x^n` by Horner's rule, in fused multiply-adds.
#[inline(always)]
fn polynomial<S: Simd>(simd: S, x: S::f64s, coefficients: &[f64]) -> S::f64s {
    let mut value = simd.splat_f64s(coefficients[coefficients.len() - 1]);
    for &c in coefficients.iter().rev().skip(1) {
        value = simd.mul_add_f64s(value, x, simd.splat_f64s(c));
    }
    value
}

/// `1 / n!` for `n = 0..=18`.
const INVERSE_FACTORIALS: [f64; 19] = {
    let mut out = [1.0; 19];
    let mut n = 1;
    while n < 19 {
        out[n] = out[n - 1] / n as f64;
        n += 1;
    }
    out
};

/// `exp(-x)` for `x >= 0` (module docs); 0 beyond 700. A negative `x` gives a wrong value
/// (the scaling by `2^-n` covers `n >= 0` only): the callers pass `p |u1|`.
#[inline(always)]
pub fn exp_neg<S: Simd>(simd: S, x: S::f64s) -> S::f64s {
    let beyond = simd.greater_than_f64s(x, simd.splat_f64s(EXP_ZERO_BEYOND));
    let x = simd.min_f64s(x, simd.splat_f64s(EXP_ZERO_BEYOND));
    let n = round(simd, simd.mul_f64s(x, simd.splat_f64s(INV_LN2)));
    let r = simd.sub_f64s(
        simd.sub_f64s(x, simd.mul_f64s(n, simd.splat_f64s(LN2_HEAD))),
        simd.mul_f64s(n, simd.splat_f64s(LN2_TAIL)),
    );
    // exp(-r) = sum (-r)^k / k!, signs alternating.
    let mut taylor = [0.0; 14];
    for (k, t) in taylor.iter_mut().enumerate() {
        *t = if k.is_multiple_of(2) { 1.0 } else { -1.0 } * INVERSE_FACTORIALS[k];
    }
    let mut value = polynomial(simd, r, &taylor);
    // 2^-n from n's binary digits, largest first: n <= 700 / ln 2 < 1024.
    let mut rest = n;
    for j in (0..10).rev() {
        let digit = f64::from(1u32 << j);
        let has = simd.greater_than_or_equal_f64s(rest, simd.splat_f64s(digit));
        let factor = simd.select_f64s(
            has,
            simd.splat_f64s(2f64.powi(-(1 << j))),
            simd.splat_f64s(1.0),
        );
        value = simd.mul_f64s(value, factor);
        rest = simd.select_f64s(has, simd.sub_f64s(rest, simd.splat_f64s(digit)), rest);
    }
    simd.select_f64s(beyond, simd.splat_f64s(0.0), value)
}

/// The lanes where `x == value`. (A function, not a closure: a closure LLVM does not inline
/// is compiled without the caller's target features.)
#[inline(always)]
fn is<S: Simd>(simd: S, x: S::f64s, value: f64) -> S::m64s {
    simd.equal_f64s(x, simd.splat_f64s(value))
}

/// `(sin x, cos x)` for `|x| < 1e6` (module docs).
#[inline(always)]
pub fn sin_cos<S: Simd>(simd: S, x: S::f64s) -> (S::f64s, S::f64s) {
    let n = round(simd, simd.mul_f64s(x, simd.splat_f64s(TWO_OVER_PI)));
    let r = simd.sub_f64s(x, simd.mul_f64s(n, simd.splat_f64s(HALF_PI_1)));
    let r = simd.sub_f64s(r, simd.mul_f64s(n, simd.splat_f64s(HALF_PI_2)));
    let r = simd.sub_f64s(r, simd.mul_f64s(n, simd.splat_f64s(HALF_PI_3)));
    let r2 = simd.mul_f64s(r, r);
    // sin r = r sum (-1)^k r^2k / (2k + 1)!, cos r = sum (-1)^k r^2k / (2k)!.
    let sign = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    let sine: [f64; 9] = std::array::from_fn(|k| sign(k) * INVERSE_FACTORIALS[2 * k + 1]);
    let cosine: [f64; 10] = std::array::from_fn(|k| sign(k) * INVERSE_FACTORIALS[2 * k]);
    let s = simd.mul_f64s(r, polynomial(simd, r2, &sine));
    let c = polynomial(simd, r2, &cosine);
    // The quadrant n mod 4 (0..=3, for negative n too): n - 4 round(n / 4 - 3/8) (module docs).
    let quarter = round(
        simd,
        simd.sub_f64s(
            simd.mul_f64s(n, simd.splat_f64s(0.25)),
            simd.splat_f64s(0.375),
        ),
    );
    let quadrant = simd.sub_f64s(n, simd.mul_f64s(quarter, simd.splat_f64s(4.0)));
    let odd = simd.or_m64s(is(simd, quadrant, 1.0), is(simd, quadrant, 3.0));
    let (sin, cos) = (simd.select_f64s(odd, c, s), simd.select_f64s(odd, s, c));
    let negate_sin = simd.or_m64s(is(simd, quadrant, 2.0), is(simd, quadrant, 3.0));
    let negate_cos = simd.or_m64s(is(simd, quadrant, 1.0), is(simd, quadrant, 2.0));
    (
        simd.select_f64s(negate_sin, simd.neg_f64s(sin), sin),
        simd.select_f64s(negate_cos, simd.neg_f64s(cos), cos),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `lanes` on each value at pulp's scalar level and at this CPU's widest, in whole
    /// vectors, and returns both.
    fn both_levels(values: &[f64], lanes: LaneFn) -> [Vec<[f64; 2]>; 2] {
        struct Job<'a>(&'a [f64], LaneFn, &'a mut Vec<[f64; 2]>);
        impl pulp::WithSimd for Job<'_> {
            type Output = ();
            fn with_simd<S: Simd>(self, simd: S) {
                let Job(values, lanes, out) = self;
                let width = S::F64_LANES;
                for chunk in values.chunks(width) {
                    let x = simd.partial_load_f64s(chunk);
                    let (a, b) = match lanes {
                        LaneFn::Exp => (exp_neg(simd, x), x),
                        LaneFn::SinCos => sin_cos(simd, x),
                    };
                    let (mut a_out, mut b_out) = ([0.0; 8], [0.0; 8]);
                    simd.partial_store_f64s(&mut a_out[..width], a);
                    simd.partial_store_f64s(&mut b_out[..width], b);
                    out.extend((0..chunk.len()).map(|i| [a_out[i], b_out[i]]));
                }
            }
        }
        let mut scalar = Vec::new();
        pulp::WithSimd::with_simd(Job(values, lanes, &mut scalar), pulp::Scalar::new());
        let mut wide = Vec::new();
        pulp::Arch::new().dispatch(Job(values, lanes, &mut wide));
        [scalar, wide]
    }

    #[derive(Clone, Copy)]
    enum LaneFn {
        Exp,
        SinCos,
    }

    /// `exp(-x)` within 2 units in the last place of the standard library's on [0, 700]
    /// (relative 4.5e-16), 0 beyond, and the same at every SIMD width.
    #[test]
    fn exp_neg_is_the_standard_exponential() {
        let mut values: Vec<f64> = (0..200_000).map(|i| i as f64 * 0.0035).collect();
        values.extend([
            0.0,
            1e-300,
            1e-12,
            0.5 * std::f64::consts::LN_2,
            699.99,
            700.0,
        ]);
        let [scalar, wide] = both_levels(&values, LaneFn::Exp);
        for ((x, s), w) in values.iter().zip(&scalar).zip(&wide) {
            let exact = (-x).exp();
            assert!(
                (s[0] - exact).abs() <= 4.5e-16 * exact,
                "exp(-{x}): {} against {exact}",
                s[0]
            );
            assert_eq!(s[0].to_bits(), w[0].to_bits(), "exp(-{x}) differs by width");
        }
        let [beyond, _] = both_levels(&[700.5, 1e4, 1e300], LaneFn::Exp);
        assert!(beyond.iter().all(|v| v[0] == 0.0), "{beyond:?}");
    }

    /// `sin` and `cos` within 3e-16 of the standard library's (absolute, their values being at
    /// most 1) for |x| up to 2000, negative and positive, with the quadrants' edges, and the
    /// same at every SIMD width.
    #[test]
    fn sin_cos_are_the_standard_functions() {
        let quarter = std::f64::consts::FRAC_PI_4;
        let mut values: Vec<f64> = (-200_000..200_000).map(|i| i as f64 * 0.010_003).collect();
        values.extend((-40..40).map(|k| k as f64 * quarter));
        values.extend((-40..40).map(|k| k as f64 * quarter + 1e-9));
        let [scalar, wide] = both_levels(&values, LaneFn::SinCos);
        for ((x, s), w) in values.iter().zip(&scalar).zip(&wide) {
            assert!(
                (s[0] - x.sin()).abs() < 3e-16 && (s[1] - x.cos()).abs() < 3e-16,
                "{x}: ({}, {}) against ({}, {})",
                s[0],
                s[1],
                x.sin(),
                x.cos()
            );
            assert_eq!(
                (s[0].to_bits(), s[1].to_bits()),
                (w[0].to_bits(), w[1].to_bits()),
                "{x}"
            );
        }
    }
}

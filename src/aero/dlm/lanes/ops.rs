//! pulp's vector operations as always-inlined methods ([`Ops`]) and the complex vector
//! ([`Complex`]) the lane-parallel kernel computes in; each lane's arithmetic is the same at
//! every width (module docs of [`super`]).

use pulp::Simd;

/// pulp's operations as methods that are always inlined: a closure that LLVM leaves as a call
/// is compiled without the caller's target features, and each vector operation in it becomes a
/// call too (measured: a third of the kernel's time).
#[derive(Clone, Copy)]
pub(super) struct Ops<S: Simd>(pub(super) S);

/// A complex vector.
#[derive(Clone, Copy)]
pub(super) struct Complex<S: Simd> {
    pub(super) re: S::f64s,
    pub(super) im: S::f64s,
}

impl<S: Simd> Ops<S> {
    #[inline(always)]
    pub(super) fn splat(self, v: f64) -> S::f64s {
        self.0.splat_f64s(v)
    }
    #[inline(always)]
    pub(super) fn add(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.add_f64s(a, b)
    }
    #[inline(always)]
    pub(super) fn sub(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.sub_f64s(a, b)
    }
    #[inline(always)]
    pub(super) fn mul(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.mul_f64s(a, b)
    }
    #[inline(always)]
    pub(super) fn div(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.div_f64s(a, b)
    }
    /// `a b + c`, rounded once.
    #[inline(always)]
    pub(super) fn fma(self, a: S::f64s, b: S::f64s, c: S::f64s) -> S::f64s {
        self.0.mul_add_f64s(a, b, c)
    }
    /// `c - a b`, rounded once.
    #[inline(always)]
    pub(super) fn fnma(self, a: S::f64s, b: S::f64s, c: S::f64s) -> S::f64s {
        self.0.negate_mul_add_f64s(a, b, c)
    }
    #[inline(always)]
    pub(super) fn neg(self, a: S::f64s) -> S::f64s {
        self.0.neg_f64s(a)
    }
    #[inline(always)]
    pub(super) fn sqrt(self, a: S::f64s) -> S::f64s {
        self.0.sqrt_f64s(a)
    }
    #[inline(always)]
    pub(super) fn abs(self, a: S::f64s) -> S::f64s {
        self.0.abs_f64s(a)
    }
    #[inline(always)]
    pub(super) fn select(self, mask: S::m64s, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.select_f64s(mask, a, b)
    }
    #[inline(always)]
    pub(super) fn pick(self, mask: S::m64s, a: Complex<S>, b: Complex<S>) -> Complex<S> {
        Complex {
            re: self.select(mask, a.re, b.re),
            im: self.select(mask, a.im, b.im),
        }
    }
    /// `a b`, complex.
    #[inline(always)]
    pub(super) fn times(self, a: Complex<S>, b: Complex<S>) -> Complex<S> {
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
    pub(super) fn reflected(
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
    pub(super) fn scaled(self, a: Complex<S>, r: S::f64s) -> Complex<S> {
        Complex {
            re: self.mul(a.re, r),
            im: self.mul(a.im, r),
        }
    }
    /// Whether any lane of `mask` is set (a mask's layout differs by level, a bool, a bit or a
    /// lane of ones; as 1.0 or 0.0 it is the same everywhere).
    #[inline(always)]
    pub(super) fn any(self, mask: S::m64s) -> bool {
        let flagged = self.select(mask, self.splat(1.0), self.splat(0.0));
        self.0.reduce_max_f64s(flagged) > 0.0
    }
}

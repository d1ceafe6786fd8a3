//! The CPU's SIMD levels and the screening kernels' vector bodies, written once for every width
//! (DESIGN.md §5: AVX-512, AVX2+FMA, NEON and scalar, dispatched at run time).
//!
//! **Why `pulp`.** It is faer's own SIMD layer (already built into this binary through faer),
//! works on stable Rust, and gives what the kernels need and no more: a `Simd` token per
//! instruction set whose methods compile inside a `#[target_feature]` context, a run-time
//! check that builds the token only where the CPU has the features, and one generic body per
//! operation (`WithSimd`). `std::simd` is not stable; `multiversion` would clone whole
//! functions per target but leave the vector width to the autovectoriser, which scattered the
//! lane loops across rows (the reason the hand-written AVX-512 copy existed); `wide` has fixed
//! widths and no dispatch.
//!
//! **Layout.** Every vector the screening iterates is a [`Lane`] of 16 f32s, whatever the
//! level: one lane per weighting ([`super::pdhg`]) or per problem ([`super::pooled`]). A level
//! of `W` f32s per register holds a lane in `R = 16 / W` registers (AVX-512: 1, AVX2: 2, NEON:
//! 4, scalar: 16), and the products keep `B` lanes of accumulators in flight, with `R B = 8`
//! independent FMA chains (16 for scalar, which the compiler spreads over the baseline's
//! vector registers). The data, and so the arithmetic per lane, do not depend on the level;
//! only the rounding of fused against unfused multiply-adds does.
//!
//! **No libm in the loops.** The bodies use `mul_add_e` ("fused where the level has it"):
//! an FMA on AVX2, AVX-512 and NEON, and `a * b + c` at the scalar level. `f32::mul_add`
//! without the `fma` target feature is a call into libm per element (measured 50x slower).
//!
//! **Choosing a level.** [`SimdLevel::from_env`] reads `DOWNWASH_SIMD` (`scalar`, `avx2`,
//! `avx512`, `neon`) to force a level for tests and measurements; unset, the best level the CPU
//! has. A level the CPU lacks, or an unknown name, is an error, never a silent downgrade.

use pulp::{Simd, WithSimd};

/// Lanes of a screening vector (weightings or problems iterated together).
pub const LANES: usize = 16;
pub type Lane = [f32; LANES];

/// The environment variable that forces a SIMD level.
pub const SIMD_VARIABLE: &str = "DOWNWASH_SIMD";

/// An instruction-set level the screening kernels run at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SimdLevel {
    /// Portable code (no target features beyond the build's baseline).
    Scalar,
    /// aarch64 Advanced SIMD, 4 f32s a register.
    Neon,
    /// x86-64-v3: AVX2 and FMA, 8 f32s a register.
    Avx2,
    /// x86-64-v4: AVX-512 F/BW/CD/DQ/VL, 16 f32s a register.
    Avx512,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SimdError {
    #[error("{SIMD_VARIABLE}={value}: not a SIMD level; use scalar, avx2, avx512 or neon")]
    Unknown { value: String },
    #[error("{SIMD_VARIABLE}={value}: this CPU does not have it; it has {available}")]
    Unavailable { value: String, available: String },
}

impl SimdLevel {
    /// Every level, lowest first.
    pub const ALL: [SimdLevel; 4] = [
        SimdLevel::Scalar,
        SimdLevel::Neon,
        SimdLevel::Avx2,
        SimdLevel::Avx512,
    ];

    /// The name `DOWNWASH_SIMD` takes and reports print.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Scalar => "scalar",
            SimdLevel::Neon => "neon",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }

    /// f32s per register.
    pub fn f32_lanes(self) -> usize {
        match self {
            SimdLevel::Scalar => 1,
            SimdLevel::Neon => 4,
            SimdLevel::Avx2 => 8,
            SimdLevel::Avx512 => 16,
        }
    }

    /// Whether this CPU runs the level.
    pub fn is_available(self) -> bool {
        match self {
            SimdLevel::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(target_arch = "aarch64")]
            SimdLevel::Neon => pulp::aarch64::Neon::try_new().is_some(),
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The levels this CPU runs, lowest first (scalar always).
    pub fn available() -> Vec<SimdLevel> {
        Self::ALL.into_iter().filter(|l| l.is_available()).collect()
    }

    /// The best level this CPU runs.
    pub fn best() -> SimdLevel {
        *Self::available().last().unwrap_or(&SimdLevel::Scalar)
    }

    /// The level named `value`, if this CPU runs it.
    pub fn parse(value: &str) -> Result<SimdLevel, SimdError> {
        let level = Self::ALL
            .into_iter()
            .find(|l| l.name() == value.trim().to_ascii_lowercase())
            .ok_or_else(|| SimdError::Unknown {
                value: value.to_string(),
            })?;
        if !level.is_available() {
            return Err(SimdError::Unavailable {
                value: value.to_string(),
                available: Self::names(&Self::available()),
            });
        }
        Ok(level)
    }

    /// `DOWNWASH_SIMD`'s level, or [`SimdLevel::best`] when it is unset or empty.
    pub fn from_env() -> Result<SimdLevel, SimdError> {
        match std::env::var(SIMD_VARIABLE) {
            Ok(value) if !value.trim().is_empty() => Self::parse(&value),
            _ => Ok(Self::best()),
        }
    }

    /// `scalar, avx2`.
    pub fn names(levels: &[SimdLevel]) -> String {
        levels
            .iter()
            .map(|l| l.name())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Runs `kernel` at this level.
    ///
    /// # Panics
    /// When the CPU lacks the level: the constructors above hand out available levels only, so
    /// only a level built by hand can get here.
    pub fn run<K: LaneKernel>(self, kernel: K) -> K::Output {
        let dispatch = Dispatch(kernel);
        match self {
            SimdLevel::Scalar => Simd::vectorize(pulp::Scalar::new(), dispatch),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => pulp::x86::V3::try_new()
                .map(|simd| Simd::vectorize(simd, dispatch))
                .unwrap_or_else(|| panic!("{}", self.missing())),
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => pulp::x86::V4::try_new()
                .map(|simd| Simd::vectorize(simd, dispatch))
                .unwrap_or_else(|| panic!("{}", self.missing())),
            #[cfg(target_arch = "aarch64")]
            SimdLevel::Neon => pulp::aarch64::Neon::try_new()
                .map(|simd| Simd::vectorize(simd, dispatch))
                .unwrap_or_else(|| panic!("{}", self.missing())),
            #[allow(unreachable_patterns)]
            _ => panic!("{}", self.missing()),
        }
    }

    fn missing(self) -> String {
        format!(
            "SIMD level {} is not available on this CPU ({})",
            self.name(),
            Self::names(&Self::available())
        )
    }
}

impl std::fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A body generic over the level's token `S` and the registers per lane `R` (with `B` lanes
/// of accumulators per block of a product), run by [`SimdLevel::run`]. Everything it calls in
/// its loops must be `#[inline(always)]` to be compiled for the level.
pub trait LaneKernel {
    type Output;
    fn run<S: Simd, const R: usize, const B: usize>(self, simd: S) -> Self::Output;
}

struct Dispatch<K>(K);

impl<K: LaneKernel> WithSimd for Dispatch<K> {
    type Output = K::Output;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> K::Output {
        match S::F32_LANES {
            16 => self.0.run::<S, 1, 8>(simd),
            8 => self.0.run::<S, 2, 4>(simd),
            4 => self.0.run::<S, 4, 2>(simd),
            1 => self.0.run::<S, 16, 4>(simd),
            other => unreachable!("{other} f32s a register"),
        }
    }
}

/// A lane as `R` registers.
pub type Wide<S, const R: usize> = [<S as Simd>::f32s; R];

/// The lanes of `lanes` as registers.
#[inline(always)]
pub fn wide<S: Simd, const R: usize>(_: S, lanes: &[Lane]) -> &[Wide<S, R>] {
    let (registers, rest) = S::as_simd_f32s(lanes.as_flattened());
    debug_assert!(rest.is_empty());
    let (wide, rest) = registers.as_chunks::<R>();
    debug_assert!(rest.is_empty());
    wide
}

#[inline(always)]
pub fn wide_mut<S: Simd, const R: usize>(_: S, lanes: &mut [Lane]) -> &mut [Wide<S, R>] {
    let (registers, _) = S::as_mut_simd_f32s(lanes.as_flattened_mut());
    registers.as_chunks_mut::<R>().0
}

/// One lane as registers.
#[inline(always)]
pub fn lane<S: Simd, const R: usize>(simd: S, lane: &Lane) -> Wide<S, R> {
    wide::<S, R>(simd, std::slice::from_ref(lane))[0]
}

/// An entry of `K` as registers: one value for every lane (weightings share `K`) or one per
/// lane (a pool of problems).
pub trait Entry<S: Simd, const R: usize>: Copy {
    fn registers(self, simd: S) -> Wide<S, R>;
}

impl<S: Simd, const R: usize> Entry<S, R> for f32 {
    #[inline(always)]
    fn registers(self, simd: S) -> Wide<S, R> {
        [simd.splat_f32s(self); R]
    }
}

/// A per-lane entry, already as registers.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct PerLane<S: Simd, const R: usize>(pub Wide<S, R>);

impl<S: Simd, const R: usize> Entry<S, R> for PerLane<S, R> {
    #[inline(always)]
    fn registers(self, _: S) -> Wide<S, R> {
        self.0
    }
}

/// `K`'s entries as [`Entry`]s, row-major.
#[inline(always)]
pub fn per_lane<S: Simd, const R: usize>(simd: S, k: &[Lane]) -> &[PerLane<S, R>] {
    let wide = wide::<S, R>(simd, k);
    // SAFETY: `PerLane` is `#[repr(transparent)]` over `Wide`, so the slices have the same
    // layout and length.
    unsafe { std::slice::from_raw_parts(wide.as_ptr().cast::<PerLane<S, R>>(), wide.len()) }
}

/// What becomes of each column of `K' y` as soon as it is summed (fused into the product, so
/// that `K' y` is never stored).
pub trait ColumnStep<S: Simd, const R: usize> {
    fn column(&mut self, simd: S, c: usize, kty: Wide<S, R>);
}

/// What becomes of each row of `K x` as soon as it is summed.
pub trait RowStep<S: Simd, const R: usize> {
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>);
}

/// Stores each row or column.
pub struct Store<'a, S: Simd, const R: usize>(pub &'a mut [Wide<S, R>]);

impl<S: Simd, const R: usize> ColumnStep<S, R> for Store<'_, S, R> {
    #[inline(always)]
    fn column(&mut self, _: S, c: usize, kty: Wide<S, R>) {
        self.0[c] = kty;
    }
}

impl<S: Simd, const R: usize> RowStep<S, R> for Store<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, _: S, r: usize, kx: Wide<S, R>) {
        self.0[r] = kx;
    }
}

/// `K' y`, `(K' y)[c] = sum over r of K[r, c] y[r]` with `K` row-major (`columns` wide), each
/// column handed to `step`. Blocks of `B` columns keep `R B` FMA chains in flight; the last
/// `columns % B` columns (screening matrices are often only 5-10 columns wide) go as one block
/// of up to 3, their rows summed in interleaved partial sums for as many chains, or, past
/// 3 (only where `B` is 8), one at a time.
#[inline(always)]
pub fn transpose<S, const R: usize, const B: usize, E, C>(
    simd: S,
    k: &[E],
    columns: usize,
    y: &[Wide<S, R>],
    step: &mut C,
) where
    S: Simd,
    E: Entry<S, R>,
    C: ColumnStep<S, R>,
{
    let mut c = 0;
    while c + B <= columns {
        transpose_block::<S, R, B, 1, E, C>(simd, k, columns, y, c, step);
        c += B;
    }
    // The last columns as one block, so that `y` is read once more, not once per column.
    match columns - c {
        0 => {}
        1 => transpose_block::<S, R, 1, 4, E, C>(simd, k, columns, y, c, step),
        2 => transpose_block::<S, R, 2, 2, E, C>(simd, k, columns, y, c, step),
        3 => transpose_block::<S, R, 3, 1, E, C>(simd, k, columns, y, c, step),
        rest => {
            for j in 0..rest {
                transpose_block::<S, R, 1, 4, E, C>(simd, k, columns, y, c + j, step);
            }
        }
    }
}

/// Columns `c..c + N`, rows summed in `SPLIT` interleaved partial sums.
#[inline(always)]
fn transpose_block<S, const R: usize, const N: usize, const SPLIT: usize, E, C>(
    simd: S,
    k: &[E],
    columns: usize,
    y: &[Wide<S, R>],
    c: usize,
    step: &mut C,
) where
    S: Simd,
    E: Entry<S, R>,
    C: ColumnStep<S, R>,
{
    let zero = simd.splat_f32s(0.0);
    let mut acc = [[[zero; R]; N]; SPLIT];
    let (whole, rest) = y.as_chunks::<SPLIT>();
    for (g, group) in whole.iter().enumerate() {
        for s in 0..SPLIT {
            accumulate_row::<S, R, N, E>(
                simd,
                k,
                columns,
                c,
                g * SPLIT + s,
                &group[s],
                &mut acc[s],
            );
        }
    }
    for (s, yr) in rest.iter().enumerate() {
        let r = whole.len() * SPLIT + s;
        accumulate_row::<S, R, N, E>(simd, k, columns, c, r, yr, &mut acc[0]);
    }
    for j in 0..N {
        let mut total = acc[0][j];
        for partial in &acc[1..] {
            for i in 0..R {
                total[i] = simd.add_f32s(total[i], partial[j][i]);
            }
        }
        step.column(simd, c + j, total);
    }
}

/// `acc[j] += K[r, c + j] y[r]` for the `N` columns of a block.
#[inline(always)]
fn accumulate_row<S: Simd, const R: usize, const N: usize, E: Entry<S, R>>(
    simd: S,
    k: &[E],
    columns: usize,
    c: usize,
    r: usize,
    yr: &Wide<S, R>,
    acc: &mut [Wide<S, R>; N],
) {
    let entries: &[E; N] = k[r * columns + c..r * columns + c + N]
        .try_into()
        .expect("a block of N entries");
    for j in 0..N {
        let a = entries[j].registers(simd);
        for i in 0..R {
            acc[j][i] = simd.mul_add_e_f32s(a[i], yr[i], acc[j][i]);
        }
    }
}

/// Rows `rows` of `K x`, `(K x)[r] = sum over c of K[r, c] x[c]`, each handed to `step`.
#[inline(always)]
pub fn forward<S, const R: usize, const B: usize, E, W>(
    simd: S,
    k: &[E],
    columns: usize,
    x: &[Wide<S, R>],
    rows: std::ops::Range<usize>,
    step: &mut W,
) where
    S: Simd,
    E: Entry<S, R>,
    W: RowStep<S, R>,
{
    let mut r = rows.start;
    while r + B <= rows.end {
        forward_block::<S, R, B, E, W>(simd, k, columns, x, r, step);
        r += B;
    }
    while r < rows.end {
        forward_block::<S, R, 1, E, W>(simd, k, columns, x, r, step);
        r += 1;
    }
}

#[inline(always)]
fn forward_block<S, const R: usize, const N: usize, E, W>(
    simd: S,
    k: &[E],
    columns: usize,
    x: &[Wide<S, R>],
    r: usize,
    step: &mut W,
) where
    S: Simd,
    E: Entry<S, R>,
    W: RowStep<S, R>,
{
    let x = &x[..columns];
    let rows: [&[E]; N] = std::array::from_fn(|i| &k[(r + i) * columns..(r + i + 1) * columns]);
    let mut acc = [[simd.splat_f32s(0.0); R]; N];
    for (c, xc) in x.iter().enumerate() {
        for i in 0..N {
            let a = rows[i][c].registers(simd);
            for l in 0..R {
                acc[i][l] = simd.mul_add_e_f32s(a[l], xc[l], acc[i][l]);
            }
        }
    }
    for (i, kx) in acc.into_iter().enumerate() {
        step.row(simd, r + i, kx);
    }
}

/// The primal step of a column: `x+ = clamp(x - tau K'y)` to the (scaled) box,
/// `x_bar = 2 x+ - x`, `x_sum += x+`.
pub struct Primal<'a, S: Simd, const R: usize> {
    pub tau: Wide<S, R>,
    pub lower: &'a [Wide<S, R>],
    pub upper: &'a [Wide<S, R>],
    pub x: &'a mut [Wide<S, R>],
    pub x_bar: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> ColumnStep<S, R> for Primal<'_, S, R> {
    #[inline(always)]
    fn column(&mut self, simd: S, c: usize, kty: Wide<S, R>) {
        let (lower, upper) = (self.lower[c], self.upper[c]);
        let (x, x_bar, sum) = (&mut self.x[c], &mut self.x_bar[c], &mut self.sum[c]);
        for i in 0..R {
            let old = x[i];
            let step = simd.negate_mul_add_e_f32s(self.tau[i], kty[i], old);
            let next = simd.min_f32s(simd.max_f32s(step, lower[i]), upper[i]);
            x_bar[i] = simd.sub_f32s(simd.add_f32s(next, next), old);
            x[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// The dual step of an objective row: `y+ = clamp(y + sigma (K x_bar + d), -w, w)`,
/// `y_sum += y+`.
pub struct DualObjective<'a, S: Simd, const R: usize> {
    pub sigma: Wide<S, R>,
    /// `d`, the scaled offsets.
    pub offset: &'a [Wide<S, R>],
    /// The dual bound `w` (the lane's weight, scaled).
    pub bound: &'a [Wide<S, R>],
    pub y: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> RowStep<S, R> for DualObjective<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>) {
        let (offset, bound) = (self.offset[r], self.bound[r]);
        let (y, sum) = (&mut self.y[r], &mut self.sum[r]);
        for i in 0..R {
            let v = simd.mul_add_e_f32s(self.sigma[i], simd.add_f32s(kx[i], offset[i]), y[i]);
            let next = simd.min_f32s(simd.max_f32s(v, simd.neg_f32s(bound[i])), bound[i]);
            y[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// The dual step of an interval row: `v = y + sigma K x_bar`,
/// `y+ = v - sigma clamp(v / sigma, lo - d, hi - d)`, `y_sum += y+`.
pub struct DualInterval<'a, S: Simd, const R: usize> {
    pub sigma: Wide<S, R>,
    pub inverse_sigma: Wide<S, R>,
    /// `[lo - d, hi - d]`, scaled.
    pub lo: &'a [Wide<S, R>],
    pub hi: &'a [Wide<S, R>],
    pub y: &'a mut [Wide<S, R>],
    pub sum: &'a mut [Wide<S, R>],
}

impl<S: Simd, const R: usize> RowStep<S, R> for DualInterval<'_, S, R> {
    #[inline(always)]
    fn row(&mut self, simd: S, r: usize, kx: Wide<S, R>) {
        let (lo, hi) = (self.lo[r], self.hi[r]);
        let (y, sum) = (&mut self.y[r], &mut self.sum[r]);
        for i in 0..R {
            let v = simd.mul_add_e_f32s(self.sigma[i], kx[i], y[i]);
            let p = simd.mul_f32s(v, self.inverse_sigma[i]);
            let p = simd.min_f32s(simd.max_f32s(p, lo[i]), hi[i]);
            let next = simd.negate_mul_add_e_f32s(self.sigma[i], p, v);
            y[i] = next;
            sum[i] = simd.add_f32s(sum[i], next);
        }
    }
}

/// What ranking a point needs, per row and lane, on the scaled rows.
pub struct RankRows<'a, S: Simd, const R: usize> {
    pub objective_rows: usize,
    pub offset: &'a [Wide<S, R>],
    /// Objective rows: the weight of `|row|` (the lane's weight over the row's scale).
    pub bound: &'a [Wide<S, R>],
    pub lo: &'a [Wide<S, R>],
    pub hi: &'a [Wide<S, R>],
    /// Interval rows: what turns a scaled row's excess into a relative violation.
    pub violation_weight: &'a [Wide<S, R>],
    /// The objective's constant part, weighted.
    pub constant: Wide<S, R>,
    pub violation_factor: f32,
    /// What multiplies the dual estimate in the penalty (`rank`).
    pub dual_factor: f32,
}

/// Every lane's rank and dual penalty from its rows `K x` (`kx`) and the dual estimate `y`
/// (read on the interval rows): the penalty is `dual_factor` times the sum over interval rows
/// of `|y_r|` times the row's excess, in objective units (the scaled rows' duals are the
/// multipliers of the scaled rows), and the rank is `objective + violation_factor *
/// violation + penalty`.
#[inline(always)]
pub fn rank<S: Simd, const R: usize>(
    simd: S,
    rows: &RankRows<'_, S, R>,
    kx: &[Wide<S, R>],
    y: &[Wide<S, R>],
) -> [Wide<S, R>; 2] {
    let n = kx.len();
    let m = rows.objective_rows.min(n);
    let (offset, bound) = (&rows.offset[..n], &rows.bound[..n]);
    let (lo, hi, weight) = (&rows.lo[..n], &rows.hi[..n], &rows.violation_weight[..n]);
    let y = &y[..n];
    let zero = simd.splat_f32s(0.0);
    let mut objective = rows.constant;
    let mut violation = [zero; R];
    let mut penalty = [zero; R];
    for r in 0..m {
        for i in 0..R {
            let value = simd.abs_f32s(simd.add_f32s(kx[r][i], offset[r][i]));
            objective[i] = simd.mul_add_e_f32s(bound[r][i], value, objective[i]);
        }
    }
    for r in m..n {
        for i in 0..R {
            let below = simd.sub_f32s(lo[r][i], kx[r][i]);
            let above = simd.sub_f32s(kx[r][i], hi[r][i]);
            let excess = simd.max_f32s(simd.max_f32s(below, above), zero);
            violation[i] = simd.max_f32s(violation[i], simd.mul_f32s(excess, weight[r][i]));
            penalty[i] = simd.mul_add_e_f32s(simd.abs_f32s(y[r][i]), excess, penalty[i]);
        }
    }
    let (factor, dual) = (
        simd.splat_f32s(rows.violation_factor),
        simd.splat_f32s(rows.dual_factor),
    );
    let penalty: Wide<S, R> = std::array::from_fn(|i| simd.mul_f32s(dual, penalty[i]));
    let rank = std::array::from_fn(|i| {
        let ranked = simd.mul_add_e_f32s(factor, violation[i], objective[i]);
        simd.add_f32s(ranked, penalty[i])
    });
    [rank, penalty]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `K' y` and `K x` at every level against plain loops in f64, shared and per-lane `K`,
    /// for shapes that leave remainders after the blocks.
    #[test]
    fn products_equal_plain_loops_at_every_level() {
        struct Products<'a> {
            k: &'a [f32],
            k_lanes: &'a [Lane],
            rows: usize,
            columns: usize,
            x: &'a [Lane],
            y: &'a [Lane],
        }
        impl LaneKernel for Products<'_> {
            type Output = [Vec<Lane>; 4];
            fn run<S: Simd, const R: usize, const B: usize>(self, simd: S) -> [Vec<Lane>; 4] {
                let mut out = [
                    vec![[0.0; LANES]; self.columns],
                    vec![[0.0; LANES]; self.rows],
                    vec![[0.0; LANES]; self.columns],
                    vec![[0.0; LANES]; self.rows],
                ];
                let (x, y) = (wide::<S, R>(simd, self.x), wide::<S, R>(simd, self.y));
                let shared = self.k;
                let lanes = per_lane::<S, R>(simd, self.k_lanes);
                let [a, b, c, d] = &mut out;
                let (columns, rows) = (self.columns, 0..self.rows);
                let store = |out| Store::<S, R>(wide_mut::<S, R>(simd, out));
                transpose::<S, R, B, _, _>(simd, shared, columns, y, &mut store(a));
                forward::<S, R, B, _, _>(simd, shared, columns, x, rows.clone(), &mut store(b));
                transpose::<S, R, B, _, _>(simd, lanes, columns, y, &mut store(c));
                forward::<S, R, B, _, _>(simd, lanes, columns, x, rows, &mut store(d));
                out
            }
        }
        // 13 rows (a remainder after every block and split), 11 columns (likewise).
        let (rows, columns) = (13, 11);
        let value = |i: usize| ((i * 7919 % 1000) as f32 / 500.0) - 1.0;
        let k: Vec<f32> = (0..rows * columns).map(value).collect();
        let k_lanes: Vec<Lane> = (0..rows * columns)
            .map(|i| std::array::from_fn(|l| value(i * 17 + l)))
            .collect();
        let x: Vec<Lane> = (0..columns)
            .map(|c| std::array::from_fn(|l| value(c * 31 + l * 3)))
            .collect();
        let y: Vec<Lane> = (0..rows)
            .map(|r| std::array::from_fn(|l| value(r * 37 + l * 5)))
            .collect();
        for level in SimdLevel::available() {
            let [kty, kx, kty_lanes, kx_lanes] = level.run(Products {
                k: &k,
                k_lanes: &k_lanes,
                rows,
                columns,
                x: &x,
                y: &y,
            });
            for l in 0..LANES {
                for c in 0..columns {
                    let shared: f64 = (0..rows)
                        .map(|r| f64::from(k[r * columns + c]) * f64::from(y[r][l]))
                        .sum();
                    let lanes: f64 = (0..rows)
                        .map(|r| f64::from(k_lanes[r * columns + c][l]) * f64::from(y[r][l]))
                        .sum();
                    assert!((f64::from(kty[c][l]) - shared).abs() < 1e-5, "{level}");
                    assert!((f64::from(kty_lanes[c][l]) - lanes).abs() < 1e-5, "{level}");
                }
                for r in 0..rows {
                    let shared: f64 = (0..columns)
                        .map(|c| f64::from(k[r * columns + c]) * f64::from(x[c][l]))
                        .sum();
                    let lanes: f64 = (0..columns)
                        .map(|c| f64::from(k_lanes[r * columns + c][l]) * f64::from(x[c][l]))
                        .sum();
                    assert!((f64::from(kx[r][l]) - shared).abs() < 1e-5, "{level}");
                    assert!((f64::from(kx_lanes[r][l]) - lanes).abs() < 1e-5, "{level}");
                }
            }
        }
    }

    #[test]
    fn levels_parse_and_refuse_what_the_cpu_lacks() {
        assert_eq!(SimdLevel::parse("scalar"), Ok(SimdLevel::Scalar));
        assert_eq!(
            SimdLevel::parse(" AVX2 ").is_ok(),
            SimdLevel::Avx2.is_available()
        );
        let error = SimdLevel::parse("sse9").unwrap_err().to_string();
        assert_eq!(
            error,
            "DOWNWASH_SIMD=sse9: not a SIMD level; use scalar, avx2, avx512 or neon"
        );
        // x86-64 has no NEON and aarch64 no AVX: one of them is always missing.
        let missing = [SimdLevel::Neon, SimdLevel::Avx2]
            .into_iter()
            .find(|l| !l.is_available())
            .expect("a level this CPU lacks");
        let error = SimdLevel::parse(missing.name()).unwrap_err().to_string();
        assert!(
            error.contains("this CPU does not have it; it has scalar"),
            "{error}"
        );
        assert_eq!(SimdLevel::available()[0], SimdLevel::Scalar);
        assert_eq!(*SimdLevel::available().last().unwrap(), SimdLevel::best());
    }
}

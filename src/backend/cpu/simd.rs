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

mod products;
mod steps;

pub use products::{
    ColumnStep, Entry, PerLane, RowStep, Store, Wide, forward, lane, per_lane, transpose, wide,
    wide_mut,
};
pub use steps::{DualInterval, DualObjective, Primal, RankRows, rank};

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

//! The CPU backend: rayon across the regions of a batch. It screens by one of two methods
//! ([`CpuScreen`]): the exact, warm-started [`simplex`] (the default: on the sweep's problems
//! it is faster than PDHG on a CPU and exact, `benches/screen_simplex.rs`), or [`pdhg`], the
//! CPU twin of the GPU kernel, whose f32 inner loops are written once over the SIMD width
//! ([`simd`]) and run at the backend's [`SimdLevel`]. `basis`, `influence`, `pdhg` and
//! `pooled` are the CPU twins of the kernels of the same name.

pub mod basis;
pub mod influence;
pub mod pdhg;
pub mod pooled;
pub mod simd;
pub mod simplex;

use super::screen::{ScreenProblem, Screened};
use super::{Backend, BackendError, DenseF32, Device, SparseBasis};
use crate::movables::{Region, SurfacePanels, SurfaceSpec};
pub use simd::SimdLevel;
use std::fmt;

/// The variable that picks the CPU's screening method.
pub const SCREEN_VARIABLE: &str = "DOWNWASH_CPU_SCREEN";

/// How the CPU screens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CpuScreen {
    /// The warm-started simplex ([`simplex`]): exact, and the iteration budget does not apply.
    Simplex,
    /// The PDHG twin of the GPU kernel ([`pdhg`], [`pooled`]) at the backend's SIMD level.
    Pdhg,
}

impl CpuScreen {
    pub fn name(self) -> &'static str {
        match self {
            CpuScreen::Simplex => "simplex",
            CpuScreen::Pdhg => "pdhg",
        }
    }

    /// `simplex` or `pdhg`; anything else gives back the value.
    pub fn parse(value: &str) -> Result<Self, String> {
        match value.trim().to_ascii_lowercase().as_str() {
            "simplex" => Ok(CpuScreen::Simplex),
            "pdhg" => Ok(CpuScreen::Pdhg),
            _ => Err(value.to_string()),
        }
    }

    /// [`SCREEN_VARIABLE`]'s method, or the simplex when it is unset or empty.
    pub fn from_env() -> Result<Self, String> {
        match std::env::var(SCREEN_VARIABLE) {
            Ok(value) if !value.trim().is_empty() => Self::parse(&value),
            _ => Ok(CpuScreen::Simplex),
        }
    }
}

impl fmt::Display for CpuScreen {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The reference backend: one screening method, and the SIMD level of its f32 loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuBackend {
    pub simd: SimdLevel,
    pub screen: CpuScreen,
}

impl Default for CpuBackend {
    /// The simplex, and the best level this CPU has (the CLI reads `DOWNWASH_SIMD` and
    /// [`SCREEN_VARIABLE`] instead).
    fn default() -> Self {
        Self::new(SimdLevel::best())
    }
}

impl CpuBackend {
    /// The simplex screen, with `simd` for the rest.
    pub fn new(simd: SimdLevel) -> Self {
        Self {
            simd,
            screen: CpuScreen::Simplex,
        }
    }

    /// The PDHG twin of the GPU kernel at `simd`.
    pub fn pdhg(simd: SimdLevel) -> Self {
        Self {
            simd,
            screen: CpuScreen::Pdhg,
        }
    }

    /// What the name and the stores' fingerprints call it: `simplex`, or `pdhg, avx2` (the
    /// simplex is f64 scalar code, and nothing else a sweep computes on the CPU depends on the
    /// level: the VLM's vector assembly is bit for bit the scalar one).
    pub fn describe(&self) -> String {
        match self.screen {
            CpuScreen::Simplex => self.screen.to_string(),
            CpuScreen::Pdhg => format!("{}, {}", self.screen, self.simd),
        }
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!(
            "cpu ({} threads, {})",
            rayon::current_num_threads(),
            self.describe()
        )
    }

    fn screen_device(&self, _: &ScreenProblem) -> Device {
        Device::Cpu
    }

    fn bases(
        &self,
        panels: &SurfacePanels,
        regions: &[Region],
        spec: SurfaceSpec,
    ) -> Result<Vec<SparseBasis>, BackendError> {
        basis::basis(panels, regions, spec)
    }

    fn influence(
        &self,
        operator: &DenseF32,
        bases: &[SparseBasis],
    ) -> Result<Vec<DenseF32>, BackendError> {
        influence::influence(operator, bases)
    }

    fn screen(
        &self,
        problems: &[ScreenProblem],
        weights: &[[f32; 2]],
        iterations: usize,
    ) -> Result<Vec<Vec<Screened>>, BackendError> {
        use rayon::prelude::*;
        if self.screen == CpuScreen::Simplex {
            return Ok(problems
                .par_iter()
                .map(|p| simplex::simplex(p, weights))
                .collect());
        }
        if let [weight] = weights {
            return Ok(screen_pooled(self.simd, problems, *weight, iterations)
                .into_iter()
                .map(|s| vec![s])
                .collect());
        }
        Ok(problems
            .par_iter()
            .map(|p| pdhg::pdhg(self.simd, p, weights, iterations))
            .collect())
    }
}

/// One weighting: 16 problems to a pool ([`pooled`]), pools across threads.
pub fn screen_pooled(
    level: SimdLevel,
    problems: &[ScreenProblem],
    weight: [f32; 2],
    iterations: usize,
) -> Vec<Screened> {
    use rayon::prelude::*;
    let reordered: Vec<Option<ScreenProblem>> = problems
        .par_iter()
        .map(|p| p.with_objective_rows_first())
        .collect();
    let ordered: Vec<&ScreenProblem> = problems
        .iter()
        .zip(&reordered)
        .map(|(p, r)| r.as_ref().unwrap_or(p))
        .collect();
    ordered
        .par_chunks(LANES_PER_POOL)
        .flat_map_iter(|pool| pooled::pdhg_pooled(level, pool, weight, iterations))
        .collect()
}

const LANES_PER_POOL: usize = simd::LANES;

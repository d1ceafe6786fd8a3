//! The CPU backend: rayon across the regions of a batch, and the screening's f32 inner loops
//! written once over the SIMD width ([`simd`]) and run at the backend's [`SimdLevel`]. Each
//! module is the CPU twin of the kernel of the same name.

pub mod basis;
pub mod influence;
pub mod pdhg;
pub mod pooled;
pub mod simd;

use super::screen::{ScreenProblem, Screened};
use super::{Backend, BackendError, DenseF32, Device, SparseBasis};
use crate::movables::{Region, SurfacePanels, SurfaceSpec};
pub use simd::SimdLevel;

/// The reference backend, screening at one SIMD level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuBackend {
    pub simd: SimdLevel,
}

impl Default for CpuBackend {
    /// The best level this CPU has (`DOWNWASH_SIMD` is read by [`CpuBackend::from_env`]).
    fn default() -> Self {
        Self::new(SimdLevel::best())
    }
}

impl CpuBackend {
    pub fn new(simd: SimdLevel) -> Self {
        Self { simd }
    }

    /// At the level `DOWNWASH_SIMD` forces, or the best one.
    pub fn from_env() -> Result<Self, simd::SimdError> {
        SimdLevel::from_env().map(Self::new)
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!(
            "cpu ({} threads, {})",
            rayon::current_num_threads(),
            self.simd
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

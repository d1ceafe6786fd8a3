//! The CPU backend: rayon across the regions of a batch, f32 inner loops over contiguous
//! columns that the compiler vectorises. Each module is the CPU twin of the kernel of the
//! same name.

pub mod basis;
pub mod influence;
pub mod pdhg;
pub mod pooled;

use super::screen::{ScreenProblem, Screened};
use super::{Backend, BackendError, DenseF32, SparseBasis};
use crate::movables::{Region, SurfacePanels, SurfaceSpec};

/// The reference backend.
#[derive(Debug, Clone, Copy, Default)]
pub struct CpuBackend;

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu ({} threads)", rayon::current_num_threads())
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
            return Ok(screen_pooled(problems, *weight, iterations)
                .into_iter()
                .map(|s| vec![s])
                .collect());
        }
        Ok(problems
            .par_iter()
            .map(|p| pdhg::pdhg(p, weights, iterations))
            .collect())
    }
}

/// One weighting: 16 problems to a register ([`pooled`]), pools across threads.
pub fn screen_pooled(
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
        .par_chunks(16)
        .flat_map_iter(|pool| pooled::pdhg_pooled(pool, weight, iterations))
        .collect()
}

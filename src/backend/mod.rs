//! The batched work of a design-space sweep behind one coarse trait (DESIGN.md §5): one call
//! per batch of candidates, never per candidate, so that a GPU implementation pays its
//! transfers once per batch. Two implementations: [`cpu::CpuBackend`] (rayon across the
//! batch, faer, the screening at the CPU's best SIMD level) and [`gpu::GpuBackend`] (the WGSL kernels of `kernels/` through
//! wgpu); each kernel has a CPU twin of the same name (`basis`, `influence`, `pdhg`).
//! [`select`] picks one for `--backend auto|cpu|gpu` and falls back to the CPU on a GPU error;
//! [`scaling`] preconditions screening problems for both.
//!
//! - [`Backend::bases`]: the B-spline downwash basis of many regions on one lifting surface
//!   (paper Eq. 10; at most 9 entries per panel for degree 2, weighted by the coverage), in
//!   f32 compressed rows whose row indices are the surface's panel columns.
//! - [`Backend::influence`]: the products `G = H[:, region panels] B` of a flight point's
//!   surface operator `H` ([`crate::optimise::operator::SurfaceOperator`], in f32) with each
//!   region's basis.
//! - [`Backend::screen`]: a solve of many candidates' MLA or HQ problems
//!   ([`screen::ScreenProblem`]) for many weightings at once: on the CPU exactly, by a
//!   warm-started simplex ([`cpu::simplex`]; the fastest on a CPU, measured), on the GPU (and
//!   by the CPU's twin on request) by a fixed budget of restarted, preconditioned PDHG
//!   iterations ([`cpu::pdhg`] says why); every score is what its point
//!   really achieves plus its worst violation and a dual penalty (the estimated multipliers
//!   times the rows' excess), so that a sweep can rank on it: no score is better than its
//!   point, and none falls below its problem's optimum by leaving a costly constraint.
//!
//! The screening problems are f32 on every backend; the PDHG iterates in f32 on both, the
//! simplex in f64 on the f32 data. The exact stage's solves stay f64 (clarabel) on the CPU.

pub mod cpu;
pub mod gpu;
pub mod scaling;
pub mod screen;
pub mod select;

use crate::movables::{MovableError, Region, SurfacePanels, SurfaceSpec};

/// One region's basis in f32 compressed rows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SparseBasis {
    pub n_ctrl: usize,
    /// Column of `H` (the surface panel) of each row.
    pub row_column: Vec<u32>,
    /// Range of each row's entries: `row_start[r]..row_start[r + 1]`.
    pub row_start: Vec<u32>,
    pub columns: Vec<u32>,
    pub values: Vec<f32>,
}

impl SparseBasis {
    pub fn n_rows(&self) -> usize {
        self.row_column.len()
    }

    pub fn n_entries(&self) -> usize {
        self.values.len()
    }
}

/// A dense f32 matrix in column-major order.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseF32 {
    pub rows: usize,
    pub columns: usize,
    pub data: Vec<f32>,
}

impl DenseF32 {
    pub fn zeros(rows: usize, columns: usize) -> Self {
        Self {
            rows,
            columns,
            data: vec![0.0; rows * columns],
        }
    }

    pub fn from_f64(m: &faer::Mat<f64>) -> Self {
        let (rows, columns) = (m.nrows(), m.ncols());
        let mut data = Vec::with_capacity(rows * columns);
        for c in 0..columns {
            data.extend((0..rows).map(|r| m[(r, c)] as f32));
        }
        Self {
            rows,
            columns,
            data,
        }
    }

    pub fn get(&self, row: usize, column: usize) -> f32 {
        self.data[row + self.rows * column]
    }

    pub fn column(&self, c: usize) -> &[f32] {
        &self.data[c * self.rows..(c + 1) * self.rows]
    }

    pub fn column_mut(&mut self, c: usize) -> &mut [f32] {
        &mut self.data[c * self.rows..(c + 1) * self.rows]
    }
}

/// The column of `H` of every lattice panel of the surface (`u32::MAX` off it): the surface's
/// panels sorted by lattice index, the order of
/// [`crate::optimise::operator::SurfaceOperator`]'s columns.
pub fn surface_columns(panels: &SurfacePanels) -> Vec<u32> {
    let mut lattice_panels: Vec<usize> = panels
        .strips
        .iter()
        .flat_map(|s| s.panels.iter().map(|(i, _)| *i))
        .collect();
    lattice_panels.sort_unstable();
    let mut column_of = vec![u32::MAX; panels.n_lattice_panels];
    for (j, &i) in lattice_panels.iter().enumerate() {
        column_of[i] = j as u32;
    }
    column_of
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BackendError {
    #[error("region {index}: {error}")]
    Region { index: usize, error: MovableError },
    #[error("the basis refers to column {column} of an operator with {columns} columns")]
    Shape { column: usize, columns: usize },
    #[error("{0}")]
    Device(String),
}

/// The device that screens a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Device {
    Cpu,
    Gpu,
}

/// How many screening problems each device screened (an MLA problem counts once for all its
/// weightings, as it is screened).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct ScreenedBy {
    pub gpu: usize,
    pub cpu: usize,
}

impl ScreenedBy {
    /// Counts `problems` as screened by whichever device `backend` gave each, asked after the
    /// call that screened them (so that a batch a fallback moved to the CPU counts there).
    pub fn add(&mut self, backend: &dyn Backend, problems: &[screen::ScreenProblem]) {
        for problem in problems {
            match backend.screen_device(problem) {
                Device::Cpu => self.cpu += 1,
                Device::Gpu => self.gpu += 1,
            }
        }
    }
}

impl std::ops::AddAssign for ScreenedBy {
    fn add_assign(&mut self, other: Self) {
        self.gpu += other.gpu;
        self.cpu += other.cpu;
    }
}

/// The batched stages of a sweep.
pub trait Backend: Send + Sync {
    /// A short name for reports: `cpu (2 threads, avx2, simplex)`, or the adapter's.
    fn name(&self) -> String;

    /// The device that screens `problem` (asked after [`Backend::screen`]: that screened it).
    fn screen_device(&self, problem: &screen::ScreenProblem) -> Device;

    /// Why a backend that began on the GPU now runs on the CPU (`None` while it has not).
    fn fallback_reason(&self) -> Option<String> {
        None
    }

    /// The bases of `regions` on a surface with `panels` (`SurfaceSpec` degrees and chordwise
    /// count for all of them).
    fn bases(
        &self,
        panels: &SurfacePanels,
        regions: &[Region],
        spec: SurfaceSpec,
    ) -> Result<Vec<SparseBasis>, BackendError>;

    /// `G = H[:, rows of B] B` for every basis.
    fn influence(
        &self,
        operator: &DenseF32,
        bases: &[SparseBasis],
    ) -> Result<Vec<DenseF32>, BackendError>;

    /// Screens every problem for every weighting `[w_hinge, w_rbm]` (one result per problem
    /// and weighting, weightings innermost); a PDHG screen runs at most `iterations`, the
    /// CPU's simplex solves to its vertex and ignores them.
    fn screen(
        &self,
        problems: &[screen::ScreenProblem],
        weights: &[[f32; 2]],
        iterations: usize,
    ) -> Result<Vec<Vec<screen::Screened>>, BackendError>;
}

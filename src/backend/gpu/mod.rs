//! The GPU backend: the WGSL kernels of `kernels/` (`basis`, `influence`, `pdhg`) run through
//! wgpu on any Vulkan adapter, hardware or Mesa's lavapipe. The device and its kernels are
//! opened once per process ([`GpuBackend::shared`]); buffers come from a pool that grows and is
//! reused across batches; every batch is cut into chunks that fit the adapter's largest
//! storage binding and workgroup grid.
//!
//! What stays on the CPU, and why: the knot vectors (one definition, in `movables`), the Ruiz
//! preconditioning of each screening problem ([`crate::backend::scaling`], so that both backends
//! iterate on the same scaled problem) and the final f64 scoring of each screened point
//! ([`ScreenProblem::evaluate`], so a score is always what the point really achieves). The
//! kernels take every basis the movables accept (degree up to 7) and screening problems of any
//! size; only a problem too large for one dispatch's loop trips on lavapipe (see `pdhg`) runs
//! on the CPU twin, and [`Backend::screen_device`] says so, so that reports count it there.

mod basis;
pub mod device;
mod influence;
mod pdhg;

pub use device::AdapterPolicy;
use device::Gpu;

use super::screen::{ScreenProblem, Screened};
use super::{Backend, BackendError, DenseF32, Device, SparseBasis};
use crate::movables::{Region, SurfacePanels, SurfaceSpec};
use std::sync::{Arc, OnceLock};

/// The GPU backend on one open device.
#[derive(Clone)]
pub struct GpuBackend {
    gpu: Arc<Gpu>,
}

static SHARED: OnceLock<Result<Arc<Gpu>, BackendError>> = OnceLock::new();

impl GpuBackend {
    /// The process's device on the best adapter there is (hardware first), opened and compiled
    /// on first use; `HardwareOnly` refuses it when that adapter is a software one.
    pub fn shared(policy: AdapterPolicy) -> Result<Self, BackendError> {
        let gpu = match SHARED
            .get_or_init(|| Gpu::open(AdapterPolicy::AnyIncludingSoftware).map(Arc::new))
            .clone()
        {
            Ok(gpu) => gpu,
            Err(BackendError::Device(why)) if policy == AdapterPolicy::HardwareOnly => {
                return Err(BackendError::Device(why.replacen(
                    device::NO_ADAPTER,
                    device::NO_HARDWARE_ADAPTER,
                    1,
                )));
            }
            Err(error) => return Err(error),
        };
        if policy == AdapterPolicy::HardwareOnly && !device::is_hardware(&gpu.info) {
            return Err(BackendError::Device(format!(
                "{} (found only {})",
                device::NO_HARDWARE_ADAPTER,
                device::describe(&gpu.info)
            )));
        }
        Ok(Self { gpu })
    }

    /// A device of its own (not the process's), for tests that break it.
    pub fn private(policy: AdapterPolicy) -> Result<Self, BackendError> {
        Ok(Self {
            gpu: Arc::new(Gpu::open(policy)?),
        })
    }

    /// [`Self::private`] with batches cut to storage bindings of at most `bytes` (for tests of
    /// the chunking).
    pub fn private_with_binding_limit(
        policy: AdapterPolicy,
        bytes: u64,
    ) -> Result<Self, BackendError> {
        let mut gpu = Gpu::open(policy)?;
        gpu.limit_bindings(bytes);
        Ok(Self { gpu: Arc::new(gpu) })
    }

    /// The adapter: `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, software)`.
    pub fn adapter(&self) -> String {
        device::describe(&self.gpu.info)
    }

    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.gpu.info
    }

    /// Destroys the device, as a device loss would (for tests of the fallback).
    pub fn destroy_device(&self) {
        self.gpu.destroy();
    }
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu: {}", self.adapter())
    }

    fn screen_device(&self, problem: &ScreenProblem) -> Device {
        pdhg::device_of(problem)
    }

    fn bases(
        &self,
        panels: &SurfacePanels,
        regions: &[Region],
        spec: SurfaceSpec,
    ) -> Result<Vec<SparseBasis>, BackendError> {
        let _batch = self.gpu.lock();
        basis::bases(&self.gpu, panels, regions, spec)
    }

    fn influence(
        &self,
        operator: &DenseF32,
        bases: &[SparseBasis],
    ) -> Result<Vec<DenseF32>, BackendError> {
        let _batch = self.gpu.lock();
        influence::influence(&self.gpu, operator, bases)
    }

    fn screen(
        &self,
        problems: &[ScreenProblem],
        weights: &[[f32; 2]],
        iterations: usize,
    ) -> Result<Vec<Vec<Screened>>, BackendError> {
        let _batch = self.gpu.lock();
        pdhg::screen(&self.gpu, problems, weights, iterations)
    }
}

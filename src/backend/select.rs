//! Which backend a command runs on (`--backend auto|cpu|gpu`), and the fallback that keeps a
//! run going when the GPU fails.
//!
//! - `cpu`: the CPU backend, with the screening method and SIMD level it is given (the CLI
//!   reads them from `DOWNWASH_CPU_SCREEN` and `DOWNWASH_SIMD`).
//! - `gpu`: the GPU backend on the best adapter there is, a software one (lavapipe) included;
//!   no adapter at all is an error.
//! - `auto`: the GPU backend on a hardware adapter, else the CPU (never a software adapter: on
//!   a machine without a GPU, lavapipe runs at 1-2 % of the CPU backend's speed).
//!
//! A GPU backend is always wrapped in [`Fallback`]: a device error (device lost, out of
//! memory, a refused batch) prints one warning and the failed batch, and every later one,
//! runs on the CPU, so a result is never missing or wrong; from then on the backend's name,
//! [`Selected::ran_on`] and the screen counts say `cpu (fallback from gpu: REASON)`, never
//! `gpu`.

use super::cpu::CpuBackend;
use super::gpu::{AdapterPolicy, GpuBackend};
use super::screen::{ScreenProblem, Screened};
use super::{Backend, BackendError, DenseF32, Device, SparseBasis};
use crate::movables::{Region, SurfacePanels, SurfaceSpec};
use std::sync::OnceLock;

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    Auto,
    Cpu,
    Gpu,
}

/// The backend a choice resolved to.
pub struct Selected {
    pub backend: Box<dyn Backend>,
    /// `cpu` or `gpu`.
    pub kind: &'static str,
    /// The CPU backend: the whole backend for `cpu`, the fallback's for `gpu`.
    pub cpu: CpuBackend,
    /// The adapter's description, or the CPU's architecture.
    pub adapter: String,
    /// One line for the user: what was picked and why.
    pub note: String,
}

/// The processor's name (`model name` of `/proc/cpuinfo`), or its architecture elsewhere.
/// `DOWNWASH_TEST_CPU_NAME` stands in for it, for the tests only: a run that goes on on
/// another processor.
pub fn cpu_name() -> String {
    if let Ok(name) = std::env::var("DOWNWASH_TEST_CPU_NAME") {
        return name;
    }
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, name)| name.trim().to_string())
        })
        .filter(|name| !name.is_empty())
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

fn cpu(cpu: CpuBackend, note: String) -> Selected {
    Selected {
        backend: Box::new(cpu),
        kind: "cpu",
        cpu,
        adapter: cpu_name(),
        note,
    }
}

fn gpu(gpu: GpuBackend, cpu: CpuBackend, note: String) -> Selected {
    Selected {
        adapter: gpu.adapter(),
        backend: Box::new(Fallback::new(Box::new(gpu), cpu, |warning| {
            eprintln!("{warning}")
        })),
        kind: "gpu",
        cpu,
        note,
    }
}

impl Selected {
    /// What ran, for reports: `cpu`, `gpu`, or `cpu (fallback from gpu: REASON)` once a GPU
    /// run has fallen back.
    pub fn ran_on(&self) -> String {
        match self.backend.fallback_reason() {
            Some(why) => format!("cpu (fallback from gpu: {why})"),
            None => self.kind.to_string(),
        }
    }

    /// What a store's results depend on beyond the inputs, and nothing else: the backend and
    /// its screen, `cpu, simplex` (f64 scalar code that does not depend on the SIMD level),
    /// `cpu, pdhg, avx2` (the CPU's PDHG twin rounds by its SIMD level) or
    /// `gpu, pdhg on ADAPTER` (the GPU's f32 kernels round by the adapter that runs them). The
    /// processor's name is not in it, so a CPU run goes on where a cluster requeues it on
    /// another CPU model.
    pub fn identity(&self) -> String {
        match self.kind {
            "gpu" => format!("gpu, pdhg on {}", self.adapter),
            kind => format!("{kind}, {}", self.cpu.describe()),
        }
    }
}

/// Resolves `choice`, with `cpu_backend` as the CPU (and as the GPU's CPU fallback); `gpu`
/// without any adapter is [`BackendError::Device`].
pub fn select(choice: BackendChoice, cpu_backend: CpuBackend) -> Result<Selected, BackendError> {
    let described = cpu_backend.describe();
    match choice {
        BackendChoice::Cpu => Ok(cpu(cpu_backend, format!("backend: cpu ({described})"))),
        BackendChoice::Gpu => {
            let backend = GpuBackend::shared(AdapterPolicy::AnyIncludingSoftware)?;
            let note = format!("backend: gpu on {}", backend.adapter());
            Ok(gpu(backend, cpu_backend, note))
        }
        BackendChoice::Auto => Ok(match GpuBackend::shared(AdapterPolicy::HardwareOnly) {
            Ok(backend) => {
                let note = format!("backend: gpu on {} (auto)", backend.adapter());
                gpu(backend, cpu_backend, note)
            }
            Err(why) => cpu(
                cpu_backend,
                format!("backend: cpu ({described}; auto: {why})"),
            ),
        }),
    }
}

/// A primary backend with the CPU behind it: after the primary's first device error, every
/// call runs on the CPU.
pub struct Fallback {
    primary: Box<dyn Backend>,
    cpu: CpuBackend,
    /// The primary's first device error.
    failed: OnceLock<String>,
    warn: Box<dyn Fn(&str) + Send + Sync>,
}

impl Fallback {
    pub fn new(
        primary: Box<dyn Backend>,
        cpu: CpuBackend,
        warn: impl Fn(&str) + Send + Sync + 'static,
    ) -> Self {
        Self {
            primary,
            cpu,
            failed: OnceLock::new(),
            warn: Box::new(warn),
        }
    }

    /// Whether the primary has failed (and the CPU runs everything).
    pub fn has_fallen_back(&self) -> bool {
        self.failed.get().is_some()
    }

    fn attempt<T>(
        &self,
        call: impl Fn(&dyn Backend) -> Result<T, BackendError>,
    ) -> Result<T, BackendError> {
        if !self.has_fallen_back() {
            match call(self.primary.as_ref()) {
                Err(BackendError::Device(message)) => {
                    let _ = self.failed.set(message.clone());
                    (self.warn)(&format!(
                        "warning: {} failed ({message}); this batch and the rest of the run use the CPU",
                        self.primary.name()
                    ));
                }
                other => return other,
            }
        }
        call(&self.cpu)
    }
}

impl Backend for Fallback {
    fn name(&self) -> String {
        match self.failed.get() {
            Some(why) => format!("cpu (fallback from gpu: {why})"),
            None => self.primary.name(),
        }
    }

    fn screen_device(&self, problem: &ScreenProblem) -> Device {
        if self.has_fallen_back() {
            Device::Cpu
        } else {
            self.primary.screen_device(problem)
        }
    }

    fn fallback_reason(&self) -> Option<String> {
        self.failed.get().cloned()
    }

    fn bases(
        &self,
        panels: &SurfacePanels,
        regions: &[Region],
        spec: SurfaceSpec,
    ) -> Result<Vec<SparseBasis>, BackendError> {
        self.attempt(|b| b.bases(panels, regions, spec))
    }

    fn influence(
        &self,
        operator: &DenseF32,
        bases: &[SparseBasis],
    ) -> Result<Vec<DenseF32>, BackendError> {
        self.attempt(|b| b.influence(operator, bases))
    }

    fn screen(
        &self,
        problems: &[ScreenProblem],
        weights: &[[f32; 2]],
        iterations: usize,
    ) -> Result<Vec<Vec<Screened>>, BackendError> {
        self.attempt(|b| b.screen(problems, weights, iterations))
    }
}

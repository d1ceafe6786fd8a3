//! The wgpu side of the GPU backend: picking an adapter, opening a device with the kernels
//! compiled once, pooled buffers that grow and are reused across batches, and one checked
//! submission (error scopes, device loss and mapping failures all become
//! [`BackendError::Device`], never a panic).

use crate::backend::BackendError;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Bytes of workgroup memory the `pdhg` kernel declares (its two reduction arrays; the iterates
/// live in a storage buffer): within the 16384 that WebGPU guarantees.
pub const PDHG_WORKGROUP_BYTES: u32 = 2 * 128 * 4;

/// How a missing adapter is reported (`--backend gpu` looks for the first, `auto` the second).
pub const NO_ADAPTER: &str = "no GPU adapter";
pub const NO_HARDWARE_ADAPTER: &str = "no hardware GPU adapter";

/// Which adapters may be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdapterPolicy {
    /// Discrete, integrated or virtual GPUs only (`--backend auto`).
    HardwareOnly,
    /// Software rasterisers too, such as Mesa's lavapipe (`--backend gpu`, the test suite).
    AnyIncludingSoftware,
}

/// Whether an adapter is a GPU rather than a CPU implementation of the API.
pub fn is_hardware(info: &wgpu::AdapterInfo) -> bool {
    matches!(
        info.device_type,
        wgpu::DeviceType::DiscreteGpu
            | wgpu::DeviceType::IntegratedGpu
            | wgpu::DeviceType::VirtualGpu
    )
}

/// A one-line description: `NVIDIA H100 (Vulkan, discrete GPU)`.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => "discrete GPU",
        wgpu::DeviceType::IntegratedGpu => "integrated GPU",
        wgpu::DeviceType::VirtualGpu => "virtual GPU",
        wgpu::DeviceType::Cpu => "software",
        wgpu::DeviceType::Other => "other",
    };
    format!("{} ({:?}, {kind})", info.name, info.backend)
}

/// Every adapter of the backends `WGPU_BACKEND` names (all compiled-in ones, Vulkan, when unset).
pub fn adapters() -> Vec<wgpu::Adapter> {
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    pollster::block_on(instance.enumerate_adapters(backends))
}

pub struct Pipelines {
    pub basis: wgpu::ComputePipeline,
    pub influence: wgpu::ComputePipeline,
    pub pdhg: wgpu::ComputePipeline,
}

/// An open device with its compiled kernels and buffer pool.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub pipelines: Pipelines,
    pool: Mutex<HashMap<&'static str, wgpu::Buffer>>,
    /// Held for a whole batch: pooled buffers are shared by every call.
    batch: Mutex<()>,
    binding_limit: Option<u64>,
    /// Set by the device-lost callback or an uncaptured error.
    failure: Arc<Mutex<Option<String>>>,
}

fn device_error(what: &str, detail: impl std::fmt::Display) -> BackendError {
    BackendError::Device(format!("{what}: {detail}"))
}

impl Gpu {
    /// Opens the best adapter the policy allows (discrete first), or says why none will do.
    pub fn open(policy: AdapterPolicy) -> Result<Self, BackendError> {
        let mut candidates = adapters();
        let seen: Vec<String> = candidates.iter().map(|a| describe(&a.get_info())).collect();
        candidates.retain(|a| {
            policy == AdapterPolicy::AnyIncludingSoftware || is_hardware(&a.get_info())
        });
        candidates.sort_by_key(|a| match a.get_info().device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Cpu => 3,
            wgpu::DeviceType::Other => 4,
        });
        let Some(adapter) = candidates.into_iter().next() else {
            let found = if seen.is_empty() {
                "none found".to_string()
            } else {
                format!("found only {}", seen.join(", "))
            };
            let wanted = match policy {
                AdapterPolicy::HardwareOnly => NO_HARDWARE_ADAPTER,
                AdapterPolicy::AnyIncludingSoftware => NO_ADAPTER,
            };
            return Err(BackendError::Device(format!("{wanted} ({found})")));
        };
        Self::on(adapter)
    }

    fn on(adapter: wgpu::Adapter) -> Result<Self, BackendError> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        if limits.max_compute_workgroup_storage_size < PDHG_WORKGROUP_BYTES
            || limits.max_compute_invocations_per_workgroup < 128
        {
            return Err(BackendError::Device(format!(
                "{} offers {} bytes of workgroup memory and {} invocations per workgroup; the pdhg kernel needs {PDHG_WORKGROUP_BYTES} and 128",
                describe(&info),
                limits.max_compute_workgroup_storage_size,
                limits.max_compute_invocations_per_workgroup
            )));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("downwash"),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| device_error("opening the device", e))?;
        let failure = Arc::new(Mutex::new(None));
        let lost = failure.clone();
        device.set_device_lost_callback(move |reason, message| {
            *lost.lock().unwrap_or_else(|e| e.into_inner()) =
                Some(format!("device lost ({reason:?}): {message}"));
        });
        let uncaptured = failure.clone();
        device.on_uncaptured_error(Arc::new(move |error| {
            *uncaptured.lock().unwrap_or_else(|e| e.into_inner()) = Some(error.to_string());
        }));
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let compile = |name: &str, source: &str| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: None,
                module: &module,
                entry_point: Some(name),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let pipelines = Pipelines {
            basis: compile("basis", include_str!("../../../kernels/basis.wgsl")),
            influence: compile("influence", include_str!("../../../kernels/influence.wgsl")),
            pdhg: compile("pdhg", include_str!("../../../kernels/pdhg.wgsl")),
        };
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(device_error("compiling the kernels", error));
        }
        Ok(Self {
            device,
            queue,
            info,
            limits,
            pipelines,
            pool: Mutex::new(HashMap::new()),
            batch: Mutex::new(()),
            binding_limit: None,
            failure,
        })
    }

    /// Destroys the device: every later call fails as after a real device loss (for tests of
    /// the fallback).
    pub fn destroy(&self) {
        self.device.destroy();
    }

    /// Exclusive use of the device and its pooled buffers for one batch.
    pub fn lock(&self) -> std::sync::MutexGuard<'_, ()> {
        self.batch.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The largest storage binding, in bytes.
    pub fn max_binding(&self) -> u64 {
        let adapter = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        self.binding_limit
            .map_or(adapter, |limit| limit.min(adapter))
    }

    /// Lowers the largest storage binding the batches are cut to (for tests of the chunking).
    pub fn limit_bindings(&mut self, bytes: u64) {
        self.binding_limit = Some(bytes);
    }

    fn check_failure(&self) -> Result<(), BackendError> {
        match self
            .failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
        {
            Some(message) => Err(BackendError::Device(message)),
            None => Ok(()),
        }
    }

    /// The pooled buffer `name`, at least `bytes` long (grown by doubling, never shrunk).
    fn pooled(&self, name: &'static str, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        let bytes = bytes.max(16).next_multiple_of(16);
        let mut pool = self.pool.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(buffer) = pool.get(name)
            && buffer.size() >= bytes
        {
            return buffer.clone();
        }
        let size = bytes
            .next_power_of_two()
            .min(self.limits.max_buffer_size.max(bytes));
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(name),
            size,
            usage,
            mapped_at_creation: false,
        });
        pool.insert(name, buffer.clone());
        buffer
    }

    /// A pooled storage (or, for `uniform`, uniform) buffer holding `data`.
    pub fn upload(&self, name: &'static str, data: &[u8], uniform: bool) -> wgpu::Buffer {
        let usage = if uniform {
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST
        } else {
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST
        };
        let buffer = self.pooled(name, data.len() as u64, usage);
        if !data.is_empty() {
            self.queue.write_buffer(&buffer, 0, data);
        }
        buffer
    }

    /// A pooled storage buffer the kernel writes, `bytes` long.
    pub fn output(&self, name: &'static str, bytes: u64) -> wgpu::Buffer {
        self.pooled(
            name,
            bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        )
    }

    /// Runs `pipeline` over `groups` workgroups with `bindings` (binding index = position) and
    /// reads back the first `bytes` of each of `outputs`.
    pub fn run(
        &self,
        pipeline: &wgpu::ComputePipeline,
        bindings: &[&wgpu::Buffer],
        groups: [u32; 3],
        outputs: &[(&wgpu::Buffer, u64)],
    ) -> Result<Vec<Vec<u8>>, BackendError> {
        self.run_blocks(pipeline, bindings, groups, None, outputs)
    }

    /// [`Self::run`] once per block: before each dispatch, `blocks.0` is written with the
    /// block's bytes (the kernel's parameters for that block), in submission order.
    pub fn run_blocks(
        &self,
        pipeline: &wgpu::ComputePipeline,
        bindings: &[&wgpu::Buffer],
        groups: [u32; 3],
        blocks: Option<(&wgpu::Buffer, &[Vec<u8>])>,
        outputs: &[(&wgpu::Buffer, u64)],
    ) -> Result<Vec<Vec<u8>>, BackendError> {
        self.check_failure()?;
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let entries: Vec<wgpu::BindGroupEntry> = bindings
            .iter()
            .enumerate()
            .map(|(i, buffer)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let total: u64 = outputs.iter().map(|(_, b)| b.next_multiple_of(256)).sum();
        let staging = self.pooled(
            "staging",
            total,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let dispatch = |encoder: &mut wgpu::CommandEncoder| {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
        };
        let mut encoder = self.device.create_command_encoder(&Default::default());
        match blocks {
            None => dispatch(&mut encoder),
            Some((buffer, list)) => {
                for (k, bytes) in list.iter().enumerate() {
                    self.queue.write_buffer(buffer, 0, bytes);
                    dispatch(&mut encoder);
                    if k + 1 < list.len() {
                        let done = std::mem::replace(
                            &mut encoder,
                            self.device.create_command_encoder(&Default::default()),
                        );
                        self.queue.submit([done.finish()]);
                    }
                }
            }
        }
        let mut offset = 0;
        let mut ranges = Vec::new();
        for (buffer, bytes) in outputs {
            let bytes = bytes.next_multiple_of(4);
            if bytes > 0 {
                encoder.copy_buffer_to_buffer(buffer, 0, &staging, offset, bytes);
            }
            ranges.push(offset..offset + bytes);
            offset += bytes.next_multiple_of(256);
        }
        self.queue.submit([encoder.finish()]);
        let read = self.read_staging(&staging, offset.max(16), &ranges);
        let errors = [
            pollster::block_on(validation.pop()),
            pollster::block_on(memory.pop()),
        ];
        if let Some(error) = errors.into_iter().flatten().next() {
            return Err(device_error("the GPU refused the batch", error));
        }
        read
    }

    /// Maps the first `length` bytes of `staging` once the queue is done and copies `ranges`
    /// out of it; the buffer is unmapped again whatever happens.
    fn read_staging(
        &self,
        staging: &wgpu::Buffer,
        length: u64,
        ranges: &[std::ops::Range<u64>],
    ) -> Result<Vec<Vec<u8>>, BackendError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        let mapped = staging.slice(..length);
        mapped.map_async(wgpu::MapMode::Read, move |result| {
            let _ = sender.send(result);
        });
        let read = (|| {
            self.device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| device_error("waiting for the GPU", e))?;
            self.check_failure()?;
            match receiver.try_recv() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => return Err(device_error("reading back", e)),
                Err(_) => {
                    return Err(BackendError::Device(
                        "reading back: the GPU did not finish".into(),
                    ));
                }
            }
            let view = mapped
                .get_mapped_range()
                .map_err(|e| device_error("reading back", e))?;
            Ok(ranges
                .iter()
                .map(|r| view[r.start as usize..r.end as usize].to_vec())
                .collect())
        })();
        staging.unmap();
        read
    }
}

/// Workgroup counts for `n` workgroups laid out in two dimensions within the adapter's limit.
pub fn grid(n: u32, limit: u32) -> [u32; 3] {
    let x = n.clamp(1, limit);
    [x, n.div_ceil(x).max(1), 1]
}

use std::sync::Mutex;

use crate::{
    error::{GpuError, Result},
    kernels::KernelCache,
    profile::Profiler,
};

/// How to pick the adapter.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Backends to try. `None`: `WGPU_BACKEND` from the environment if set, else the native backends
    /// (Vulkan, Metal, DX12; lavapipe on CPU-only Linux) first and GL as the fallback.
    pub backends: Option<wgpu::Backends>,
    /// Record per-kernel GPU time through timestamp queries (when the adapter has them).
    pub profile: bool,
}

/// Optional adapter features that kernels may use as fast paths. Never required.
#[derive(Clone, Copy, Debug, Default)]
pub struct Capabilities {
    pub subgroups: bool,
    pub subgroup_min_size: u32,
    pub subgroup_max_size: u32,
    pub shader_f16: bool,
    pub timestamps: bool,
}

/// One GPU device with its queue, limits, optional features and kernel cache.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub caps: Capabilities,
    pub(crate) kernels: KernelCache,
    pub(crate) profiler: Mutex<Option<Profiler>>,
    placeholder: std::sync::OnceLock<crate::Tensor>,
    pub(crate) textures: crate::texture_pool::TexturePool,
    /// The first GPU error no error scope caught (in the browser, where scopes resolve
    /// asynchronously): the next readback reports it instead of returning wrong data.
    uncaptured: std::sync::Arc<Mutex<Option<String>>>,
}

/// Features we use when the adapter has them.
fn wanted_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    let optional =
        wgpu::Features::SUBGROUP | wgpu::Features::SHADER_F16 | wgpu::Features::TIMESTAMP_QUERY;
    adapter.features() & optional
}

fn backend_order(options: &GpuOptions) -> Vec<wgpu::Backends> {
    if let Some(b) = options.backends {
        return vec![b];
    }
    if let Some(b) = wgpu::Backends::from_env() {
        return vec![b];
    }
    if cfg!(target_arch = "wasm32") {
        vec![wgpu::Backends::BROWSER_WEBGPU]
    } else {
        vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL]
    }
}

fn backend_names(order: &[wgpu::Backends]) -> String {
    let mut names = Vec::new();
    for b in order {
        for (flag, name) in [
            (wgpu::Backends::VULKAN, "Vulkan"),
            (wgpu::Backends::METAL, "Metal"),
            (wgpu::Backends::DX12, "DX12"),
            (wgpu::Backends::GL, "GL"),
            (wgpu::Backends::BROWSER_WEBGPU, "WebGPU"),
        ] {
            if b.contains(flag) && !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names.join(", ")
}

impl GpuContext {
    /// Opens a headless device (blocking). See [`GpuOptions`] for the adapter choice.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(options: &GpuOptions) -> Result<Self> {
        pollster::block_on(Self::new_async(options))
    }

    /// Opens a headless device.
    pub async fn new_async(options: &GpuOptions) -> Result<Self> {
        let order = backend_order(options);
        for backends in &order {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = *backends;
            let instance = wgpu::Instance::new(desc);
            let adapter = match instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                })
                .await
            {
                Ok(a) => a,
                Err(e) => {
                    log::debug!("no adapter for {backends:?}: {e}");
                    continue;
                }
            };
            let info = adapter.get_info();
            let (device, queue) = adapter
                .request_device(&Self::device_descriptor(&adapter))
                .await
                .map_err(|source| GpuError::RequestDevice {
                    adapter: info.name.clone(),
                    source,
                })?;
            let ctx = Self::from_device(&adapter, device, queue);
            if options.profile {
                ctx.set_profiling(true);
            }
            return Ok(ctx);
        }
        Err(GpuError::NoAdapter {
            tried: backend_names(&order),
        })
    }

    /// The device to ask `adapter` for: its own limits (default limits give GL no compute) and the
    /// optional features the kernels use. Devices created elsewhere (a viewer's) should ask for it.
    pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
        wgpu::DeviceDescriptor {
            label: Some("stylos"),
            required_features: wanted_features(adapter),
            required_limits: adapter.limits(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }
    }

    /// Wraps a device created elsewhere (for example eframe's), so compute shares it with display.
    pub fn from_device(adapter: &wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let info = adapter.get_info();
        let features = device.features();
        let caps = Capabilities {
            subgroups: features.contains(wgpu::Features::SUBGROUP),
            subgroup_min_size: info.subgroup_min_size,
            subgroup_max_size: info.subgroup_max_size,
            shader_f16: features.contains(wgpu::Features::SHADER_F16),
            timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
        };
        log::info!(
            "GPU adapter: {} ({:?}, {:?}); subgroups {} ({}..{}), f16 {}, timestamps {}",
            info.name,
            info.backend,
            info.device_type,
            caps.subgroups,
            caps.subgroup_min_size,
            caps.subgroup_max_size,
            caps.shader_f16,
            caps.timestamps
        );
        let uncaptured = std::sync::Arc::new(Mutex::new(None));
        Self::record_uncaptured_errors(&device, &uncaptured);
        Self {
            limits: device.limits(),
            device,
            queue,
            adapter_info: info,
            caps,
            kernels: KernelCache::default(),
            profiler: Mutex::new(None),
            placeholder: std::sync::OnceLock::new(),
            textures: Default::default(),
            uncaptured,
        }
    }

    /// Keeps the first GPU error that no error scope catches (out of memory, for example) and a
    /// device loss in `slot`, instead of wgpu's default of panicking: the next readback reports it.
    fn record_uncaptured_errors(
        device: &wgpu::Device,
        slot: &std::sync::Arc<Mutex<Option<String>>>,
    ) {
        // The first error is the cause; those after it are mostly its consequences.
        let keep = |slot: &Mutex<Option<String>>, text: String| {
            let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
            if s.is_none() {
                log::error!("GPU error: {text}");
                *s = Some(text);
            } else {
                log::debug!("GPU error: {text}");
            }
        };
        let errors = slot.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            let text = match &e {
                wgpu::Error::OutOfMemory { .. } => format!("{}: {e}", crate::error::OUT_OF_MEMORY),
                _ => e.to_string(),
            };
            keep(&errors, text);
        }));
        let lost = slot.clone();
        device.set_device_lost_callback(move |reason, message| {
            // Dropping the device reports `Destroyed`; that is no failure.
            if reason != wgpu::DeviceLostReason::Destroyed {
                keep(
                    &lost,
                    format!("{} ({reason:?}: {message})", crate::error::DEVICE_LOST),
                );
            }
        });
    }

    /// Fails with [`GpuError::Device`] if the GPU reported an error no scope caught since the
    /// last check (a readback checks too).
    pub fn check_device(&self) -> Result<()> {
        match self.take_uncaptured_error() {
            Some(e) => Err(GpuError::Device(e)),
            None => Ok(()),
        }
    }

    /// The first GPU error that no error scope caught since the last call, if any.
    pub fn take_uncaptured_error(&self) -> Option<String> {
        self.uncaptured
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
    }

    /// One line naming the adapter and backend, for logs and CLI banners.
    pub fn describe(&self) -> String {
        // Browsers may keep the adapter's name to themselves.
        let name = match self.adapter_info.name.as_str() {
            "" => "unnamed adapter",
            n => n,
        };
        format!(
            "{name} ({:?}, {:?})",
            self.adapter_info.backend, self.adapter_info.device_type
        )
    }

    /// Whether the adapter is a CPU driver (lavapipe, SwiftShader), which several kernels choose
    /// variants for.
    pub fn is_cpu(&self) -> bool {
        self.adapter_info.device_type == wgpu::DeviceType::Cpu
    }

    /// A small zero tensor to bind where an optional input (bias, residual) is absent.
    pub fn placeholder(&self) -> crate::Tensor {
        self.placeholder
            .get_or_init(|| {
                crate::Tensor::from_f32(self, &[4], &[0.0; 4])
                    .expect("a 16-byte buffer always fits")
            })
            .clone()
    }

    /// The largest storage binding this device accepts, in bytes.
    pub fn max_binding_bytes(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// Turns per-kernel timing on or off (a no-op without timestamp queries).
    pub fn set_profiling(&self, on: bool) {
        let mut p = self.profiler.lock().unwrap_or_else(|e| e.into_inner());
        *p = (on && self.caps.timestamps).then(|| Profiler::new(&self.device, &self.queue));
    }

    /// Waits until all submitted work has finished.
    pub fn wait_idle(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Readback(e.to_string()))
    }
}

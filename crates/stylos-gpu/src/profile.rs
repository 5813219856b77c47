/// GPU time of one dispatch, measured with timestamp queries.
#[derive(Clone, Debug)]
pub struct KernelTiming {
    pub label: String,
    pub nanos: f64,
}

/// Collected timings while profiling is on.
pub(crate) struct Profiler {
    // Read when timings are collected, which happens natively only.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub(crate) period_ns: f64,
    pub(crate) timings: Vec<KernelTiming>,
}

impl Profiler {
    pub(crate) fn new(_device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        Self {
            period_ns: queue.get_timestamp_period() as f64,
            timings: Vec::new(),
        }
    }
}

/// Timestamp queries of one batch: two per dispatch.
pub(crate) struct BatchQueries {
    pub(crate) set: wgpu::QuerySet,
    pub(crate) labels: Vec<String>,
    pub(crate) capacity: u32,
}

impl BatchQueries {
    pub(crate) const MAX_DISPATCHES: u32 = 2048;

    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let capacity = Self::MAX_DISPATCHES;
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("kernel timings"),
            ty: wgpu::QueryType::Timestamp,
            count: capacity * 2,
        });
        Self {
            set,
            labels: Vec::new(),
            capacity,
        }
    }
}

impl crate::GpuContext {
    /// Takes the per-kernel timings recorded since the last call (empty unless profiling is on).
    pub fn take_timings(&self) -> Vec<KernelTiming> {
        let mut p = self.profiler.lock().unwrap_or_else(|e| e.into_inner());
        p.as_mut()
            .map(|p| std::mem::take(&mut p.timings))
            .unwrap_or_default()
    }
}

//! The Stylos-rs viewer: open a scene, choose which content views feed the stylizer, pick a style
//! (or two, and blend them), and orbit the stylized 3D Gaussians, natively (eframe on wgpu) and in
//! the browser (the same app compiled to wasm, on WebGPU). The 3D view is rendered by the WGSL
//! rasterizer on eframe's own device and shown without leaving the GPU.
pub mod app;
pub mod content;
pub mod engine;
mod files;
pub mod jobs;
#[cfg(not(target_arch = "wasm32"))]
pub mod network;
pub mod orbit;
pub mod scene_view;
#[cfg(not(target_arch = "wasm32"))]
pub mod script;
pub mod styles;
#[cfg(target_arch = "wasm32")]
pub mod web;

use std::sync::Arc;

pub use app::ViewerApp;

/// eframe's wgpu setup: the device asks for the adapter's own limits and the optional features
/// the compute kernels use (the default limits give GL no compute), on `backends` when given
/// (else `WGPU_BACKEND` or every native backend).
pub fn wgpu_configuration(
    backends: Option<stylos::gpu::wgpu::Backends>,
) -> egui_wgpu::WgpuConfiguration {
    use egui_wgpu::{WgpuSetup, WgpuSetupCreateNew};
    let mut create = WgpuSetupCreateNew::without_display_handle();
    if let Some(b) = backends {
        create.instance_descriptor.backends = b;
    }
    create.device_descriptor = Arc::new(stylos::gpu::GpuContext::device_descriptor);
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: WgpuSetup::CreateNew(create),
        ..Default::default()
    }
}

/// The compute context on eframe's device.
pub fn gpu_from_frame(
    cc: &eframe::CreationContext<'_>,
) -> Result<Arc<stylos::gpu::GpuContext>, String> {
    let rs = cc
        .wgpu_render_state
        .as_ref()
        .ok_or("eframe started without its wgpu renderer")?;
    Ok(Arc::new(stylos::gpu::GpuContext::from_device(
        &rs.adapter,
        rs.device.clone(),
        rs.queue.clone(),
    )))
}

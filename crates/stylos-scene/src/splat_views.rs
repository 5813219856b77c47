//! A 3D Gaussian scene as content: views rendered by the tile rasterizer, with RGB composited over a
//! background, depth as the expected depth divided by the accumulated opacity where the opacity
//! reaches one half (0 elsewhere: no surface), and the camera.
use stylos_gpu::GpuContext;
use stylos_splat::camera::Camera;
use stylos_splat::raster::{RasterCamera, Rasterizer};
use stylos_splat::scene::GpuGaussians;

use crate::{ContentView, Result, Rgb8};

/// Accumulated opacity at which a pixel counts as showing a surface.
pub const MIN_ALPHA: f32 = 0.5;

/// Rendering options for splat content views.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplatViewOptions {
    pub background: [f32; 3],
    /// Depth range of the cameras (scene units).
    pub near: f32,
    pub far: f32,
}

impl Default for SplatViewOptions {
    fn default() -> Self {
        Self {
            background: [1.0; 3],
            near: 0.01,
            far: 1e4,
        }
    }
}

/// Renders `scene` from every camera (blocking readback, native only).
#[cfg(not(target_arch = "wasm32"))]
pub fn render(
    ctx: &GpuContext,
    scene: &GpuGaussians,
    cameras: &[Camera],
    options: &SplatViewOptions,
) -> Result<Vec<ContentView>> {
    pollster::block_on(render_async(ctx, scene, cameras, options))
}

/// [`render`], awaiting each readback (works in the browser).
pub async fn render_async(
    ctx: &GpuContext,
    scene: &GpuGaussians,
    cameras: &[Camera],
    options: &SplatViewOptions,
) -> Result<Vec<ContentView>> {
    let mut raster = Rasterizer::new();
    let splats = scene.splats();
    let mut views = Vec::with_capacity(cameras.len());
    for cam in cameras {
        let rc = RasterCamera::from_camera(cam, options.near, options.far);
        let image = raster
            .render_async(ctx, &splats, &rc, options.background)
            .await?;
        let rgb = Rgb8::from_unit(
            image.width,
            image.height,
            image.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]),
        )?;
        let depth = image
            .rgba
            .chunks_exact(4)
            .zip(&image.depth)
            .map(|(p, &d)| if p[3] >= MIN_ALPHA { d / p[3] } else { 0.0 })
            .collect();
        views.push(ContentView {
            rgb,
            depth: Some(depth),
            camera: Some(*cam),
        });
    }
    Ok(views)
}

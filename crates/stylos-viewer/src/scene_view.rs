//! The 3D view on the GPU: the tile rasterizer renders the Gaussian scene, a small kernel packs the
//! frame to RGBA8 and a buffer-to-texture copy puts it in the texture egui draws. Nothing passes
//! through the CPU. The intersection count of each frame is read back without blocking; when a
//! frame needed more intersections than the buffers held, the rasterizer grows and the view is
//! drawn again.
use std::sync::{Arc, Mutex};

use stylos::gpu::wgpu;
use stylos::gpu::{Batch, DType, GpuContext, GpuError, Grid, Tensor};
use stylos::scene::Rgb8;
use stylos::splat::camera::Camera;
use stylos::splat::raster::{RasterCamera, Rasterizer};
use stylos::splat::scene::{GaussianScene, GpuGaussians};

/// The texture format egui expects for user textures.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The texture the 3D view shows, with the buffer its frames are packed into.
pub struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    packed: Tensor,
    row_words: u32,
    pub width: u32,
    pub height: u32,
}

/// A frame's intersection count, read back without blocking.
#[derive(Default)]
struct Probe {
    buffer: Option<wgpu::Buffer>,
    /// Set by the map callback: `Some(true)` once mapped.
    mapped: Arc<Mutex<Option<bool>>>,
    pending: bool,
    capacity: usize,
}

/// Renders a Gaussian scene into a texture.
pub struct SceneView {
    rasterizer: Rasterizer,
    gaussians: Option<GpuGaussians>,
    target: Option<Target>,
    probe: Probe,
    pub background: [f32; 3],
    /// Depth range of the camera (the app sets it from the orbit distance).
    pub depth_range: (f32, f32),
    /// Something changed since the last frame (scene, size, camera or capacity).
    dirty: bool,
}

impl Default for SceneView {
    fn default() -> Self {
        Self {
            rasterizer: Rasterizer::new(),
            gaussians: None,
            target: None,
            probe: Probe::default(),
            background: [1.0; 3],
            depth_range: (1e-3, 1e4),
            dirty: true,
        }
    }
}

impl SceneView {
    /// Shows `scene` from now on.
    pub fn set_scene(&mut self, ctx: &GpuContext, scene: &GaussianScene) -> Result<(), GpuError> {
        self.gaussians = if scene.is_empty() {
            None
        } else {
            Some(GpuGaussians::upload(ctx, scene).map_err(|e| GpuError::Shape(e.to_string()))?)
        };
        self.dirty = true;
        Ok(())
    }

    /// Shows nothing.
    pub fn clear_scene(&mut self) {
        self.gaussians = None;
        self.dirty = true;
    }

    /// Gaussians shown.
    pub fn gaussians(&self) -> usize {
        self.gaussians.as_ref().map_or(0, |g| g.len())
    }

    /// Tile intersections the next frame's buffers hold.
    pub fn capacity(&self) -> usize {
        self.rasterizer.capacity()
    }

    pub fn has_scene(&self) -> bool {
        self.gaussians.is_some()
    }

    /// The next [`render_if_needed`](Self::render_if_needed) draws even if nothing changed.
    pub fn invalidate(&mut self) {
        self.dirty = true;
    }

    pub fn target(&self) -> Option<&Target> {
        self.target.as_ref()
    }

    /// Makes the texture `width × height` (at least 1×1); true when it was recreated (the caller
    /// registers the new texture with egui).
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<bool, GpuError> {
        let limit = ctx.device.limits().max_texture_dimension_2d;
        let (w, h) = (width.clamp(1, limit), height.clamp(1, limit));
        if self
            .target
            .as_ref()
            .is_some_and(|t| t.width == w && t.height == h)
        {
            return Ok(false);
        }
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("3d view"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        // Buffer-to-texture copies take rows of a multiple of 256 bytes.
        let row_words = w.div_ceil(64) * 64;
        let packed = Tensor::zeros(ctx, &[(row_words * h) as usize], DType::U32)?;
        self.target = Some(Target {
            texture,
            view,
            packed,
            row_words,
            width: w,
            height: h,
        });
        self.dirty = true;
        Ok(true)
    }

    /// Draws the scene from `camera` when something changed since the last frame; true when it
    /// drew. The camera's size must be the target's.
    pub fn render_if_needed(
        &mut self,
        ctx: &GpuContext,
        camera: &Camera,
        camera_changed: bool,
    ) -> Result<bool, GpuError> {
        if self.poll_capacity(ctx)? {
            self.dirty = true;
        }
        if !(self.dirty || camera_changed) {
            return Ok(false);
        }
        self.render(ctx, camera)?;
        Ok(true)
    }

    /// Records and submits one frame (no readback, no wait).
    pub fn render(&mut self, ctx: &GpuContext, camera: &Camera) -> Result<(), GpuError> {
        let Some(target) = &self.target else {
            return Ok(());
        };
        let k = camera.intrinsics;
        if (k.width, k.height) != (target.width, target.height) {
            return Err(GpuError::Shape(format!(
                "a {}×{} camera for a {}×{} view",
                k.width, k.height, target.width, target.height
            )));
        }
        let mut b = Batch::new(ctx);
        let frame = match &self.gaussians {
            Some(g) => {
                let rc = RasterCamera::from_camera(camera, self.depth_range.0, self.depth_range.1);
                Some(
                    self.rasterizer
                        .record(&mut b, &g.splats(), &rc, self.background)?,
                )
            }
            None => None,
        };
        let frame_rgba = match &frame {
            Some(f) => f.rgba.clone(),
            None => {
                // No scene: the background alone.
                let px = (target.width * target.height) as usize;
                let bg = self.background;
                let data: Vec<f32> = (0..px).flat_map(|_| [bg[0], bg[1], bg[2], 1.0]).collect();
                Tensor::from_f32(ctx, &[px, 4], &data)?
            }
        };
        let p = [target.width, target.height, target.row_words, 0];
        b.dispatch(
            &*ctx.kernel("viewer/pack_rgba8.wgsl", "pack_rgba8", &[])?,
            bytemuck::cast_slice(&p),
            &[&frame_rgba, &target.packed],
            Grid::xyz(target.width.div_ceil(8), target.height.div_ceil(8), 1),
        )?;
        b.copy_to_texture(&target.packed, 4 * target.row_words, &target.texture)?;
        let probe_src = frame.as_ref().map(|f| (f.sizes.clone(), f.capacity));
        b.submit()?;
        if let Some((sizes, capacity)) = probe_src {
            self.start_probe(ctx, &sizes, capacity);
        }
        self.dirty = false;
        Ok(())
    }

    /// Copies the frame's intersection counts to a mappable buffer and asks for a map, unless the
    /// previous one is still pending (then this frame goes unchecked; the next is checked).
    fn start_probe(&mut self, ctx: &GpuContext, sizes: &Tensor, capacity: usize) {
        if self.probe.pending {
            return;
        }
        let buffer = self
            .probe
            .buffer
            .get_or_insert_with(|| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("3d view intersections"),
                    size: 8,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })
            .clone();
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(sizes.buffer(), 0, &buffer, 0, 8);
        ctx.queue.submit([enc.finish()]);
        let flag = self.probe.mapped.clone();
        *flag.lock().unwrap_or_else(|e| e.into_inner()) = None;
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            *flag.lock().unwrap_or_else(|e| e.into_inner()) = Some(r.is_ok());
        });
        self.probe.pending = true;
        self.probe.capacity = capacity;
    }

    /// Checks the last probe without waiting; true when the frame was incomplete and the
    /// rasterizer has grown (draw again).
    fn poll_capacity(&mut self, ctx: &GpuContext) -> Result<bool, GpuError> {
        if !self.probe.pending {
            return Ok(false);
        }
        #[cfg(not(target_arch = "wasm32"))]
        let _ = ctx.device.poll(wgpu::PollType::Poll);
        let state = *self.probe.mapped.lock().unwrap_or_else(|e| e.into_inner());
        let Some(ok) = state else {
            return Ok(false);
        };
        self.probe.pending = false;
        let Some(buffer) = &self.probe.buffer else {
            return Ok(false);
        };
        if !ok {
            return Ok(false);
        }
        let needed = {
            let view = buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            let words: &[u32] = bytemuck::cast_slice(&view);
            words[1] as usize
        };
        buffer.unmap();
        if needed > self.probe.capacity {
            self.rasterizer.grow(ctx, needed)?;
            return Ok(true);
        }
        // Every frame allocates (and the driver clears) buffers of the full capacity: after a
        // close-up needed many, shrink back once far fewer are needed.
        if needed < self.probe.capacity / 3 && self.probe.capacity > 4096 {
            self.rasterizer.grow(ctx, needed.max(1024))?;
        }
        Ok(false)
    }

    /// Reads the last drawn frame back (the same bytes the texture holds): for screenshots of the
    /// 3D view and for tests.
    pub async fn read_pixels(&self, ctx: &GpuContext) -> Result<Rgb8, GpuError> {
        let Some(t) = &self.target else {
            return Err(GpuError::Shape("the 3D view has no size yet".into()));
        };
        let words = ctx.read_words_async(&[&t.packed]).await?.remove(0);
        let row = t.row_words as usize;
        let rgb: Vec<u8> = (0..t.height as usize)
            .flat_map(|y| {
                words[y * row..y * row + t.width as usize]
                    .iter()
                    .flat_map(|p| {
                        let b = p.to_le_bytes();
                        [b[0], b[1], b[2]]
                    })
            })
            .collect();
        Rgb8::new(t.width, t.height, rgb).map_err(|e| GpuError::Shape(e.to_string()))
    }

    /// Draws one frame from `camera` and waits for it, growing until every intersection fits (for
    /// exports and tests, where a complete frame matters more than not waiting).
    pub async fn render_complete(
        &mut self,
        ctx: &GpuContext,
        camera: &Camera,
    ) -> Result<Rgb8, GpuError> {
        let Some(g) = &self.gaussians else {
            self.render(ctx, camera)?;
            return self.read_pixels(ctx).await;
        };
        let rc = RasterCamera::from_camera(camera, self.depth_range.0, self.depth_range.1);
        // The complete render sizes the buffers; then the view's own path draws the frame.
        self.rasterizer
            .render_async(ctx, &g.splats(), &rc, self.background)
            .await?;
        self.render(ctx, camera)?;
        self.read_pixels(ctx).await
    }
}

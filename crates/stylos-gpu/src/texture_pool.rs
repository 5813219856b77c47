//! 3-D rgba32float textures reused once nothing holds them. wgpu clears every new texture before its
//! first use (it cannot know which texels a shader writes), and the feature-map and padded-input
//! textures of the CPU-adapter kernels are made per conv: reusing them skips those clears.
use std::sync::{Arc, Mutex};

use crate::context::GpuContext;

/// A texture from [`GpuContext::texture_3d`]; it goes back to the pool when the last clone drops.
#[derive(Debug)]
pub struct PooledTexture {
    pub view: wgpu::TextureView,
    /// The texture itself, for copies into it.
    pub texture: wgpu::Texture,
    size: [u32; 3],
}

/// Free textures are released, oldest first, while they hold more than this.
const KEEP_BYTES: u64 = 256 << 20;

impl PooledTexture {
    fn bytes(&self) -> u64 {
        self.size.iter().map(|&d| d as u64).product::<u64>() * 16
    }
}

#[derive(Default)]
pub(crate) struct TexturePool(Mutex<Vec<Arc<PooledTexture>>>);

impl GpuContext {
    /// A 3-D rgba32float texture of `size` texels (storage and sampled), its contents undefined:
    /// one no longer held elsewhere when the pool has one of that size. Later dispatches that write
    /// it are ordered after the earlier ones that read it, as for any resource of a batch.
    pub fn texture_3d(&self, size: [u32; 3]) -> Arc<PooledTexture> {
        let mut pool = self.textures.0.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(t) = pool
            .iter()
            .find(|t| t.size == size && Arc::strong_count(t) == 1)
        {
            return t.clone();
        }
        let mut free: u64 = pool
            .iter()
            .filter(|t| Arc::strong_count(t) == 1)
            .map(|t| t.bytes())
            .sum();
        pool.retain(|t| {
            let release = free > KEEP_BYTES && Arc::strong_count(t) == 1;
            if release {
                free -= t.bytes();
            }
            !release
        });
        let [width, height, depth] = size;
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("pooled 3-D texture"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: depth,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let t = Arc::new(PooledTexture {
            view,
            texture,
            size,
        });
        pool.push(t.clone());
        t
    }
}

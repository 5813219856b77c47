//! Content views of a glTF scene ([`MeshScene`]) rendered with a WGSL render pipeline on the shared
//! device: RGB (base colour with a fixed soft light, see `shaders/scene/mesh.wgsl`), linear depth
//! (camera-space z, 0 where nothing was drawn) and the camera.
use stylos_gpu::wgpu::{self, util::DeviceExt};
use stylos_gpu::{DType, GpuContext, Tensor};
use stylos_splat::camera::Camera;

use crate::gltf_scene::{Alpha, MeshScene, Wrap};
use crate::{ContentView, Result, Rgb8, SceneError};

/// Rendering options for mesh content views.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshViewOptions {
    /// Linear RGB where nothing is drawn.
    pub background: [f32; 3],
    pub near: f32,
    pub far: f32,
}

impl Default for MeshViewOptions {
    fn default() -> Self {
        Self {
            background: [1.0; 3],
            near: 0.01,
            far: 1e4,
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuVertex {
    position: [f32; 3],
    uv: [f32; 2],
    color: [f32; 4],
}

struct GpuDraw {
    vertices: wgpu::Buffer,
    count: u32,
    bind_group: wgpu::BindGroup,
}

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_VALUE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// A scene uploaded once and rendered from any number of cameras.
pub struct MeshRenderer {
    pipeline: wgpu::RenderPipeline,
    view_layout: wgpu::BindGroupLayout,
    draws: Vec<GpuDraw>,
}

impl MeshRenderer {
    pub fn new(ctx: &GpuContext, scene: &MeshScene) -> Result<Self> {
        let device = &ctx.device;
        let source = stylos_gpu::resolved_source("scene/mesh.wgsl")?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene/mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene/mesh.wgsl"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<GpuVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2, 2 => Float32x4],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[
                    Some(COLOR_FORMAT.into()),
                    Some(DEPTH_VALUE_FORMAT.into()),
                ],
            }),
            multiview_mask: None,
            cache: None,
        });
        let material_layout = pipeline.get_bind_group_layout(1);
        let white = upload_texture(ctx, 1, 1, &[255; 4]);
        let textures: Vec<wgpu::Texture> = scene
            .textures
            .iter()
            .map(|t| upload_texture(ctx, t.width, t.height, &t.rgba))
            .collect();
        let mut draws = Vec::new();
        for d in &scene.draws {
            let m = &scene.materials[d.material];
            let cutoff = match m.alpha {
                Alpha::Opaque => -1.0,
                Alpha::Mask(c) => c,
            };
            let (texture, sampling) = match m.texture {
                Some((i, s)) => (&textures[i], Some(s)),
                None => (&white, None),
            };
            let address = |w: Wrap| match w {
                Wrap::Repeat => wgpu::AddressMode::Repeat,
                Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
                Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
            };
            let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
                address_mode_u: sampling.map_or(wgpu::AddressMode::Repeat, |s| address(s.repeat_u)),
                address_mode_v: sampling.map_or(wgpu::AddressMode::Repeat, |s| address(s.repeat_v)),
                mag_filter: if sampling.is_some_and(|s| s.nearest) {
                    wgpu::FilterMode::Nearest
                } else {
                    wgpu::FilterMode::Linear
                },
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            });
            let uniform: [f32; 8] = [
                m.base_color[0],
                m.base_color[1],
                m.base_color[2],
                m.base_color[3],
                cutoff,
                sampling.is_some() as u32 as f32,
                0.0,
                0.0,
            ];
            let ubuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::cast_slice(&uniform),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let view = texture.create_view(&Default::default());
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &material_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: ubuf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                ],
            });
            let verts: Vec<GpuVertex> = d
                .vertices
                .iter()
                .map(|v| GpuVertex {
                    position: v.position,
                    uv: v.uv,
                    color: v.color,
                })
                .collect();
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX,
            });
            draws.push(GpuDraw {
                vertices,
                count: verts.len() as u32,
                bind_group,
            });
        }
        Ok(Self {
            view_layout: pipeline.get_bind_group_layout(0),
            pipeline,
            draws,
        })
    }

    /// Renders one view (blocking readback, native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render(
        &self,
        ctx: &GpuContext,
        camera: &Camera,
        options: &MeshViewOptions,
    ) -> Result<ContentView> {
        pollster::block_on(self.render_async(ctx, camera, options))
    }

    /// [`render`](Self::render), awaiting the readback (works in the browser).
    pub async fn render_async(
        &self,
        ctx: &GpuContext,
        camera: &Camera,
        options: &MeshViewOptions,
    ) -> Result<ContentView> {
        let k = camera.intrinsics;
        let (w, h) = (k.width, k.height);
        let limit = ctx.device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > limit || h > limit {
            return Err(SceneError::Input(format!(
                "a {w}×{h} view (this device renders at most {limit}×{limit})"
            )));
        }
        if !(options.near > 0.0 && options.far > options.near) {
            return Err(SceneError::Input(format!(
                "depth range {}..{} (need 0 < near < far)",
                options.near, options.far
            )));
        }
        let device = &ctx.device;
        let m = camera.world_to_camera;
        let uniform: [f32; 20] = [
            m[0][0],
            m[0][1],
            m[0][2],
            m[0][3],
            m[1][0],
            m[1][1],
            m[1][2],
            m[1][3],
            m[2][0],
            m[2][1],
            m[2][2],
            m[2][3],
            k.fx,
            k.fy,
            k.cx,
            k.cy,
            w as f32,
            h as f32,
            options.near,
            options.far,
        ];
        let ubuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let view_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.view_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: ubuf.as_entire_binding(),
            }],
        });
        let target = |format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let (color, depth_value, zbuf) = (
            target(COLOR_FORMAT),
            target(DEPTH_VALUE_FORMAT),
            target(wgpu::TextureFormat::Depth32Float),
        );
        let views = [&color, &depth_value, &zbuf].map(|t| t.create_view(&Default::default()));
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let bg = options.background;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("mesh views"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &views[0],
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: bg[0] as f64,
                                g: bg[1] as f64,
                                b: bg[2] as f64,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &views[1],
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &views[2],
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &view_group, &[]);
            for d in &self.draws {
                pass.set_bind_group(1, &d.bind_group, &[]);
                pass.set_vertex_buffer(0, d.vertices.slice(..));
                pass.draw(0..d.count, 0..1);
            }
        }
        // Rows of copies are padded to 256 bytes.
        let row_words = (4 * w).div_ceil(256) * 64;
        let words = (row_words * h) as usize;
        let out_color = Tensor::zeros(ctx, &[words], DType::U32)?;
        let out_depth = Tensor::zeros(ctx, &[words], DType::U32)?;
        for (tex, out) in [(&color, &out_color), (&depth_value, &out_depth)] {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: tex,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: out.buffer(),
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(4 * row_words),
                        rows_per_image: Some(h),
                    },
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
        }
        ctx.queue.submit([encoder.finish()]);
        let got = ctx.read_words_async(&[&out_color, &out_depth]).await?;
        let row = row_words as usize;
        let rgb: Vec<u8> = (0..h as usize)
            .flat_map(|y| {
                got[0][y * row..y * row + w as usize].iter().flat_map(|p| {
                    let b = p.to_le_bytes();
                    [b[0], b[1], b[2]]
                })
            })
            .collect();
        let depth: Vec<f32> = (0..h as usize)
            .flat_map(|y| {
                got[1][y * row..y * row + w as usize]
                    .iter()
                    .map(|&v| f32::from_bits(v))
            })
            .collect();
        Ok(ContentView {
            rgb: Rgb8::new(w, h, rgb)?,
            depth: Some(depth),
            camera: Some(*camera),
        })
    }
}

fn upload_texture(ctx: &GpuContext, width: u32, height: u32, rgba: &[u8]) -> wgpu::Texture {
    ctx.device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        rgba,
    )
}

use wgpu::util::DeviceExt;

use crate::{
    context::GpuContext, error::Result, grid::Grid, kernels::Kernel, profile::BatchQueries,
    tensor::Tensor,
};

/// A resource bound after a dispatch's uniform block: a tensor (as storage, or as a uniform block
/// where the kernel declares one) or a texture view.
pub enum Binding<'t> {
    Tensor(&'t Tensor),
    /// `size` bytes of a tensor from byte `offset` (a multiple of the adapter's offset alignment).
    TensorRange(&'t Tensor, u64, u64),
    Texture(&'t wgpu::TextureView),
    /// A binding number the kernel does not use (entry points of one file that differ in outputs).
    Unused,
}

/// Many dispatches recorded into one command buffer and submitted together.
pub struct Batch<'a> {
    ctx: &'a GpuContext,
    /// The compute pass consecutive dispatches share (without profiling): on lavapipe a pass per
    /// dispatch costs about 30 µs more than a dispatch within one. Ended before any copy or clear,
    /// and declared before the encoder so that a batch dropped unsubmitted ends it first.
    pass: Option<wgpu::ComputePass<'static>>,
    encoder: wgpu::CommandEncoder,
    queries: Option<BatchQueries>,
    dispatches: usize,
}

enum Dispatch<'b> {
    Direct(Grid),
    Indirect(&'b wgpu::Buffer, u64),
}

/// Uniform blocks are bound whole; round them to 16 bytes as uniform layout rules expect.
fn padded_params(params: &[u8]) -> Vec<u8> {
    let mut v = params.to_vec();
    v.resize(params.len().div_ceil(16).max(1) * 16, 0);
    v
}

impl<'a> Batch<'a> {
    pub fn new(ctx: &'a GpuContext) -> Self {
        let encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("batch"),
            });
        let profiling = ctx
            .profiler
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .is_some();
        let queries = profiling.then(|| BatchQueries::new(&ctx.device));
        Self {
            ctx,
            encoder,
            pass: None,
            queries,
            dispatches: 0,
        }
    }

    /// The encoder, with the shared compute pass ended (for copies and clears).
    fn encoder(&mut self) -> &mut wgpu::CommandEncoder {
        self.pass = None;
        &mut self.encoder
    }

    pub fn ctx(&self) -> &'a GpuContext {
        self.ctx
    }

    /// Records one dispatch: `params` at binding 0 (a uniform block), `tensors` at 1, 2, ...
    pub fn dispatch(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        tensors: &[&Tensor],
        grid: Grid,
    ) -> Result<()> {
        let buffers: Vec<&wgpu::Buffer> = tensors.iter().map(|t| t.buffer()).collect();
        self.dispatch_buffers(kernel, params, &buffers, grid)
    }

    /// As [`Batch::dispatch`], with the workgroup counts read on the GPU from three u32 at
    /// `args[offset..]` (written by an earlier kernel, for example [`Batch::indirect_args`]).
    pub fn dispatch_indirect(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        tensors: &[&Tensor],
        args: &Tensor,
        offset: u64,
    ) -> Result<()> {
        let buffers: Vec<&wgpu::Buffer> = tensors.iter().map(|t| t.buffer()).collect();
        self.record(
            kernel,
            params,
            &buffers,
            Dispatch::Indirect(args.buffer(), offset),
        )
    }

    /// Records a kernel that turns the item count `count[index]` (u32, on the GPU) into indirect
    /// dispatch arguments for workgroups of `group_size` items, folded over x and y like
    /// [`Grid::linear`]. Returns the argument tensor.
    pub fn indirect_args(&mut self, count: &Tensor, index: u32, group_size: u32) -> Result<Tensor> {
        let args = Tensor::zeros(self.ctx, &[4], crate::DType::U32)?;
        let k = self
            .ctx
            .kernel("gpu/indirect_args.wgsl", "indirect_args", &[])?;
        let params = [index, group_size, crate::grid::MAX_GROUPS_PER_DIM, 0];
        self.dispatch(
            &k,
            bytemuck::cast_slice(&params),
            &[count, &args],
            Grid::xyz(1, 1, 1),
        )?;
        Ok(args)
    }

    /// Fills a tensor with zero bytes.
    pub fn clear(&mut self, t: &Tensor) {
        self.encoder().clear_buffer(t.buffer(), 0, None);
    }

    /// As [`Batch::dispatch`], with plain buffers.
    pub fn dispatch_buffers(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        buffers: &[&wgpu::Buffer],
        grid: Grid,
    ) -> Result<()> {
        self.record(kernel, params, buffers, Dispatch::Direct(grid))
    }

    fn record(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        buffers: &[&wgpu::Buffer],
        dispatch: Dispatch,
    ) -> Result<()> {
        let resources = buffers
            .iter()
            .map(|b| Some(b.as_entire_binding()))
            .collect();
        self.record_resources(kernel, params, resources, dispatch)
    }

    /// As [`Batch::dispatch`], with textures among the bindings (at 1, 2, ... in order).
    pub fn dispatch_bindings(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        bindings: &[Binding],
        grid: Grid,
    ) -> Result<()> {
        let resources = bindings
            .iter()
            .map(|b| match b {
                Binding::Tensor(t) => Some(t.buffer().as_entire_binding()),
                Binding::TensorRange(t, offset, size) => {
                    Some(wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: t.buffer(),
                        offset: *offset,
                        size: wgpu::BufferSize::new(*size),
                    }))
                }
                Binding::Texture(v) => Some(wgpu::BindingResource::TextureView(v)),
                Binding::Unused => None,
            })
            .collect();
        self.record_resources(kernel, params, resources, Dispatch::Direct(grid))
    }

    fn record_resources(
        &mut self,
        kernel: &Kernel,
        params: &[u8],
        resources: Vec<Option<wgpu::BindingResource>>,
        dispatch: Dispatch,
    ) -> Result<()> {
        let device = &self.ctx.device;
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: &padded_params(params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }];
        for (i, resource) in resources.into_iter().enumerate() {
            if let Some(resource) = resource {
                entries.push(wgpu::BindGroupEntry {
                    binding: i as u32 + 1,
                    resource,
                });
            }
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&kernel.label),
            layout: &kernel.layout,
            entries: &entries,
        });
        // A wrong binding list is a bug in an op, but it must surface as an error, not a panic.
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(crate::GpuError::Validation(format!(
                "{}: {e}",
                kernel.label
            )));
        }
        #[cfg(target_arch = "wasm32")]
        drop(scope);
        let timestamp_writes = match &mut self.queries {
            Some(q) if (q.labels.len() as u32) < q.capacity => {
                let i = q.labels.len() as u32;
                q.labels.push(kernel.label.clone());
                Some(wgpu::ComputePassTimestampWrites {
                    query_set: &q.set,
                    beginning_of_pass_write_index: Some(2 * i),
                    end_of_pass_write_index: Some(2 * i + 1),
                })
            }
            _ => None,
        };
        // Timed dispatches take a pass each (the timestamps are the pass's); the others share one.
        let mut own;
        let pass = match timestamp_writes {
            Some(timestamp_writes) => {
                self.pass = None;
                own = self
                    .encoder
                    .begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(&kernel.label),
                        timestamp_writes: Some(timestamp_writes),
                    })
                    .forget_lifetime();
                &mut own
            }
            None => self.pass.get_or_insert_with(|| {
                self.encoder
                    .begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("batch"),
                        timestamp_writes: None,
                    })
                    .forget_lifetime()
            }),
        };
        pass.set_pipeline(&kernel.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        match dispatch {
            Dispatch::Direct(grid) => {
                let [x, y, z] = grid.0;
                pass.dispatch_workgroups(x, y, z);
            }
            Dispatch::Indirect(buffer, offset) => pass.dispatch_workgroups_indirect(buffer, offset),
        }
        self.dispatches += 1;
        Ok(())
    }

    /// Copies `src` into `dst` (whole buffers of equal size, or the smaller one).
    pub fn copy(&mut self, src: &Tensor, dst: &Tensor) {
        let size = src.buffer().size().min(dst.buffer().size());
        self.encoder()
            .copy_buffer_to_buffer(src.buffer(), 0, dst.buffer(), 0, size);
    }

    /// Copies `bytes` bytes of `src` from byte `src_offset` into `dst` at byte `dst_offset` (all
    /// multiples of 4, within both buffers).
    pub fn copy_range(
        &mut self,
        src: &Tensor,
        src_offset: u64,
        dst: &Tensor,
        dst_offset: u64,
        bytes: u64,
    ) -> Result<()> {
        let aligned = [src_offset, dst_offset, bytes].iter().all(|v| v % 4 == 0);
        if !aligned
            || src_offset + bytes > src.buffer().size()
            || dst_offset + bytes > dst.buffer().size()
        {
            return Err(crate::GpuError::Shape(format!(
                "a copy of {bytes} bytes from {src_offset} of {} into {dst_offset} of {} bytes",
                src.buffer().size(),
                dst.buffer().size()
            )));
        }
        self.encoder().copy_buffer_to_buffer(
            src.buffer(),
            src_offset,
            dst.buffer(),
            dst_offset,
            bytes,
        );
        Ok(())
    }

    /// Copies rows of `src`, `bytes_per_row` apart (a multiple of 256), into the whole of
    /// `texture`'s first level (every layer or depth slice, `height` rows each): a GPU-side copy,
    /// for showing a result without a readback or filling a feature-map texture.
    pub fn copy_to_texture(
        &mut self,
        src: &Tensor,
        bytes_per_row: u32,
        texture: &wgpu::Texture,
    ) -> Result<()> {
        let size = texture.size();
        let needed = bytes_per_row as u64 * size.height as u64 * size.depth_or_array_layers as u64;
        if !bytes_per_row.is_multiple_of(256) || src.buffer().size() < needed {
            return Err(crate::GpuError::Shape(format!(
                "a {}×{} texture copy needs rows of a multiple of 256 bytes and {needed} bytes, got rows of {bytes_per_row} and {}",
                size.width,
                size.height,
                src.buffer().size()
            )));
        }
        self.encoder().copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: src.buffer(),
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(bytes_per_row),
                    rows_per_image: Some(size.height),
                },
            },
            texture.as_image_copy(),
            size,
        );
        Ok(())
    }

    /// Number of dispatches recorded so far.
    pub fn len(&self) -> usize {
        self.dispatches
    }
    pub fn is_empty(&self) -> bool {
        self.dispatches == 0
    }

    /// Submits everything recorded. Does not wait, except to collect timings when profiling.
    pub fn submit(self) -> Result<()> {
        let Batch {
            ctx,
            mut encoder,
            pass,
            queries,
            ..
        } = self;
        drop(pass);
        let Some(q) = queries.filter(|q| !q.labels.is_empty()) else {
            ctx.queue.submit([encoder.finish()]);
            return Ok(());
        };
        let n = q.labels.len() as u32 * 2;
        let bytes = n as u64 * 8;
        let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        encoder.resolve_query_set(&q.set, 0..n, &resolve, 0);
        ctx.queue.submit([encoder.finish()]);
        // In the browser timings would need an await here; they are collected natively only.
        #[cfg(not(target_arch = "wasm32"))]
        {
            let t = Tensor::from_raw_buffer(resolve, &[n as usize], crate::DType::U32);
            let words = ctx.read_words(&[&t])?.remove(0);
            let mut p = ctx.profiler.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(p) = p.as_mut() {
                for (i, label) in q.labels.into_iter().enumerate() {
                    let ts = |j: usize| words[2 * j] as u64 | (words[2 * j + 1] as u64) << 32;
                    let (a, b) = (ts(2 * i), ts(2 * i + 1));
                    p.timings.push(crate::KernelTiming {
                        label,
                        nanos: b.saturating_sub(a) as f64 * p.period_ns,
                    });
                }
            }
        }
        Ok(())
    }
}

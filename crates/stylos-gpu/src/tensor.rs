use wgpu::util::DeviceExt;

use crate::{
    context::GpuContext,
    error::{GpuError, Result},
};

/// Element type of a tensor. `F16` and `BF16` are kept packed two per `u32` (element `i` in the low
/// half of word `i / 2` when `i` is even) and widened to f32 inside kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DType {
    F32,
    F16,
    BF16,
    U32,
    I32,
}

impl DType {
    /// Bytes used by `n` elements, rounded up to whole `u32` words.
    pub fn storage_bytes(self, n: usize) -> u64 {
        match self {
            DType::F16 | DType::BF16 => n.div_ceil(2) as u64 * 4,
            _ => n as u64 * 4,
        }
    }

    /// The value kernels receive to pick a weight decoding (0 = f32, 1 = f16, 2 = bf16).
    pub fn weight_code(self) -> u32 {
        match self {
            DType::F16 => 1,
            DType::BF16 => 2,
            _ => 0,
        }
    }
}

/// Smallest buffer behind a tensor: a runtime-sized array binding needs room for one element, and the
/// largest element any kernel binds (a projected Gaussian) is 64 bytes.
const MIN_BYTES: u64 = 64;

/// A storage buffer with a shape and element type. Cloning shares the buffer.
#[derive(Clone, Debug)]
pub struct Tensor {
    buffer: wgpu::Buffer,
    shape: Vec<usize>,
    dtype: DType,
    /// For a constant tensor ([`Tensor::into_constant`]), the tensors derived from its contents so
    /// far (see [`Tensor::derived`]); shared by its clones.
    derived: Option<DerivedCache>,
}

/// What is derived from a constant tensor: a tensor or a texture.
#[derive(Clone, Debug)]
enum Derived {
    Tensor(Tensor),
    Texture(std::sync::Arc<crate::PooledTexture>),
}

/// Tensors and textures derived from a constant tensor, by key.
type DerivedCache = std::sync::Arc<std::sync::Mutex<Vec<(String, Derived)>>>;

fn numel(shape: &[usize]) -> usize {
    shape.iter().product()
}

/// Packs f32 values into 16-bit halves, two per word.
fn pack_halves(data: &[f32], dtype: DType) -> Vec<u32> {
    let bits = |v: f32| -> u32 {
        match dtype {
            DType::F16 => half::f16::from_f32(v).to_bits() as u32,
            _ => half::bf16::from_f32(v).to_bits() as u32,
        }
    };
    data.chunks(2)
        .map(|c| bits(c[0]) | c.get(1).map_or(0, |&v| bits(v) << 16))
        .collect()
}

fn unpack_halves(words: &[u32], n: usize, dtype: DType) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let h = ((words[i / 2] >> ((i % 2) * 16)) & 0xffff) as u16;
            match dtype {
                DType::F16 => half::f16::from_bits(h).to_f32(),
                _ => half::bf16::from_bits(h).to_f32(),
            }
        })
        .collect()
}

impl Tensor {
    fn check_size(ctx: &GpuContext, shape: &[usize], dtype: DType, what: &str) -> Result<u64> {
        let bytes = dtype.storage_bytes(numel(shape));
        let limit = ctx.max_binding_bytes();
        if bytes > limit {
            return Err(GpuError::BindingTooLarge {
                what: format!("{what} {shape:?} {dtype:?}"),
                bytes,
                limit,
            });
        }
        Ok(bytes.max(MIN_BYTES))
    }

    const USAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
        .union(wgpu::BufferUsages::COPY_SRC)
        .union(wgpu::BufferUsages::COPY_DST)
        // So a kernel can write dispatch sizes that stay on the GPU (data-dependent counts).
        .union(wgpu::BufferUsages::INDIRECT)
        // So small constant tensors (packed conv weights) can be read as uniform blocks, which CPU
        // drivers load far faster than storage.
        .union(wgpu::BufferUsages::UNIFORM);

    /// A zero-filled tensor.
    pub fn zeros(ctx: &GpuContext, shape: &[usize], dtype: DType) -> Result<Self> {
        let size = Self::check_size(ctx, shape, dtype, "tensor")?;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage: Self::USAGE,
            mapped_at_creation: false,
        });
        Ok(Self {
            buffer,
            shape: shape.to_vec(),
            dtype,
            derived: None,
        })
    }

    fn from_words(ctx: &GpuContext, shape: &[usize], dtype: DType, words: &[u32]) -> Result<Self> {
        Self::check_size(ctx, shape, dtype, "tensor")?;
        // Small tensors are padded so that any array binding gets at least one whole element.
        let mut padded;
        let mut contents: &[u8] = bytemuck::cast_slice(words);
        if contents.len() < MIN_BYTES as usize {
            padded = contents.to_vec();
            padded.resize(MIN_BYTES as usize, 0);
            contents = &padded;
        }
        let buffer = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents,
                usage: Self::USAGE,
            });
        Ok(Self {
            buffer,
            shape: shape.to_vec(),
            dtype,
            derived: None,
        })
    }

    fn check_len(shape: &[usize], got: usize) -> Result<()> {
        let expected = numel(shape);
        if expected != got {
            return Err(GpuError::DataLength {
                shape: shape.to_vec(),
                expected,
                got,
            });
        }
        Ok(())
    }

    /// Uploads f32 data.
    pub fn from_f32(ctx: &GpuContext, shape: &[usize], data: &[f32]) -> Result<Self> {
        Self::from_f32_as(ctx, shape, data, DType::F32)
    }

    /// Uploads f32 data stored as `dtype` (F32, F16 or BF16; rounding to nearest even).
    pub fn from_f32_as(
        ctx: &GpuContext,
        shape: &[usize],
        data: &[f32],
        dtype: DType,
    ) -> Result<Self> {
        Self::check_len(shape, data.len())?;
        match dtype {
            DType::F32 => Self::from_words(ctx, shape, dtype, bytemuck::cast_slice(data)),
            DType::F16 | DType::BF16 => {
                Self::from_words(ctx, shape, dtype, &pack_halves(data, dtype))
            }
            _ => Err(GpuError::DType(format!(
                "cannot store f32 data as {dtype:?}"
            ))),
        }
    }

    /// Uploads raw 16-bit values (already bf16 or f16 bits, as found in a safetensors file).
    pub fn from_half_bits(
        ctx: &GpuContext,
        shape: &[usize],
        bits: &[u16],
        dtype: DType,
    ) -> Result<Self> {
        Self::check_len(shape, bits.len())?;
        if !matches!(dtype, DType::F16 | DType::BF16) {
            return Err(GpuError::DType(format!("half bits given for {dtype:?}")));
        }
        let words: Vec<u32> = bits
            .chunks(2)
            .map(|c| c[0] as u32 | (c.get(1).copied().unwrap_or(0) as u32) << 16)
            .collect();
        Self::from_words(ctx, shape, dtype, &words)
    }

    pub fn from_u32(ctx: &GpuContext, shape: &[usize], data: &[u32]) -> Result<Self> {
        Self::check_len(shape, data.len())?;
        Self::from_words(ctx, shape, DType::U32, data)
    }

    pub fn from_i32(ctx: &GpuContext, shape: &[usize], data: &[i32]) -> Result<Self> {
        Self::check_len(shape, data.len())?;
        Self::from_words(ctx, shape, DType::I32, bytemuck::cast_slice(data))
    }

    pub fn shape(&self) -> &[usize] {
        &self.shape
    }
    pub fn dtype(&self) -> DType {
        self.dtype
    }
    pub fn numel(&self) -> usize {
        numel(&self.shape)
    }
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }
    /// Size of dimension `i`, counting from the end when negative.
    pub fn dim(&self, i: isize) -> usize {
        let idx = if i < 0 {
            self.shape.len() as isize + i
        } else {
            i
        };
        self.shape[idx as usize]
    }

    /// The first `rows` entries along the leading dimension, sharing the buffer (for outputs whose
    /// size is known only after the GPU has counted them).
    pub fn leading(&self, rows: usize) -> Result<Self> {
        let mut shape = self.shape.clone();
        match shape.first_mut() {
            Some(d) if rows <= *d => *d = rows,
            _ => {
                return Err(GpuError::Shape(format!(
                    "cannot take {rows} rows of {:?}",
                    self.shape
                )));
            }
        }
        Ok(Self {
            buffer: self.buffer.clone(),
            shape,
            dtype: self.dtype,
            derived: None,
        })
    }

    /// The same buffer seen with another shape of the same element count.
    pub fn reshape(&self, shape: &[usize]) -> Result<Self> {
        if numel(shape) != self.numel() {
            return Err(GpuError::Shape(format!(
                "cannot reshape {:?} to {shape:?}",
                self.shape
            )));
        }
        // A constant stays constant; what is derived from it depends on the shape, so the view
        // keeps its own cache.
        Ok(Self {
            buffer: self.buffer.clone(),
            shape: shape.to_vec(),
            dtype: self.dtype,
            derived: self.derived.as_ref().map(|_| Default::default()),
        })
    }

    /// This tensor, declared constant: its contents never change after this call (model weights
    /// uploaded once), so what [`Tensor::derived`] makes from them is made once and kept.
    pub fn into_constant(mut self) -> Self {
        self.derived.get_or_insert_with(Default::default);
        self
    }

    /// Whether the tensor was declared constant ([`Tensor::into_constant`]).
    pub fn is_constant(&self) -> bool {
        self.derived.is_some()
    }

    /// A tensor that `make` records from this one's contents (a repacking of weights, say), named
    /// by `key` (which must say everything `make` depends on besides the contents). For a constant
    /// tensor the first call records `make` into a batch of its own and submits it at once, so the
    /// cache holds only finished work and a batch dropped unsubmitted loses nothing; later calls
    /// return that tensor, and queue order puts it ahead of any batch submitted after. For any
    /// other tensor `make` is recorded into `b` on every call.
    pub fn derived(
        &self,
        b: &mut crate::Batch,
        key: &str,
        make: impl FnOnce(&mut crate::Batch) -> Result<Tensor>,
    ) -> Result<Tensor> {
        match self.derived_any(b, key, |b| make(b).map(Derived::Tensor))? {
            Derived::Tensor(t) => Ok(t),
            Derived::Texture(_) => Err(GpuError::Shape(format!(
                "what is derived as '{key}' is a texture, not a tensor"
            ))),
        }
    }

    /// As [`Tensor::derived`], for a texture that `make` writes from this tensor's contents (weights
    /// laid out for texture loads, say). The cache holds the texture, so the pool never hands it out
    /// while the constant lives.
    pub fn derived_texture(
        &self,
        b: &mut crate::Batch,
        key: &str,
        make: impl FnOnce(&mut crate::Batch) -> Result<std::sync::Arc<crate::PooledTexture>>,
    ) -> Result<std::sync::Arc<crate::PooledTexture>> {
        match self.derived_any(b, key, |b| make(b).map(Derived::Texture))? {
            Derived::Texture(t) => Ok(t),
            Derived::Tensor(_) => Err(GpuError::Shape(format!(
                "what is derived as '{key}' is a tensor, not a texture"
            ))),
        }
    }

    fn derived_any(
        &self,
        b: &mut crate::Batch,
        key: &str,
        make: impl FnOnce(&mut crate::Batch) -> Result<Derived>,
    ) -> Result<Derived> {
        let Some(cache) = &self.derived else {
            return make(b);
        };
        // A panic elsewhere cannot leave the list half-changed (one push), so a poisoned lock is
        // still good.
        let found = cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, t)| t.clone());
        if let Some(t) = found {
            return Ok(t);
        }
        let mut own = crate::Batch::new(b.ctx());
        let t = make(&mut own)?;
        own.submit()?;
        cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((key.to_string(), t.clone()));
        Ok(t)
    }

    /// Fails unless the element type is `dtype`.
    pub fn expect_dtype(&self, dtype: DType, what: &str) -> Result<()> {
        if self.dtype != dtype {
            return Err(GpuError::DType(format!(
                "{what} must be {dtype:?}, got {:?}",
                self.dtype
            )));
        }
        Ok(())
    }

    /// Downloads the tensor as f32 (widening halves). One submission and one wait.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn to_f32_vec(&self, ctx: &GpuContext) -> Result<Vec<f32>> {
        let mut out = ctx.read_all(&[self])?;
        Ok(out.remove(0))
    }

    /// Downloads the raw words (u32 / i32 tensors).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn to_u32_vec(&self, ctx: &GpuContext) -> Result<Vec<u32>> {
        let words = ctx.read_words(&[self])?.remove(0);
        Ok(words[..self.numel()].to_vec())
    }

    pub(crate) fn words_to_f32(&self, words: &[u32]) -> Vec<f32> {
        let n = self.numel();
        match self.dtype {
            DType::F32 => bytemuck::cast_slice(&words[..n]).to_vec(),
            DType::F16 | DType::BF16 => unpack_halves(words, n, self.dtype),
            DType::U32 => words[..n].iter().map(|&w| w as f32).collect(),
            DType::I32 => words[..n].iter().map(|&w| w as i32 as f32).collect(),
        }
    }
}

/// Resolves when a buffer's `map_async` callback has run (works in the browser and natively).
struct MapFuture {
    state: std::sync::Arc<std::sync::Mutex<MapState>>,
}

#[derive(Default)]
struct MapState {
    result: Option<std::result::Result<(), wgpu::BufferAsyncError>>,
    waker: Option<std::task::Waker>,
}

impl MapFuture {
    fn new(buffer: &wgpu::Buffer) -> Self {
        let state = std::sync::Arc::new(std::sync::Mutex::new(MapState::default()));
        let s = state.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let mut st = s.lock().unwrap_or_else(|e| e.into_inner());
            st.result = Some(r);
            if let Some(w) = st.waker.take() {
                w.wake();
            }
        });
        Self { state }
    }
}

impl std::future::Future for MapFuture {
    type Output = std::result::Result<(), wgpu::BufferAsyncError>;
    fn poll(
        self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Self::Output> {
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        match st.result.take() {
            Some(r) => std::task::Poll::Ready(r),
            None => {
                st.waker = Some(cx.waker().clone());
                std::task::Poll::Pending
            }
        }
    }
}

impl GpuContext {
    /// Reads several tensors back in one submission: the single wait at the end of a job.
    pub async fn read_words_async(&self, tensors: &[&Tensor]) -> Result<Vec<Vec<u32>>> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        let staging: Vec<wgpu::Buffer> = tensors
            .iter()
            .map(|t| {
                let size = t.buffer.size();
                let buf = self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("staging"),
                    size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                encoder.copy_buffer_to_buffer(&t.buffer, 0, &buf, 0, size);
                buf
            })
            .collect();
        self.queue.submit([encoder.finish()]);
        let maps: Vec<MapFuture> = staging.iter().map(MapFuture::new).collect();
        // Natively the callbacks run inside poll; in the browser the event loop runs them.
        #[cfg(not(target_arch = "wasm32"))]
        self.wait_idle()?;
        for m in maps {
            if let Err(e) = m.await {
                // A failed map usually follows an error reported earlier: name that one.
                self.check_device()?;
                return Err(GpuError::Readback(e.to_string()));
            }
        }
        self.check_device()?;
        staging
            .iter()
            .map(|buf| {
                let view = buf
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| GpuError::Readback(e.to_string()))?;
                let words: Vec<u32> = bytemuck::cast_slice(&view).to_vec();
                drop(view);
                buf.unmap();
                Ok(words)
            })
            .collect()
    }

    /// Reads several tensors back as f32 (halves widened) in one submission.
    pub async fn read_all_async(&self, tensors: &[&Tensor]) -> Result<Vec<Vec<f32>>> {
        let words = self.read_words_async(tensors).await?;
        Ok(tensors
            .iter()
            .zip(words)
            .map(|(t, w)| t.words_to_f32(&w))
            .collect())
    }

    /// Blocking [`GpuContext::read_words_async`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn read_words(&self, tensors: &[&Tensor]) -> Result<Vec<Vec<u32>>> {
        pollster::block_on(self.read_words_async(tensors))
    }

    /// Blocking [`GpuContext::read_all_async`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn read_all(&self, tensors: &[&Tensor]) -> Result<Vec<Vec<f32>>> {
        pollster::block_on(self.read_all_async(tensors))
    }
}

impl Tensor {
    /// Wraps an existing buffer (no size check: the caller made it).
    pub fn from_raw_buffer(buffer: wgpu::Buffer, shape: &[usize], dtype: DType) -> Self {
        Self {
            buffer,
            shape: shape.to_vec(),
            dtype,
            derived: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_round_trip() {
        let data = [1.0f32, -2.5, 0.1, 65504.0, 3.0];
        for dtype in [DType::F16, DType::BF16] {
            let packed = pack_halves(&data, dtype);
            assert_eq!(packed.len(), 3);
            let back = unpack_halves(&packed, data.len(), dtype);
            for (a, b) in data.iter().zip(&back) {
                assert!((a - b).abs() <= a.abs() * 0.01, "{dtype:?}: {a} vs {b}");
            }
        }
        // bf16 is the upper half of an f32.
        assert_eq!(pack_halves(&[1.0], DType::BF16)[0], 1.0f32.to_bits() >> 16);
    }
}

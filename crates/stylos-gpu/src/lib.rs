//! The GPU runtime of Stylos-rs: one `wgpu` device, tensors in storage buffers, a registry of the
//! WGSL kernels under `shaders/` (compiled once, cached), batched dispatch, readback and profiling.

mod batch;
mod context;
mod error;
mod grid;
mod kernels;
mod profile;
mod tensor;
mod texture_pool;

pub use batch::{Batch, Binding};
pub use context::{Capabilities, GpuContext, GpuOptions};
pub use error::{GpuError, Result};
pub use grid::Grid;
pub use kernels::{Kernel, resolved_source, shader_files, shader_source};
pub use profile::KernelTiming;
pub use tensor::{DType, Tensor};
pub use texture_pool::PooledTexture;
pub use wgpu;

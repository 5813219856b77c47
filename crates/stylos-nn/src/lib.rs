//! Neural-network ops of Stylos-rs: WGSL kernels run through `stylos-gpu`, each with a plain-Rust CPU
//! reference (the `cpu` module of each op) that the randomized tests compare against.
//!
//! Ops record dispatches into a [`Batch`](stylos_gpu::Batch) and return freshly allocated output
//! tensors; nothing is read back until the caller asks.

pub mod activation;
pub mod attention;
pub mod channels;
pub mod conv2d;
pub mod conv_transpose;
pub mod elementwise;
pub mod feature_map;
pub mod instance_norm;
pub mod layernorm;
pub mod linear;
mod params;
pub mod resize;
pub mod rope;
pub mod softmax;
#[cfg(not(target_arch = "wasm32"))]
#[doc(hidden)]
pub mod testing;
pub mod weights;

pub use activation::Activation;
pub use stylos_gpu::{Batch, DType, GpuContext, GpuError, Result, Tensor};

//! Stylos-rs: multi-view 3D stylization with single-forward Gaussian splatting, computed in WGSL
//! through `wgpu` on any GPU (and on CPU-only machines through Mesa's lavapipe).
//!
//! This facade re-exports the workspace crates:
//! - [`fs`]: safe file output (atomic files, output folders that replace only their own kind, cleanup
//!   on Ctrl-C);
//! - [`gpu`]: device acquisition, tensors, the WGSL kernel registry, batched dispatch, profiling;
//! - [`nn`]: the neural-network ops (GEMM, attention, norms, convolutions, resizes, ...), each with a
//!   plain-Rust CPU reference;
//! - [`splat`]: Gaussian scenes, PLY, voxel fusion and the tile rasterizer;
//! - [`model`]: the networks (the embedded default style networks);
//! - [`scene`]: content sources (glTF and splat scenes, RGB-D folders, photo folders) as content
//!   views;
//!
//! and adds [`pipeline`]: the default stylizer, content views + a style → a stylized Gaussian scene,
//! and [`export`]: orbit cameras, GIF and PNG encoding shared by the CLI and the viewer.

pub mod export;
pub mod pipeline;
pub mod size;

pub use stylos_fs as fs;
pub use stylos_gpu as gpu;
pub use stylos_model as model;
pub use stylos_nn as nn;
pub use stylos_scene as scene;
pub use stylos_splat as splat;

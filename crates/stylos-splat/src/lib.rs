//! Gaussian scenes for Stylos-rs: the scene type (structure-of-arrays on the GPU), standard 3DGS PLY
//! read/write, cameras, voxel fusion on the GPU and the tile rasterizer.
pub mod fusion;
pub mod sort;

pub mod bounds;
pub mod camera;
pub mod ply;
pub mod raster;
pub mod scene;
pub mod vec3;

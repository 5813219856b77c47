//! Content sources of Stylos-rs: everything the stylizer can start from becomes a list of
//! [`ContentView`]s, an RGB image per view with, where the source knows them, a depth map and the
//! camera (OpenCV convention, see `stylos_splat::camera`).
//!
//! * [`splat_views`]: views of a 3D Gaussian scene rendered by the tile rasterizer;
//! * [`rgbd`]: a folder of RGB images, EXR depth maps and a `cameras.json` (read and written);
//! * [`photos`]: a folder of unposed photos, with the Stylos network's preprocessing;
//! * [`placement`]: cameras around a scene's bounds (a ring or a sphere), and [`cameras`]: camera
//!   lists as JSON.
pub mod cameras;
pub mod default_assets;
mod error;
pub mod gltf_scene;
pub mod mesh_views;
pub mod photos;
pub mod placement;
pub mod rgbd;
pub mod sources;
pub mod splat_views;
mod view;

pub use error::SceneError;
pub use view::{ContentView, Rgb8};

pub type Result<T, E = SceneError> = std::result::Result<T, E>;

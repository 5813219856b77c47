//! Content views of any source by its path: a glTF scene (its own cameras when it has enough, else a
//! ring around it), a 3DGS `.ply` (a ring around it) or an RGB-D folder. Shared by the `render`
//! command, the viewer and the `content_views` example. Reading by path is native only.
// In the browser only the byte-based parts are used.
#![cfg_attr(target_arch = "wasm32", allow(unused_imports))]
use std::path::Path;

use stylos_gpu::GpuContext;
use stylos_splat::bounds::SceneBounds;
use stylos_splat::camera::{Camera, OPENCV_UP};
use stylos_splat::scene::GpuGaussians;
use stylos_splat::vec3::Vec3;

use crate::gltf_scene::{self, MeshScene};
use crate::mesh_views::{MeshRenderer, MeshViewOptions};
use crate::placement::{ViewSpec, ring};
use crate::splat_views::{self, SplatViewOptions};
use crate::{ContentView, Result, SceneError, rgbd};

/// glTF's up direction.
pub const GLTF_UP: Vec3 = [0.0, 1.0, 0.0];
/// Vertical field of view of placed cameras.
const FOV_Y_DEGREES: f32 = 45.0;

fn spec(width: u32, height: u32, up: Vec3) -> ViewSpec {
    ViewSpec {
        width,
        height,
        fov_y: FOV_Y_DEGREES.to_radians(),
        up,
    }
}

/// Where placed cameras look from: a ring around the scene's bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ring {
    pub views: usize,
    /// Height of the ring above the bounds' centre, as an angle (radians).
    pub elevation: f32,
}

/// The cameras of `n` views of a glTF scene: its first `n` cameras when it has at least `n`, else
/// `ring` (25° above its bounds' centre when none is given).
pub fn mesh_cameras(
    scene: &MeshScene,
    n: usize,
    (w, h): (u32, u32),
    ring_elevation: Option<f32>,
) -> Result<Vec<Camera>> {
    if ring_elevation.is_none() && scene.cameras.len() >= n {
        return scene.cameras[..n]
            .iter()
            .map(|c| c.to_camera(w, h))
            .collect::<Result<_>>();
    }
    let pts: Vec<[f32; 3]> = scene.positions().collect();
    let b = SceneBounds::of_points(&pts, 0.0)
        .ok_or_else(|| SceneError::Input("the scene has no finite points".into()))?;
    let elevation = ring_elevation.unwrap_or(25f32.to_radians());
    ring(&b, n, &spec(w, h, GLTF_UP), elevation)
}

/// The cameras of `n` views in a ring `elevation` (20° by default) above a splat scene's bounds.
pub fn splat_cameras(
    scene: &stylos_splat::scene::GaussianScene,
    n: usize,
    (w, h): (u32, u32),
    elevation: Option<f32>,
) -> Result<Vec<Camera>> {
    let b = SceneBounds::of_scene(scene)
        .ok_or_else(|| SceneError::Input("the scene has no finite points".into()))?;
    let e = elevation.unwrap_or(20f32.to_radians());
    ring(&b, n, &spec(w, h, OPENCV_UP), e)
}

/// `n` views of a glTF scene (see [`mesh_cameras`]); blocking, native only.
#[cfg(not(target_arch = "wasm32"))]
pub fn mesh_views(
    ctx: &GpuContext,
    scene: &MeshScene,
    n: usize,
    size: (u32, u32),
) -> Result<Vec<ContentView>> {
    pollster::block_on(mesh_views_async(
        ctx,
        scene,
        &mesh_cameras(scene, n, size, None)?,
    ))
}

/// The views of a glTF scene from `cameras`, awaiting each readback (works in the browser).
pub async fn mesh_views_async(
    ctx: &GpuContext,
    scene: &MeshScene,
    cameras: &[Camera],
) -> Result<Vec<ContentView>> {
    let r = MeshRenderer::new(ctx, scene)?;
    let mut views = Vec::with_capacity(cameras.len());
    for c in cameras {
        views.push(r.render_async(ctx, c, &MeshViewOptions::default()).await?);
    }
    Ok(views)
}

/// The content views of `path` (`n` views of `w × h` for scenes) and the up direction of its world.
#[cfg(not(target_arch = "wasm32"))]
pub fn content_views(
    ctx: &GpuContext,
    path: &Path,
    n: usize,
    (w, h): (u32, u32),
) -> Result<(Vec<ContentView>, Vec3)> {
    if !path.exists() {
        return Err(SceneError::format(path, "no such file or folder"));
    }
    if path.is_dir() {
        return Ok((rgbd::read(path)?, OPENCV_UP));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "gltf" | "glb" => Ok((
            mesh_views(ctx, &gltf_scene::load(path)?, n, (w, h))?,
            GLTF_UP,
        )),
        "ply" => {
            let scene = stylos_splat::ply::read_ply(path)?;
            let cams = splat_cameras(&scene, n, (w, h), None)
                .map_err(|e| SceneError::format(path, e.to_string()))?;
            let gpu = GpuGaussians::upload(ctx, &scene)?;
            Ok((
                splat_views::render(ctx, &gpu, &cams, &SplatViewOptions::default())?,
                OPENCV_UP,
            ))
        }
        _ => Err(SceneError::format(
            path,
            "unknown content type (use .gltf, .glb, .ply or an RGB-D folder)",
        )),
    }
}

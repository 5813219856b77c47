//! Content views of any source by its path: a glTF scene (its own cameras when it has enough, else a
//! ring around it), a 3DGS `.ply` (a ring around it) or an RGB-D folder. Shared by the `render`
//! command and the `content_views` example. Native only (the renderers read back blocking).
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

/// `n` views of a glTF scene: its first `n` cameras when it has at least `n`, else a ring 25° above
/// its bounds' centre.
pub fn mesh_views(
    ctx: &GpuContext,
    scene: &MeshScene,
    n: usize,
    (w, h): (u32, u32),
) -> Result<Vec<ContentView>> {
    let cameras: Vec<Camera> = if scene.cameras.len() >= n {
        scene.cameras[..n]
            .iter()
            .map(|c| c.to_camera(w, h))
            .collect::<Result<_>>()?
    } else {
        let pts: Vec<[f32; 3]> = scene.positions().collect();
        let b = SceneBounds::of_points(&pts, 0.0)
            .ok_or_else(|| SceneError::Input("the scene has no finite points".into()))?;
        ring(&b, n, &spec(w, h, GLTF_UP), 25f32.to_radians())?
    };
    let r = MeshRenderer::new(ctx, scene)?;
    cameras
        .iter()
        .map(|c| r.render(ctx, c, &MeshViewOptions::default()))
        .collect()
}

/// The content views of `path` (`n` views of `w × h` for scenes) and the up direction of its world.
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
            let b = SceneBounds::of_scene(&scene)
                .ok_or_else(|| SceneError::format(path, "the scene has no finite points"))?;
            let cams = ring(&b, n, &spec(w, h, OPENCV_UP), 20f32.to_radians())?;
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

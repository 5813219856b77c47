//! Content sources the viewer opens and the content views it makes of them: the embedded default
//! scene, a glTF/GLB scene or a 3DGS PLY (views on a ring whose size and height the user sets), or
//! an RGB-D folder (its own views; native only).
use std::path::{Path, PathBuf};

use stylos::gpu::GpuContext;
use stylos::scene::gltf_scene::load_bytes;
use stylos::scene::sources::{GLTF_UP, mesh_cameras, mesh_views_async, splat_cameras};
use stylos::scene::splat_views::{SplatViewOptions, render_async};
use stylos::scene::{ContentView, SceneError};
use stylos::splat::camera::OPENCV_UP;
use stylos::splat::ply::{ReadOptions, read_ply_bytes};
use stylos::splat::scene::GpuGaussians;
use stylos::splat::vec3::Vec3;

/// The default scene, embedded so that the viewer works anywhere (the browser included).
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../../assets/scenes/still_life.glb");

/// What to open.
#[derive(Clone, Debug)]
pub enum Source {
    /// The embedded still life.
    Default,
    /// A file's bytes (from a drop or the browser's file picker): `.glb`, `.gltf` (self-contained)
    /// or `.ply`.
    Bytes { name: String, bytes: Vec<u8> },
    /// A file or an RGB-D folder on disk (native only).
    Path(PathBuf),
    /// A folder of unposed photos, for the Stylos network (native only).
    Photos(PathBuf),
}

impl Source {
    /// A short name for the UI.
    /// Unposed photos, which only the Stylos network can stylize.
    pub fn is_photos(&self) -> bool {
        matches!(self, Source::Photos(_))
    }

    pub fn name(&self) -> String {
        match self {
            Source::Default => "Default scene (still life)".into(),
            Source::Bytes { name, .. } => name.clone(),
            Source::Path(p) | Source::Photos(p) => p
                .file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
        }
    }
}

/// How many views to make of a scene source, where from, and how large.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSettings {
    pub views: usize,
    /// Height of the camera ring above the scene's centre, degrees.
    pub elevation_deg: f32,
    /// Side of the square views, pixels (a multiple of 4).
    pub size: u32,
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            views: 8,
            elevation_deg: 25.0,
            size: 256,
        }
    }
}

impl ViewSettings {
    /// The defaults: 8 views of 256² natively; in the browser 4 views of 192², since WebGPU there
    /// may run on a software rasterizer.
    pub fn for_this_platform() -> Self {
        if cfg!(target_arch = "wasm32") {
            Self {
                views: 4,
                size: 192,
                ..Self::default()
            }
        } else {
            Self::default()
        }
    }

    /// The settings made valid: 1..=64 views, a size that is a multiple of 4 in 32..=1024, an
    /// elevation within ±85°.
    pub fn clamped(self) -> Self {
        Self {
            views: self.views.clamp(1, 64),
            elevation_deg: self.elevation_deg.clamp(-85.0, 85.0),
            size: (self.size.clamp(32, 1024) / 4) * 4,
        }
    }
}

/// Content views and the up direction of their world.
pub struct Content {
    pub name: String,
    pub views: Vec<ContentView>,
    pub up: Vec3,
}

/// The lower-case extension of a file name.
fn extension(name: &str) -> String {
    Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Opens `source` and renders its content views.
pub async fn load(
    ctx: &GpuContext,
    source: &Source,
    settings: ViewSettings,
) -> Result<Content, SceneError> {
    let s = settings.clamped();
    let name = source.name();
    let (views, up) = match source {
        Source::Default => {
            let scene = load_bytes(Path::new("still_life.glb"), DEFAULT_SCENE, Path::new("."))?;
            mesh(ctx, &scene, s).await?
        }
        Source::Bytes { name, bytes } => from_bytes(ctx, name, bytes, Path::new("."), s).await?,
        Source::Path(path) => from_path(ctx, path, s).await?,
        Source::Photos(path) => (photo_folder(path, s)?, OPENCV_UP),
    };
    if views.is_empty() {
        return Err(SceneError::Input(format!("{name}: no content views")));
    }
    Ok(Content { name, views, up })
}

async fn mesh(
    ctx: &GpuContext,
    scene: &stylos::scene::gltf_scene::MeshScene,
    s: ViewSettings,
) -> Result<(Vec<ContentView>, Vec3), SceneError> {
    let cams = mesh_cameras(
        scene,
        s.views,
        (s.size, s.size),
        Some(s.elevation_deg.to_radians()),
    )?;
    Ok((mesh_views_async(ctx, scene, &cams).await?, GLTF_UP))
}

async fn from_bytes(
    ctx: &GpuContext,
    name: &str,
    bytes: &[u8],
    folder: &Path,
    s: ViewSettings,
) -> Result<(Vec<ContentView>, Vec3), SceneError> {
    match extension(name).as_str() {
        "glb" | "gltf" => {
            let scene = load_bytes(Path::new(name), bytes, folder)?;
            mesh(ctx, &scene, s).await
        }
        "ply" => {
            let scene = read_ply_bytes(bytes, name, &ReadOptions::default())?;
            let cams = splat_cameras(
                &scene,
                s.views,
                (s.size, s.size),
                Some(s.elevation_deg.to_radians()),
            )
            .map_err(|e| SceneError::Input(format!("{name}: {e}")))?;
            let gpu = GpuGaussians::upload(ctx, &scene)?;
            let views = render_async(ctx, &gpu, &cams, &SplatViewOptions::default()).await?;
            Ok((views, OPENCV_UP))
        }
        _ => Err(SceneError::Input(format!(
            "{name}: unknown content type (open a .glb, .gltf or .ply file, or an RGB-D folder)"
        ))),
    }
}

#[cfg(not(target_arch = "wasm32"))]
async fn from_path(
    ctx: &GpuContext,
    path: &Path,
    s: ViewSettings,
) -> Result<(Vec<ContentView>, Vec3), SceneError> {
    if path.is_dir() {
        return Ok((stylos::scene::rgbd::read(path)?, OPENCV_UP));
    }
    let bytes =
        std::fs::read(path).map_err(|e| SceneError::Input(format!("{}: {e}", path.display())))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    from_bytes(ctx, &path.display().to_string(), &bytes, folder, s).await
}

#[cfg(not(target_arch = "wasm32"))]
fn photo_folder(path: &Path, s: ViewSettings) -> Result<Vec<ContentView>, SceneError> {
    let mut views = stylos::scene::photos::read_folder(path, crate::network::photo_fit(s.size))?;
    views.truncate(s.views);
    Ok(views)
}

#[cfg(target_arch = "wasm32")]
fn photo_folder(path: &Path, _s: ViewSettings) -> Result<Vec<ContentView>, SceneError> {
    Err(SceneError::Input(format!(
        "{}: photo folders need the desktop viewer (the Stylos network runs natively)",
        path.display()
    )))
}

#[cfg(target_arch = "wasm32")]
async fn from_path(
    _ctx: &GpuContext,
    path: &Path,
    _s: ViewSettings,
) -> Result<(Vec<ContentView>, Vec3), SceneError> {
    Err(SceneError::Input(format!(
        "{}: the browser opens files through the file picker",
        path.display()
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_clamped_to_what_the_networks_take() {
        let s = ViewSettings {
            views: 0,
            elevation_deg: 120.0,
            size: 1001,
        }
        .clamped();
        assert_eq!((s.views, s.elevation_deg, s.size), (1, 85.0, 1000));
        assert_eq!(ViewSettings { size: 7, ..s }.clamped().size, 32);
    }

    #[test]
    fn unknown_files_are_refused_by_name() {
        assert_eq!(extension("a/B.GLB"), "glb");
        assert_eq!(
            Source::Path(PathBuf::from("/x/scene.ply")).name(),
            "scene.ply"
        );
    }
}

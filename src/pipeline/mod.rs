//! The default stylizer: content views with depth and cameras → each view stylized by the embedded
//! default network (one style for all views, normalised per image, per scene or per voxel) → one
//! Gaussian per valid pixel → voxel fusion on the GPU → a stylized Gaussian scene.
//!
//! Choices (also in the README):
//! * Each valid pixel (depth > 0) becomes a flat disc at its unprojected position, oriented by the
//!   normal of the depth map (central differences of unprojected neighbours, facing the camera),
//!   with a radius that follows the pixel's footprint `depth / f` and a thickness of 5% of it.
//! * Colour is the stylized pixel as the SH DC term (degree 0); opacity 0.95.
//! * Confidence `ln(cos θ / depth)`: fusion's softmax weights then prefer views that see the surface
//!   head-on (θ between the normal and the viewing ray) and from close by.
//! * Fusion averages position, colour, normal and footprint per voxel; the fused disc's standard
//!   deviation is 0.55 × max(voxel size, mean footprint), so neighbouring voxels overlap.
//! * The voxel size defaults to twice the median pixel footprint over all views.
// Errors carry the file, tensor or view a user needs to act on; they are rare, so their size is fine.
#![allow(clippy::result_large_err)]

// The network, the metrics and the losses read back blocking: native only.
#[cfg(not(target_arch = "wasm32"))]
pub mod consistency;
mod gaussians;
#[cfg(not(target_arch = "wasm32"))]
pub mod network;
mod prepared;
#[cfg(not(target_arch = "wasm32"))]
pub mod style_loss;

use stylos_gpu::{GpuContext, GpuError};
use stylos_model::default_style::{
    MultiStyle26, NormMode, StyleEmbedding, StyleError, StyleMix, StyleTransformer,
};
use stylos_scene::{ContentView, Rgb8, SceneError};
use stylos_splat::fusion::FusionError;
use stylos_splat::scene::{GaussianScene, SceneError as SplatSceneError};
use thiserror::Error;

pub use gaussians::{PixelGaussians, pixel_gaussians};
pub use prepared::PreparedScene;
#[cfg(not(target_arch = "wasm32"))]
use prepared::median;

/// A problem in the stylizer pipeline.
#[derive(Debug, Error)]
pub enum PipelineError {
    #[error(transparent)]
    Style(#[from] StyleError),
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Fusion(#[from] FusionError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Splat(#[from] SplatSceneError),
    #[error("{0}")]
    Input(String),
}

pub type Result<T, E = PipelineError> = std::result::Result<T, E>;

/// Where the style comes from.
pub enum Style<'a> {
    /// An arbitrary style's embedding, applied by the style transformer.
    Embedding(&'a StyleTransformer, StyleEmbedding),
    /// A mix of the 26 built-in styles.
    Builtin(&'a MultiStyle26, StyleMix),
}

/// How views are normalised during stylization (see [`NormMode`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Norm {
    Image,
    Scene,
    #[default]
    Voxel,
}

impl std::str::FromStr for Norm {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "image" => Ok(Norm::Image),
            "scene" => Ok(Norm::Scene),
            "voxel" => Ok(Norm::Voxel),
            other => Err(format!(
                "normalisation `{other}` (use image, scene or voxel)"
            )),
        }
    }
}

/// The stylized views and the fused scene.
pub struct Stylized {
    pub views: Vec<Rgb8>,
    pub scene: GaussianScene,
    pub voxel_size: f32,
    /// Gaussians before fusion (one per valid pixel).
    pub points: usize,
}

/// Stylizes `views` (all the same size, sides multiples of 4, each with depth and a camera) and
/// fuses them into Gaussians. `voxel_size` overrides the default (twice the median footprint).
#[cfg(not(target_arch = "wasm32"))]
pub fn stylize(
    ctx: &GpuContext,
    views: &[ContentView],
    style: &Style,
    norm: Norm,
    voxel_size: Option<f32>,
) -> Result<Stylized> {
    PreparedScene::new(ctx, views.to_vec(), voxel_size)?.stylize(ctx, style, norm)
}

/// Every view stylized in one batch with instance-norm statistics from `mode` (views of one size,
/// any size: padded to a multiple of 4 and cropped back).
#[cfg(not(target_arch = "wasm32"))]
pub fn stylize_views(
    ctx: &GpuContext,
    views: &[ContentView],
    style: &Style,
    mode: &NormMode,
) -> Result<Vec<Rgb8>> {
    pollster::block_on(stylize_views_async(ctx, views, style, mode))
}

/// [`stylize_views`], awaiting the readback (works in the browser).
pub async fn stylize_views_async(
    ctx: &GpuContext,
    views: &[ContentView],
    style: &Style<'_>,
    mode: &NormMode<'_>,
) -> Result<Vec<Rgb8>> {
    let first = views
        .first()
        .ok_or_else(|| PipelineError::Input("no content views".into()))?;
    let (w, h) = (first.width(), first.height());
    let n = views.len();
    let planar: Vec<f32> = views.iter().flat_map(|v| v.rgb.planar()).collect();
    let hw = (h as usize, w as usize);
    let all = usize::MAX;
    let out = match style {
        Style::Embedding(t, e) => {
            t.stylize_planar_in_chunks_async(ctx, &planar, n, hw, &[e], mode, all)
                .await?
        }
        Style::Builtin(m, mix) => {
            m.stylize_planar_in_chunks_async(ctx, &planar, n, hw, &[mix], mode, all)
                .await?
        }
    };
    let plane = (w * h) as usize;
    (0..n)
        .map(|i| {
            let v = &out[i * 3 * plane..(i + 1) * 3 * plane];
            Ok(Rgb8::from_planar_unit(w, h, v)?)
        })
        .collect()
}

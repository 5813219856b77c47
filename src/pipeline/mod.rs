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

pub mod consistency;
mod gaussians;
pub mod network;
pub mod style_loss;

use stylos_gpu::{GpuContext, GpuError, Tensor};
use stylos_model::default_style::{
    MultiStyle26, NormMode, StyleEmbedding, StyleError, StyleMix, StyleTransformer, VoxelWeights,
};
use stylos_scene::{ContentView, Rgb8, SceneError};
use stylos_splat::fusion::{FusionError, fuse};
use stylos_splat::scene::{GaussianScene, SceneError as SplatSceneError};
use thiserror::Error;

pub use gaussians::{PixelGaussians, pixel_gaussians};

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
pub fn stylize(
    ctx: &GpuContext,
    views: &[ContentView],
    style: &Style,
    norm: Norm,
    voxel_size: Option<f32>,
) -> Result<Stylized> {
    let first = views
        .first()
        .ok_or_else(|| PipelineError::Input("no content views".into()))?;
    let (w, h) = (first.width(), first.height());
    for (i, v) in views.iter().enumerate() {
        if (v.width(), v.height()) != (w, h) {
            return Err(PipelineError::Input(format!(
                "view {i} is {}×{}, view 0 {w}×{h}: all views must have one size",
                v.width(),
                v.height()
            )));
        }
        if v.depth.is_none() || v.camera.is_none() {
            return Err(PipelineError::Input(format!(
                "view {i} has no depth or no camera (the default stylizer needs both)"
            )));
        }
    }
    if !w.is_multiple_of(4) || !h.is_multiple_of(4) {
        return Err(PipelineError::Input(format!(
            "views of {w}×{h}: both sides must be multiples of 4"
        )));
    }
    let pixels: Vec<PixelGaussians> = views.iter().map(pixel_gaussians).collect();
    let voxel = match voxel_size {
        Some(v) if v.is_finite() && v > 0.0 => v,
        Some(v) => {
            return Err(PipelineError::Input(format!(
                "voxel size {v} must be positive"
            )));
        }
        None => {
            2.0 * median(pixels.iter().flat_map(|p| p.footprint.iter().copied()))
                .ok_or_else(|| PipelineError::Input("no view sees any surface".into()))?
        }
    };
    let n = views.len();
    let ids = voxel_ids(views, voxel);
    let weights = match norm {
        Norm::Voxel => Some(VoxelWeights::from_ids(
            ctx, &ids, n, h as usize, w as usize,
        )?),
        _ => None,
    };
    let mode = match (norm, &weights) {
        (Norm::Image, _) => NormMode::Image,
        (Norm::Scene, _) => NormMode::Scene,
        (Norm::Voxel, Some(wt)) => NormMode::Voxel(wt),
        (Norm::Voxel, None) => NormMode::Scene,
    };
    let stylized = stylize_views(ctx, views, style, &mode)?;
    let scene = fuse_views(ctx, &pixels, &stylized, voxel)?;
    Ok(Stylized {
        views: stylized,
        points: pixels.iter().map(|p| p.index.len()).sum(),
        scene,
        voxel_size: voxel,
    })
}

/// Every view stylized in one batch with instance-norm statistics from `mode` (views of one size,
/// any size: padded to a multiple of 4 and cropped back).
pub fn stylize_views(
    ctx: &GpuContext,
    views: &[ContentView],
    style: &Style,
    mode: &NormMode,
) -> Result<Vec<Rgb8>> {
    let first = views
        .first()
        .ok_or_else(|| PipelineError::Input("no content views".into()))?;
    let (w, h) = (first.width(), first.height());
    let n = views.len();
    let planar: Vec<f32> = views.iter().flat_map(|v| v.rgb.planar()).collect();
    let hw = (h as usize, w as usize);
    let out = match style {
        Style::Embedding(t, e) => t.stylize_planar(ctx, &planar, n, hw, &[e], mode)?,
        Style::Builtin(m, mix) => m.stylize_planar(ctx, &planar, n, hw, &[mix], mode)?,
    };
    let plane = (w * h) as usize;
    (0..n)
        .map(|i| {
            let v = &out[i * 3 * plane..(i + 1) * 3 * plane];
            Ok(Rgb8::from_unit(
                w,
                h,
                (0..plane).flat_map(|p| [v[p], v[plane + p], v[2 * plane + p]]),
            )?)
        })
        .collect()
}

/// One id per pixel of every view: the voxel of its unprojected point, `u32::MAX` without depth.
fn voxel_ids(views: &[ContentView], voxel: f32) -> Vec<u32> {
    let mut keys = std::collections::HashMap::new();
    let mut ids = Vec::new();
    for v in views {
        for p in v.points() {
            ids.push(match p {
                Some(p) => {
                    let k = p.map(|c| (c / voxel).round() as i64);
                    let next = keys.len() as u32;
                    *keys.entry(k).or_insert(next)
                }
                None => u32::MAX,
            });
        }
    }
    ids
}

fn median(values: impl Iterator<Item = f32>) -> Option<f32> {
    let mut v: Vec<f32> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, f32::total_cmp);
    Some(v[mid])
}

/// Fuses the per-pixel Gaussians of all views on the GPU and builds the scene.
fn fuse_views(
    ctx: &GpuContext,
    pixels: &[PixelGaussians],
    colours: &[Rgb8],
    voxel: f32,
) -> Result<GaussianScene> {
    let (mut pos, mut conf, mut feat) = (Vec::new(), Vec::new(), Vec::new());
    for (p, rgb) in pixels.iter().zip(colours) {
        for (k, &i) in p.index.iter().enumerate() {
            pos.extend(p.position[k]);
            conf.push(p.confidence[k]);
            let c = &rgb.data[3 * i as usize..3 * i as usize + 3];
            feat.extend([
                c[0] as f32 / 255.0,
                c[1] as f32 / 255.0,
                c[2] as f32 / 255.0,
            ]);
            feat.extend(p.normal[k]);
            feat.push(p.footprint[k]);
        }
    }
    let n = conf.len();
    if n == 0 {
        return Err(PipelineError::Input("no view sees any surface".into()));
    }
    let tp = Tensor::from_f32(ctx, &[n, 3], &pos)?;
    let tc = Tensor::from_f32(ctx, &[n], &conf)?;
    let tf = Tensor::from_f32(ctx, &[n, 7], &feat)?;
    let fused = fuse(ctx, &tp, &tc, &[&tf], voxel)?;
    let got = ctx.read_all(&[&fused.means, &fused.features[0]])?;
    let (means, f) = (&got[0], &got[1]);
    let v = fused.voxels;
    let c0 = 0.282_094_8f32;
    let mut scene = GaussianScene::default();
    for i in 0..v {
        let fi = &f[7 * i..7 * i + 7];
        let Some(nrm) = normalize([fi[3], fi[4], fi[5]]) else {
            continue;
        };
        let sigma = 0.55 * voxel.max(fi[6]);
        scene
            .means
            .push([means[3 * i], means[3 * i + 1], means[3 * i + 2]]);
        scene.scales.push([sigma, sigma, 0.05 * sigma]);
        scene.rotations.push(disc_rotation(nrm));
        scene.opacities.push(0.95);
        scene.sh.push([0, 1, 2].map(|c| (fi[c] - 0.5) / c0));
    }
    scene.validate()?;
    Ok(scene)
}

/// The unit normal of a fused voxel; `None` when the averaged normals nearly cancel.
fn normalize(v: [f32; 3]) -> Option<[f32; 3]> {
    (stylos_splat::vec3::length(v) > 1e-6)
        .then(|| stylos_splat::vec3::normalize(v))
        .flatten()
}

/// The w, x, y, z quaternion that turns the local z axis into `n`.
fn disc_rotation(n: [f32; 3]) -> [f32; 4] {
    // Shortest arc from (0, 0, 1) to n; antiparallel: a half turn about x.
    let d = n[2];
    if d < -0.999_999 {
        return [0.0, 1.0, 0.0, 0.0];
    }
    let (x, y, z, w) = (-n[1], n[0], 0.0, 1.0 + d);
    let l = (x * x + y * y + z * z + w * w).sqrt();
    [w / l, x / l, y / l, z / l]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_rotation_maps_z_to_the_normal() {
        for n in [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.6, 0.0, 0.8],
        ] {
            let [w, x, y, z] = disc_rotation(n);
            // Third column of the rotation matrix.
            let col = [
                2.0 * (x * z + w * y),
                2.0 * (y * z - w * x),
                1.0 - 2.0 * (x * x + y * y),
            ];
            for k in 0..3 {
                assert!((col[k] - n[k]).abs() < 1e-5, "{n:?} → {col:?}");
            }
        }
    }
}

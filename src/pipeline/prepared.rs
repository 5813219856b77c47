//! The stylizer's cache for one set of content views: the per-pixel Gaussians, the voxel
//! assignment and the fused geometry are computed once; each new style (a blend, a strength, another
//! normalisation) reruns only the style network and the colour fusion.
use stylos_gpu::{GpuContext, Tensor};
use stylos_model::default_style::{NormMode, VoxelWeights};
use stylos_scene::ContentView;
use stylos_splat::fusion::{FeaturePlan, fuse_async};
use stylos_splat::scene::GaussianScene;

use super::gaussians::{PixelGaussians, pixel_gaussians};
use super::{Norm, PipelineError, Result, Style, Stylized, stylize_views_async};

/// Opacity of every fused disc.
const OPACITY: f32 = 0.95;
/// The SH DC basis constant: colour = 0.5 + C0 · dc.
const SH_C0: f32 = 0.282_094_8;

/// Content views ready for stylization (see the module documentation).
pub struct PreparedScene {
    views: Vec<ContentView>,
    pixels: Vec<PixelGaussians>,
    voxel_size: f32,
    plan: FeaturePlan,
    voxel_weights: VoxelWeights,
    /// The fused voxels that become Gaussians (those whose averaged normal did not cancel).
    kept: Vec<u32>,
    /// The scene's geometry; its colours are filled by [`PreparedScene::stylize`].
    geometry: GaussianScene,
}

impl PreparedScene {
    /// Checks the views, makes their Gaussians and fuses the geometry (blocking, native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(ctx: &GpuContext, views: Vec<ContentView>, voxel_size: Option<f32>) -> Result<Self> {
        pollster::block_on(Self::new_async(ctx, views, voxel_size))
    }

    /// [`new`](Self::new), awaiting the readbacks (works in the browser).
    pub async fn new_async(
        ctx: &GpuContext,
        views: Vec<ContentView>,
        voxel_size: Option<f32>,
    ) -> Result<Self> {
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
        let ids = voxel_ids(&views, voxel);
        let voxel_weights = VoxelWeights::from_ids(ctx, &ids, views.len(), h as usize, w as usize)?;

        let (mut pos, mut conf, mut geo) = (Vec::new(), Vec::new(), Vec::new());
        for p in &pixels {
            for k in 0..p.index.len() {
                pos.extend(p.position[k]);
                conf.push(p.confidence[k]);
                geo.extend(p.normal[k]);
                geo.push(p.footprint[k]);
            }
        }
        let n = conf.len();
        if n == 0 {
            return Err(PipelineError::Input("no view sees any surface".into()));
        }
        let tp = Tensor::from_f32(ctx, &[n, 3], &pos)?;
        let tc = Tensor::from_f32(ctx, &[n], &conf)?;
        let tg = Tensor::from_f32(ctx, &[n, 4], &geo)?;
        let fused = fuse_async(ctx, &tp, &tc, &[&tg], voxel).await?;
        let got = ctx
            .read_all_async(&[&fused.means, &fused.features[0]])
            .await?;
        let (means, g) = (&got[0], &got[1]);
        let mut geometry = GaussianScene::default();
        let mut kept = Vec::new();
        for i in 0..fused.voxels {
            let gi = &g[4 * i..4 * i + 4];
            let Some(nrm) = normalize([gi[0], gi[1], gi[2]]) else {
                continue;
            };
            let sigma = 0.55 * voxel.max(gi[3]);
            kept.push(i as u32);
            geometry
                .means
                .push([means[3 * i], means[3 * i + 1], means[3 * i + 2]]);
            geometry.scales.push([sigma, sigma, 0.05 * sigma]);
            geometry.rotations.push(disc_rotation(nrm));
            geometry.opacities.push(OPACITY);
            geometry.sh.push([0.0; 3]);
        }
        Ok(Self {
            views,
            pixels,
            voxel_size: voxel,
            plan: fused.plan,
            voxel_weights,
            kept,
            geometry,
        })
    }

    /// The content views.
    pub fn views(&self) -> &[ContentView] {
        &self.views
    }

    /// The fusion voxel size.
    pub fn voxel_size(&self) -> f32 {
        self.voxel_size
    }

    /// Gaussians before fusion (one per valid pixel).
    pub fn points(&self) -> usize {
        self.plan.points()
    }

    /// Gaussians after fusion.
    pub fn gaussians(&self) -> usize {
        self.kept.len()
    }

    /// The instance-norm statistics `norm` takes over these views.
    pub fn norm_mode(&self, norm: Norm) -> NormMode<'_> {
        match norm {
            Norm::Image => NormMode::Image,
            Norm::Scene => NormMode::Scene,
            Norm::Voxel => NormMode::Voxel(&self.voxel_weights),
        }
    }

    /// Stylizes the views and fuses their colours onto the cached geometry (blocking, native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn stylize(&self, ctx: &GpuContext, style: &Style, norm: Norm) -> Result<Stylized> {
        pollster::block_on(self.stylize_async(ctx, style, norm))
    }

    /// [`stylize`](Self::stylize), awaiting the readbacks (works in the browser).
    pub async fn stylize_async(
        &self,
        ctx: &GpuContext,
        style: &Style<'_>,
        norm: Norm,
    ) -> Result<Stylized> {
        let mode = self.norm_mode(norm);
        let views = stylize_views_async(ctx, &self.views, style, &mode).await?;
        let scene = self.fuse_colours(ctx, &views).await?;
        Ok(Stylized {
            views,
            scene,
            voxel_size: self.voxel_size,
            points: self.points(),
        })
    }

    /// The fused Gaussians' geometry (their colours are not set).
    pub fn geometry(&self) -> &GaussianScene {
        &self.geometry
    }

    /// The scene with every Gaussian coloured by the fused colour of its pixels in `colours`.
    pub async fn fuse_colours(
        &self,
        ctx: &GpuContext,
        colours: &[stylos_scene::Rgb8],
    ) -> Result<GaussianScene> {
        if colours.len() != self.pixels.len() {
            return Err(PipelineError::Input(format!(
                "{} coloured views for {} content views",
                colours.len(),
                self.pixels.len()
            )));
        }
        let mut rgb = Vec::with_capacity(3 * self.points());
        for (p, c) in self.pixels.iter().zip(colours) {
            for &i in &p.index {
                let px = c
                    .data
                    .get(3 * i as usize..3 * i as usize + 3)
                    .ok_or_else(|| {
                        PipelineError::Input(
                            "a coloured view is smaller than its content view".into(),
                        )
                    })?;
                rgb.extend(px.iter().map(|&v| v as f32 / 255.0));
            }
        }
        let t = Tensor::from_f32(ctx, &[self.points(), 3], &rgb)?;
        let fused = self.plan.fuse_features(ctx, &t)?;
        let f = ctx.read_all_async(&[&fused]).await?.remove(0);
        let mut scene = self.geometry.clone();
        for (sh, &v) in scene.sh.iter_mut().zip(&self.kept) {
            let v = v as usize;
            *sh = [0, 1, 2].map(|c| (f[3 * v + c] - 0.5) / SH_C0);
        }
        scene.validate()?;
        Ok(scene)
    }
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

pub(super) fn median(values: impl Iterator<Item = f32>) -> Option<f32> {
    let mut v: Vec<f32> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, f32::total_cmp);
    Some(v[mid])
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

//! Conditional instance norm with a choice of where the statistics come from: per image (the networks'
//! own behaviour), pooled over all views of a scene, or over the views with every pixel weighted by one
//! over the number of pixels in its voxel, so that each 3D location counts once.
use std::collections::HashMap;

use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, InputTransform, conv2d_map};
use stylos_nn::feature_map::FeatureMap;
use stylos_nn::instance_norm::{
    ChannelAffine, NormStats, channel_affine_map, channel_affine_to_tensor, combine_stats,
    instance_norm_stats_map, instance_norm_stats_weighted_from,
};

use super::{CIN_EPS, Result, StyleError};

/// Where instance-norm statistics are taken, for a batch of N views.
#[derive(Clone, Copy, Debug, Default)]
pub enum NormMode<'a> {
    /// Per view (what the networks were trained with); views may differ slightly in colour.
    #[default]
    Image,
    /// All pixels of all views pooled: one set of statistics for the scene.
    Scene,
    /// All views pooled, each pixel weighted by 1 / (pixels sharing its voxel).
    Voxel(&'a VoxelWeights),
}

/// Per-pixel weights for [`NormMode::Voxel`] at the three resolutions the networks normalise at
/// (full, 1/2 and 1/4), each `[N, h·w]`; a coarse pixel's weight is the mean of the pixels it covers.
#[derive(Debug)]
pub struct VoxelWeights {
    n: usize,
    h: usize,
    w: usize,
    levels: [Tensor; 3],
    /// Σ of the weights of each view at each level: the weight of a chunk's statistics when
    /// chunks of views are pooled.
    view_sums: [Vec<f64>; 3],
}

impl VoxelWeights {
    /// From one voxel id per pixel of N views of `h × w` (view-major, then row-major). `u32::MAX`
    /// marks a pixel without a 3D point (background); each weighs as much as an average surface
    /// pixel (voxels / surface pixels), so the background keeps the share of the statistics it has
    /// in [`NormMode::Scene`] and only the surface is reweighted (a weight of 1 would let the
    /// background of an object outweigh the object many times over).
    pub fn from_ids(ctx: &GpuContext, ids: &[u32], n: usize, h: usize, w: usize) -> Result<Self> {
        if ids.len() != n * h * w || n == 0 {
            return Err(StyleError::Input(format!(
                "voxel ids: {} values for {n} views of {h}×{w}",
                ids.len()
            )));
        }
        if !h.is_multiple_of(4) || !w.is_multiple_of(4) {
            return Err(StyleError::Input(format!(
                "voxel ids: views of {h}×{w} are not a multiple of 4"
            )));
        }
        let mut counts: HashMap<u32, u32> = HashMap::new();
        for &id in ids.iter().filter(|&&id| id != u32::MAX) {
            *counts.entry(id).or_default() += 1;
        }
        let surface: u32 = counts.values().sum();
        let background = if surface == 0 {
            1.0
        } else {
            counts.len() as f32 / surface as f32
        };
        let full: Vec<f32> = ids
            .iter()
            .map(|id| counts.get(id).map_or(background, |&c| 1.0 / c as f32))
            .collect();
        let half = pool2(&full, n, h, w);
        let quarter = pool2(&half, n, h / 2, w / 2);
        let up = |v: &[f32], s: usize| Tensor::from_f32(ctx, &[n, (h / s) * (w / s)], v);
        let sums = |v: &[f32]| -> Vec<f64> {
            v.chunks(v.len() / n)
                .map(|p| p.iter().map(|&x| x as f64).sum())
                .collect()
        };
        Ok(Self {
            n,
            h,
            w,
            levels: [up(&full, 1)?, up(&half, 2)?, up(&quarter, 4)?],
            view_sums: [sums(&full), sums(&half), sums(&quarter)],
        })
    }

    /// The level (0 full, 1 half, 2 quarter) of feature maps of `h × w` over `n` views.
    fn level(&self, n: usize, h: usize, w: usize) -> Result<usize> {
        (0..3)
            .find(|&l| n == self.n && h << l == self.h && w << l == self.w)
            .ok_or_else(|| {
                StyleError::Input(format!(
                    "voxel weights are for {} views of {}×{}, not {n} views at {h}×{w}",
                    self.n, self.h, self.w
                ))
            })
    }
}

/// Means of 2×2 blocks of each `[h, w]` plane.
fn pool2(v: &[f32], n: usize, h: usize, w: usize) -> Vec<f32> {
    let (ho, wo) = (h / 2, w / 2);
    let mut out = vec![0.0; n * ho * wo];
    for i in 0..n {
        for y in 0..ho {
            for x in 0..wo {
                let at = |dy: usize, dx: usize| v[(i * h + 2 * y + dy) * w + 2 * x + dx];
                out[(i * ho + y) * wo + x] = 0.25 * (at(0, 0) + at(0, 1) + at(1, 0) + at(1, 1));
            }
        }
    }
    out
}

/// Conv outputs of a batch of views held in chunks (`[Nk, C, h, w]` each, in view order; in buffers or
/// feature-map textures) with their
/// conditional-instance-norm statistics (chosen by `mode`), each chunk's γ and β (`[C]`, or `[Nk, C]`
/// per view) and an activation: normalised on the way into the next conv ([`Normed::conv`]), with no
/// pass of its own, or on their own ([`Normed::apply`]). Pooled statistics (`Scene`, `Voxel`) are
/// taken per chunk and merged by weight, so they equal those of one unchunked batch.
pub(crate) struct Normed {
    raw: Vec<FeatureMap>,
    stats: Vec<NormStats>,
    affine: Vec<(Tensor, Tensor)>,
    act: Activation,
}

impl Normed {
    pub(crate) fn new(
        b: &mut Batch,
        raw: Vec<FeatureMap>,
        affine: Vec<(Tensor, Tensor)>,
        mode: &NormMode,
        act: Activation,
    ) -> Result<Self> {
        let stats = chunk_stats(b, &raw, &affine, mode)?;
        Ok(Self {
            raw,
            stats,
            affine,
            act,
        })
    }

    /// The normalisation of chunk `k`, with `act`.
    fn channel(&self, k: usize, act: Activation) -> ChannelAffine<'_> {
        let (s, (gamma, beta)) = (&self.stats[k], &self.affine[k]);
        ChannelAffine {
            stats: Some((&s.mean, &s.var)),
            scale: Some(gamma),
            shift: Some(beta),
            eps: CIN_EPS,
            act,
            residual: None,
        }
    }

    /// `act(CIN(x))`, plus `residual` (chunks of the same shapes) when given.
    pub(crate) fn apply(
        &self,
        b: &mut Batch,
        residual: Option<&[FeatureMap]>,
    ) -> Result<Vec<FeatureMap>> {
        (0..self.raw.len())
            .map(|k| {
                let t = self.channel(k, self.act);
                Ok(channel_affine_map(
                    b,
                    &self.raw[k],
                    &t,
                    residual.map(|r| &r[k]),
                )?)
            })
            .collect()
    }

    /// `act(CIN(x))` with another activation, into buffers (a network's output).
    pub(crate) fn apply_to_tensors(&self, b: &mut Batch, act: Activation) -> Result<Vec<Tensor>> {
        (0..self.raw.len())
            .map(|k| {
                let t = self.channel(k, act);
                Ok(channel_affine_to_tensor(b, &self.raw[k], &t, None)?)
            })
            .collect()
    }

    /// `conv(up(act(CIN(x))))` of every chunk, the normalisation (and nearest upsampling by `up`)
    /// done where the conv reads its input (its padding pass, or the fused kernels' window).
    pub(crate) fn conv(
        &self,
        b: &mut Batch,
        up: usize,
        weight: &Tensor,
        bias: Option<&Tensor>,
        o: &Conv2dOptions,
    ) -> Result<Vec<FeatureMap>> {
        (0..self.raw.len())
            .map(|k| {
                let t = InputTransform {
                    affine: self.channel(k, self.act),
                    upsample: up,
                };
                Ok(conv2d_map(b, &self.raw[k], Some(&t), weight, bias, o)?)
            })
            .collect()
    }
}

/// The statistics of every chunk (pooled ones merged over the chunks).
fn chunk_stats(
    b: &mut Batch,
    xs: &[FeatureMap],
    affine: &[(Tensor, Tensor)],
    mode: &NormMode,
) -> Result<Vec<NormStats>> {
    let mut shapes = Vec::new();
    for x in xs {
        let &[n, _, h, w] = x.shape() else {
            return Err(StyleError::Input(format!(
                "instance norm of a {:?} tensor",
                x.shape()
            )));
        };
        shapes.push((n, h, w));
    }
    if xs.is_empty() || affine.len() != xs.len() {
        return Err(StyleError::Input(format!(
            "instance norm of {} chunks with {} sets of γ and β",
            xs.len(),
            affine.len()
        )));
    }
    let views: usize = shapes.iter().map(|s| s.0).sum();
    let pooled = |b: &mut Batch, parts: Vec<(NormStats, f64)>| -> Result<NormStats> {
        let mut parts = parts.into_iter();
        let (mut acc, mut weight) = parts.next().expect("at least one chunk");
        for (s, w) in parts {
            acc = combine_stats(b, &acc, weight, &s, w)?;
            weight += w;
        }
        Ok(acc)
    };
    Ok(match mode {
        NormMode::Image => xs
            .iter()
            .map(|x| instance_norm_stats_map(b, x, false))
            .collect::<Result<_, _>>()?,
        NormMode::Scene => {
            let mut parts = Vec::new();
            for (x, &(n, h, w)) in xs.iter().zip(&shapes) {
                parts.push((instance_norm_stats_map(b, x, true)?, (n * h * w) as f64));
            }
            vec![pooled(b, parts)?; xs.len()]
        }
        NormMode::Voxel(v) => {
            let (mut parts, mut first) = (Vec::new(), 0);
            for (x, &(n, h, w)) in xs.iter().zip(&shapes) {
                let level = v.level(views, h, w)?;
                let x = x.to_tensor(b)?;
                let s = instance_norm_stats_weighted_from(b, &x, &v.levels[level], first)?;
                let weight = v.view_sums[level][first..first + n].iter().sum();
                parts.push((s, weight));
                first += n;
            }
            vec![pooled(b, parts)?; xs.len()]
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooling_averages_blocks() {
        let v: Vec<f32> = (0..16).map(|i| i as f32).collect();
        assert_eq!(pool2(&v, 1, 4, 4), vec![2.5, 4.5, 10.5, 12.5]);
    }
}

//! Conditional instance norm with a choice of where the statistics come from: per image (the networks'
//! own behaviour), pooled over all views of a scene, or over the views with every pixel weighted by one
//! over the number of pixels in its voxel, so that each 3D location counts once.
use std::collections::HashMap;

use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::instance_norm::{
    instance_norm_apply, instance_norm_stats, instance_norm_stats_weighted,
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
}

impl VoxelWeights {
    /// From one voxel id per pixel of N views of `h × w` (view-major, then row-major). `u32::MAX`
    /// marks a pixel without a 3D point; it counts once, as in [`NormMode::Scene`].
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
        let full: Vec<f32> = ids
            .iter()
            .map(|id| counts.get(id).map_or(1.0, |&c| 1.0 / c as f32))
            .collect();
        let half = pool2(&full, n, h, w);
        let quarter = pool2(&half, n, h / 2, w / 2);
        let up = |v: &[f32], s: usize| Tensor::from_f32(ctx, &[n, (h / s) * (w / s)], v);
        Ok(Self {
            n,
            h,
            w,
            levels: [up(&full, 1)?, up(&half, 2)?, up(&quarter, 4)?],
        })
    }

    /// The weights for feature maps of `h × w` over `n` views.
    fn at(&self, n: usize, h: usize, w: usize) -> Result<&Tensor> {
        (0..3)
            .find(|&l| n == self.n && h << l == self.h && w << l == self.w)
            .map(|l| &self.levels[l])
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

/// `act(CIN(x))`: x normalised per channel with statistics chosen by `mode`, then scaled by γ and
/// shifted by β (`[C]`, or `[N, C]` per view).
pub(crate) fn cin(
    b: &mut Batch,
    x: &Tensor,
    gamma: &Tensor,
    beta: &Tensor,
    mode: &NormMode,
    act: Activation,
) -> Result<Tensor> {
    let &[n, _, h, w] = x.shape() else {
        return Err(StyleError::Input(format!(
            "instance norm of a {:?} tensor",
            x.shape()
        )));
    };
    let stats = match mode {
        NormMode::Image => instance_norm_stats(b, x, false)?,
        NormMode::Scene => instance_norm_stats(b, x, true)?,
        NormMode::Voxel(v) => instance_norm_stats_weighted(b, x, v.at(n, h, w)?)?,
    };
    Ok(instance_norm_apply(
        b,
        x,
        &stats.mean,
        &stats.var,
        Some(gamma),
        Some(beta),
        CIN_EPS,
        act,
    )?)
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

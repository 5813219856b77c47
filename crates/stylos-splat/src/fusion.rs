//! Voxel fusion on the GPU (the paper's AnySplat-style merge): points that fall in the same voxel
//! become one Gaussian whose position and raw features are the confidence-softmax-weighted means.
//!
//! Voxel key `round(p / voxel_size)` (round half to even); weights
//! `w_i = exp(c_i − max_v c) / (Σ_j exp(c_j − max_v c) + 1e-6)`; output voxels in lexicographic key
//! order, exactly like `torch.unique(keys, dim=0)`. Keys go through an open-addressing hash table
//! (63-bit packed keys, ±2^20 voxels per axis); the unique keys are then radix-sorted, and the points
//! sorted stably by voxel so every sum runs in pixel order.
use stylos_gpu::{Batch, DType, GpuContext, GpuError, Grid, Tensor};
use thiserror::Error;

use crate::sort::{radix_sort, radix_sort_planned};

#[derive(Debug, Error)]
pub enum FusionError {
    #[error("voxel fusion: {count} point(s) have NaN or infinite coordinates")]
    NonFinite { count: u32 },
    #[error(
        "voxel fusion: {count} point(s) are more than 2^20 voxels from the origin (voxel size {voxel_size}); use a larger voxel size"
    )]
    OutOfRange { count: u32, voxel_size: f32 },
    #[error("voxel fusion: {0}")]
    Input(String),
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// The fused voxels (V of them, from N points), all on the GPU.
pub struct Fused {
    /// Fuses further features of the same points.
    pub plan: FeaturePlan,
    pub voxels: usize,
    /// `[V, 3]` i32 voxel keys, lexicographically ascending.
    pub keys: Tensor,
    /// `[V, 3]` weighted mean positions.
    pub means: Tensor,
    /// One `[V, F_g]` tensor per input feature group.
    pub features: Vec<Tensor>,
    /// `[V]` u32 points per voxel.
    pub counts: Tensor,
    /// `[N]` u32 voxel index of every point.
    pub inverse: Tensor,
    /// `[N]` the softmax weight of every point within its voxel.
    pub weights: Tensor,
}

/// What fusing more features of the same points needs (the voxel assignment and the softmax
/// weights, already sorted by voxel): new colours of the same geometry are fused without redoing
/// the hashing and the sorts.
pub struct FeaturePlan {
    points: usize,
    capacity: usize,
    /// `[4]` u32, the voxel count first (drives the indirect dispatches).
    count: Tensor,
    /// `[N + 1]` first sorted point of every voxel.
    start: Tensor,
    /// `[N]` point indices sorted by voxel (stably).
    order: Tensor,
    /// `[N]` softmax weights in that order.
    sorted_weights: Tensor,
    voxels: usize,
}

impl FeaturePlan {
    /// Points this plan fuses.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Records the weighted voxel means of `features [N, F]`, as `[capacity, F]` (trim with
    /// [`trim`](Self::trim) once the voxel count is known).
    fn record(&self, b: &mut Batch, features: &Tensor) -> Result<Tensor, FusionError> {
        let ctx = b.ctx();
        let n = self.points;
        if features.shape().first() != Some(&n) || features.dtype() != DType::F32 {
            return Err(FusionError::Input(format!(
                "features {:?} {:?} must be f32 [{n}, F]",
                features.shape(),
                features.dtype()
            )));
        }
        let channels = features.numel() / n.max(1);
        let out = Tensor::zeros(ctx, &[self.capacity, channels.max(1)], DType::F32)?;
        let args = b.indirect_args(&self.count, 0, 64)?;
        // Sweeps of at most 16 channels, each compiled for its exact width.
        for first in (0..channels).step_by(16) {
            let width = (channels - first).min(16);
            let kernel = ctx.kernel(
                "voxel/voxel_features.wgsl",
                "voxel_features",
                &[("CHANNELS", channels as f64), ("WIDTH", width as f64)],
            )?;
            let p = [first as u32, 0, 0, 0];
            b.dispatch_indirect(
                &kernel,
                bytemuck::cast_slice(&p),
                &[
                    &self.count,
                    &self.start,
                    &self.order,
                    &self.sorted_weights,
                    features,
                    &out,
                ],
                &args,
                0,
            )?;
        }
        Ok(out)
    }

    /// The first `voxels` rows of a recorded output, `[V, F]`.
    fn trim(&self, t: Tensor) -> Result<Tensor, FusionError> {
        let channels = t.numel() / self.capacity;
        Ok(t.leading(self.voxels)?.reshape(&[self.voxels, channels])?)
    }

    /// Fuses `features [N, F]` of the same points into `[V, F]` (recorded and submitted; no
    /// readback).
    pub fn fuse_features(
        &self,
        ctx: &GpuContext,
        features: &Tensor,
    ) -> Result<Tensor, FusionError> {
        let mut b = Batch::new(ctx);
        let out = self.record(&mut b, features)?;
        b.submit()?;
        self.trim(out)
    }
}

fn cover(n: usize, size: u32) -> Grid {
    Grid::cover(n as u64, size)
}

/// Fuses `positions [N, 3]` with confidence logits `confidence [N]` and raw features given as groups
/// `[N, F_g]` (split channels into groups so that each stays under the binding limit).
/// Blocking [`fuse_async`].
#[cfg(not(target_arch = "wasm32"))]
pub fn fuse(
    ctx: &GpuContext,
    positions: &Tensor,
    confidence: &Tensor,
    features: &[&Tensor],
    voxel_size: f32,
) -> Result<Fused, FusionError> {
    pollster::block_on(fuse_async(ctx, positions, confidence, features, voxel_size))
}

/// As [`fuse`], awaiting the one small readback (voxel count and input status) instead of blocking.
pub async fn fuse_async(
    ctx: &GpuContext,
    positions: &Tensor,
    confidence: &Tensor,
    features: &[&Tensor],
    voxel_size: f32,
) -> Result<Fused, FusionError> {
    let n = confidence.numel();
    if positions.shape() != [n, 3] {
        return Err(FusionError::Input(format!(
            "positions {:?} must be [{n}, 3]",
            positions.shape()
        )));
    }
    for f in features {
        if f.shape().first() != Some(&n) || f.dtype() != DType::F32 {
            return Err(FusionError::Input(format!(
                "features {:?} {:?} must be f32 [{n}, F]",
                f.shape(),
                f.dtype()
            )));
        }
    }
    if !(voxel_size.is_finite() && voxel_size > 0.0) {
        return Err(FusionError::Input(format!(
            "voxel size must be positive and finite, got {voxel_size}"
        )));
    }
    if n >= (1 << 31) {
        return Err(FusionError::Input(format!(
            "{n} points are more than one fusion can index"
        )));
    }
    let cap = n.max(1);
    let u32s = |len: usize| Tensor::zeros(ctx, &[len], DType::U32);
    let slots = (2 * cap).next_power_of_two();
    let key_lo = u32s(cap)?;
    let key_hi = u32s(cap)?;
    // Non-finite and out-of-range counts, then per-axis key minimum and maximum.
    let status = Tensor::from_u32(ctx, &[8], &[0, 0, u32::MAX, u32::MAX, u32::MAX, 0, 0, 0])?;
    let plan = u32s(4)?;
    let owner = u32s(slots)?;
    let slot_of_point = u32s(cap)?;
    let count = u32s(4)?;
    let (unique_lo, unique_hi, unique_slot) = (u32s(cap)?, u32s(cap)?, u32s(cap)?);
    let voxel_of_slot = u32s(slots)?;
    let keys = Tensor::zeros(ctx, &[cap, 3], DType::I32)?;
    let inverse = u32s(cap)?;
    let point_index = u32s(cap)?;
    let start = u32s(cap + 1)?;
    let weights = Tensor::zeros(ctx, &[cap], DType::F32)?;
    let sorted_weights = Tensor::zeros(ctx, &[cap], DType::F32)?;
    let means = Tensor::zeros(ctx, &[cap, 3], DType::F32)?;
    let counts = u32s(cap)?;
    let n_count = Tensor::from_u32(ctx, &[1], &[n as u32])?;

    let k = |file: &str, entry: &str| ctx.kernel(file, entry, &[]);
    let mut b = Batch::new(ctx);
    let nn = n as u32;
    let p = [nn, voxel_size.to_bits(), 0, 0];
    b.dispatch(
        &*k("voxel/voxel_keys.wgsl", "voxel_keys")?,
        bytemuck::cast_slice(&p),
        &[positions, &key_lo, &key_hi, &status],
        cover(n, 256),
    )?;
    let p = [nn, slots as u32 - 1, 0, 0];
    b.dispatch(
        &*k("voxel/voxel_insert.wgsl", "voxel_insert")?,
        bytemuck::cast_slice(&p),
        &[&key_lo, &key_hi, &owner, &slot_of_point],
        cover(n, 256),
    )?;
    let p = [slots as u32, 0, 0, 0];
    b.dispatch(
        &*k("voxel/voxel_compact.wgsl", "voxel_compact")?,
        bytemuck::cast_slice(&p),
        &[
            &owner,
            &key_lo,
            &key_hi,
            &count,
            &unique_lo,
            &unique_hi,
            &unique_slot,
        ],
        cover(slots, 256),
    )?;
    // Keys relative to the scene's bounds need fewer bits, so the sort runs fewer passes.
    let voxel_args = b.indirect_args(&count, 0, 256)?;
    let bounds_args = b.indirect_args(&count, 0, 64 * 64)?;
    b.dispatch_indirect(
        &*k("voxel/voxel_bounds.wgsl", "voxel_bounds")?,
        &[0; 16],
        &[&count, &unique_lo, &unique_hi, &status],
        &bounds_args,
        0,
    )?;
    b.dispatch_indirect(
        &*k("voxel/voxel_repack.wgsl", "voxel_repack")?,
        &[0; 16],
        &[&count, &status, &unique_lo, &unique_hi, &plan],
        &voxel_args,
        0,
    )?;
    let sorted = radix_sort_planned(
        &mut b,
        &unique_lo,
        Some(&unique_hi),
        &unique_slot,
        &count,
        63,
        &plan,
    )?;
    b.dispatch_indirect(
        &*k("voxel/voxel_rank.wgsl", "voxel_rank")?,
        &[0; 16],
        &[
            &count,
            &sorted.values,
            &owner,
            &key_lo,
            &key_hi,
            &voxel_of_slot,
            &keys,
        ],
        &voxel_args,
        0,
    )?;
    let p = [nn, 0, 0, 0];
    b.dispatch(
        &*k("voxel/voxel_inverse.wgsl", "voxel_inverse")?,
        bytemuck::cast_slice(&p),
        &[&slot_of_point, &voxel_of_slot, &inverse, &point_index],
        cover(n, 256),
    )?;
    // Voxel indices are < N, so only as many bits as N needs take part in the sort.
    let bits = (usize::BITS - cap.leading_zeros()).max(1);
    let by_voxel = radix_sort(&mut b, &inverse, None, &point_index, &n_count, bits)?;
    b.dispatch(
        &*k("voxel/voxel_starts.wgsl", "voxel_starts")?,
        bytemuck::cast_slice(&p),
        &[&by_voxel.lo, &start],
        cover(n, 256),
    )?;
    let voxel_args64 = b.indirect_args(&count, 0, 64)?;
    b.dispatch_indirect(
        &*k("voxel/voxel_weights.wgsl", "voxel_weights")?,
        &[0; 16],
        &[
            &count,
            &start,
            &by_voxel.values,
            confidence,
            positions,
            &sorted_weights,
            &weights,
            &means,
            &counts,
        ],
        &voxel_args64,
        0,
    )?;
    let plan = FeaturePlan {
        points: n,
        capacity: cap,
        count: count.clone(),
        start,
        order: by_voxel.values,
        sorted_weights,
        voxels: 0,
    };
    let fused = features
        .iter()
        .map(|f| plan.record(&mut b, f))
        .collect::<Result<Vec<_>, FusionError>>()?;
    b.submit()?;
    // The one readback: how many voxels there are, and whether any point was unusable.
    let small = ctx.read_words_async(&[&count, &status]).await?;
    let (voxels, non_finite, out_of_range) = (small[0][0] as usize, small[1][0], small[1][1]);
    if non_finite > 0 {
        return Err(FusionError::NonFinite { count: non_finite });
    }
    if out_of_range > 0 {
        return Err(FusionError::OutOfRange {
            count: out_of_range,
            voxel_size,
        });
    }
    let voxels = if n == 0 { 0 } else { voxels };
    let plan = FeaturePlan { voxels, ..plan };
    let features = fused
        .into_iter()
        .map(|t| plan.trim(t))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Fused {
        plan,
        voxels,
        keys: keys.leading(voxels)?,
        means: means.leading(voxels)?,
        features,
        counts: counts.leading(voxels)?,
        inverse: inverse.leading(n)?,
        weights: weights.leading(n)?,
    })
}

/// CPU reference, following the original code's order of operations.
pub mod cpu {
    use std::collections::BTreeMap;

    pub struct Fused {
        pub keys: Vec<[i32; 3]>,
        pub means: Vec<[f32; 3]>,
        pub features: Vec<f32>,
        pub counts: Vec<u32>,
        pub inverse: Vec<u32>,
        pub weights: Vec<f32>,
    }

    pub fn key(p: [f32; 3], voxel_size: f32) -> [i32; 3] {
        p.map(|v| (v / voxel_size).round_ties_even() as i32)
    }

    pub fn fuse(
        positions: &[[f32; 3]],
        confidence: &[f32],
        features: &[f32],
        channels: usize,
        voxel_size: f32,
    ) -> Fused {
        let point_keys: Vec<[i32; 3]> = positions.iter().map(|&p| key(p, voxel_size)).collect();
        let mut index: BTreeMap<[i32; 3], u32> = point_keys.iter().map(|&k| (k, 0)).collect();
        for (i, v) in index.values_mut().enumerate() {
            *v = i as u32;
        }
        let keys: Vec<[i32; 3]> = index.keys().copied().collect();
        let inverse: Vec<u32> = point_keys.iter().map(|k| index[k]).collect();
        let nv = keys.len();
        let mut max = vec![f32::NEG_INFINITY; nv];
        for (i, &v) in inverse.iter().enumerate() {
            max[v as usize] = max[v as usize].max(confidence[i]);
        }
        let mut sum = vec![0.0f32; nv];
        let mut counts = vec![0u32; nv];
        for (i, &v) in inverse.iter().enumerate() {
            sum[v as usize] += (confidence[i] - max[v as usize]).exp();
            counts[v as usize] += 1;
        }
        let weights: Vec<f32> = inverse
            .iter()
            .enumerate()
            .map(|(i, &v)| (confidence[i] - max[v as usize]).exp() / (sum[v as usize] + 1e-6))
            .collect();
        let mut means = vec![[0.0f32; 3]; nv];
        let mut fused = vec![0.0f32; nv * channels];
        for (i, &v) in inverse.iter().enumerate() {
            let v = v as usize;
            for a in 0..3 {
                means[v][a] += weights[i] * positions[i][a];
            }
            for c in 0..channels {
                fused[v * channels + c] += weights[i] * features[i * channels + c];
            }
        }
        Fused {
            keys,
            means,
            features: fused,
            counts,
            inverse,
            weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use stylos_gpu::GpuOptions;

    fn same<T: PartialEq + std::fmt::Debug>(a: &[T], b: &[T], what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: length");
        if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
            panic!("{what}: first difference at {i}: {:?} vs {:?}", a[i], b[i]);
        }
    }

    fn close(a: &[f32], b: &[f32], tol: f32, what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: length");
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= tol * (1.0 + y.abs()),
                "{what}[{i}]: {x} vs {y}"
            );
        }
    }

    fn check(
        ctx: &GpuContext,
        positions: &[[f32; 3]],
        voxel_size: f32,
        channels: usize,
        seed: u64,
    ) {
        let mut r = StdRng::seed_from_u64(seed);
        let n = positions.len();
        let conf: Vec<f32> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
        let feats: Vec<f32> = (0..n * channels)
            .map(|_| r.random_range(-1.0..1.0))
            .collect();
        let flat: Vec<f32> = positions.iter().flatten().copied().collect();
        let tp = Tensor::from_f32(ctx, &[n, 3], &flat).unwrap();
        let tc = Tensor::from_f32(ctx, &[n], &conf).unwrap();
        let tf = Tensor::from_f32(ctx, &[n, channels], &feats).unwrap();
        let got = fuse(ctx, &tp, &tc, &[&tf], voxel_size).unwrap();
        let want = cpu::fuse(positions, &conf, &feats, channels, voxel_size);
        let what = format!("n={n} voxel={voxel_size}");
        assert_eq!(got.voxels, want.keys.len(), "{what}: voxel count");
        let t = [&got.keys, &got.counts, &got.inverse];
        let words = ctx.read_words(&t).unwrap();
        let keys: Vec<i32> = words[0][..3 * got.voxels]
            .iter()
            .map(|&w| w as i32)
            .collect();
        let want_keys: Vec<i32> = want.keys.iter().flatten().copied().collect();
        // Per point: the key the GPU gave it against the CPU's, to tell key flips from order bugs.
        for (i, &v) in words[2][..n].iter().enumerate() {
            let g = [
                keys[3 * v as usize],
                keys[3 * v as usize + 1],
                keys[3 * v as usize + 2],
            ];
            let c = cpu::key(positions[i], voxel_size);
            if g != c {
                let q = positions[i].map(|x| x as f64 / voxel_size as f64);
                panic!(
                    "{what}: point {i} at {:?} (p/size = {q:?}) has key {g:?} on the GPU, {c:?} on the CPU",
                    positions[i]
                );
            }
        }
        same(&keys, &want_keys, &format!("{what}: keys"));
        same(
            &words[1][..got.voxels],
            &want.counts,
            &format!("{what}: counts"),
        );
        same(&words[2][..n], &want.inverse, &format!("{what}: inverse"));
        let f = ctx
            .read_all(&[&got.means, &got.features[0], &got.weights])
            .unwrap();
        let want_means: Vec<f32> = want.means.iter().flatten().copied().collect();
        close(&f[0], &want_means, 1e-5, &format!("{what}: means"));
        close(&f[1], &want.features, 1e-5, &format!("{what}: features"));
        close(&f[2], &want.weights, 1e-5, &format!("{what}: weights"));
    }

    fn random_points(r: &mut StdRng, n: usize, extent: f32) -> Vec<[f32; 3]> {
        (0..n)
            .map(|_| {
                [
                    r.random_range(-extent..extent),
                    r.random_range(-extent..extent),
                    r.random_range(-extent..extent),
                ]
            })
            .collect()
    }

    #[test]
    fn fusion_matches_cpu_on_varied_inputs() {
        let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
        let mut r = StdRng::seed_from_u64(1);
        // Many points per voxel.
        check(&ctx, &random_points(&mut r, 5000, 0.05), 0.01, 11, 1);
        // About one point per voxel, negative coordinates included.
        check(&ctx, &random_points(&mut r, 3000, 10.0), 0.002, 3, 2);
        // More channels than one 16-channel sweep: 16 + 16 + 5.
        check(&ctx, &random_points(&mut r, 2000, 0.2), 0.02, 37, 5);
        // Points exactly on voxel boundaries (k + 0.5): ties go to the even key.
        let boundary: Vec<[f32; 3]> = (-20..20)
            .map(|i| [i as f32 + 0.5, -(i as f32) - 0.5, 0.5 * i as f32])
            .collect();
        check(&ctx, &boundary, 1.0, 2, 3);
        check(&ctx, &[[0.1, 0.2, 0.3]], 0.5, 1, 4);
        // Quotients within a hair of a half-integer, where an inexact division flips the key:
        // 0.56500006 / 0.002 rounds to exactly 282.5 in f32 (so key 282), 0.1 ulp from the midpoint.
        let mut near: Vec<[f32; 3]> = vec![
            [0.56500006, -0.56500006, 0.001],
            [
                f32::from_bits(0.001f32.to_bits() - 1),
                f32::from_bits(0.001f32.to_bits() + 1),
                0.003,
            ],
        ];
        for k in [-300i32, -7, 0, 1, 2, 141, 1000] {
            let h = (k as f32 + 0.5) * 0.002;
            let (lo, hi) = (
                f32::from_bits(h.to_bits() - 1),
                f32::from_bits(h.to_bits() + 1),
            );
            near.push([h, lo, hi]);
        }
        check(&ctx, &near, 0.002, 1, 6);
    }

    #[test]
    fn four_million_points() {
        let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
        let mut r = StdRng::seed_from_u64(9);
        check(&ctx, &random_points(&mut r, 4_000_000, 1.0), 0.002, 2, 5);
    }

    #[test]
    fn bad_points_are_clear_errors() {
        let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
        let mk = |pts: &[f32]| Tensor::from_f32(&ctx, &[pts.len() / 3, 3], pts).unwrap();
        let conf = Tensor::from_f32(&ctx, &[2], &[0.0, 0.0]).unwrap();
        let f = Tensor::from_f32(&ctx, &[2, 1], &[0.0, 0.0]).unwrap();
        let err = fuse(
            &ctx,
            &mk(&[0.0, f32::NAN, 0.0, 1.0, 1.0, 1.0]),
            &conf,
            &[&f],
            0.1,
        )
        .err()
        .unwrap();
        assert!(matches!(err, FusionError::NonFinite { count: 1 }), "{err}");
        let err = fuse(
            &ctx,
            &mk(&[0.0, 0.0, 0.0, 1e9, 1.0, 1.0]),
            &conf,
            &[&f],
            0.1,
        )
        .err()
        .unwrap();
        assert!(matches!(err, FusionError::OutOfRange { .. }), "{err}");
        assert!(fuse(&ctx, &mk(&[0.0; 6]), &conf, &[&f], 0.0).is_err());
        let empty = fuse(
            &ctx,
            &Tensor::zeros(&ctx, &[0, 3], DType::F32).unwrap(),
            &Tensor::zeros(&ctx, &[0], DType::F32).unwrap(),
            &[],
            0.1,
        )
        .unwrap();
        assert_eq!(empty.voxels, 0);
    }
}

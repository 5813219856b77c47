//! Instance normalisation of `[N, C, ...]` tensors: statistics (mean and biased variance per image and
//! channel, or per channel over all images), the normalisation itself with per-channel or per
//! image-channel scale and shift (conditional instance norm), and a plain per-channel scale-and-shift.
//!
//! Statistics take two passes over the data with a workgroup reduction, the second about the mean with
//! the first-order correction, so that a large common offset (values around 100 ± 1) costs no accuracy.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::feature_map::{FeatureMap, Target, TextureTensor, affine_texture, stats_texture};
use crate::{activation::Activation, params::Params};

/// Mean and biased variance, `[N, C]` per image or `[C]` jointly over the images.
#[derive(Clone, Debug)]
pub struct NormStats {
    pub mean: Tensor,
    pub var: Tensor,
}

/// Elements (or vec4s) each workgroup of the apply kernel covers in one plane.
const APPLY_CHUNK: usize = 1024;

/// (N, C, elements per plane) of an `[N, C, ...]` tensor.
fn nc_hw(x: &Tensor, what: &str) -> Result<(usize, usize, usize)> {
    x.expect_dtype(DType::F32, what)?;
    let s = x.shape();
    if s.len() < 2 {
        return Err(GpuError::Shape(format!(
            "{what} must be [N, C, ...], got {s:?}"
        )));
    }
    let hw = s[2..].iter().product();
    Ok((s[0], s[1], hw))
}

/// Mean and biased variance of each channel of `x` `[N, C, ...]`: per image (`[N, C]`), or with
/// `joint` over all images together (`[C]`).
pub fn instance_norm_stats(b: &mut Batch, x: &Tensor, joint: bool) -> Result<NormStats> {
    let (n, c, hw) = nc_hw(x, "instance-norm input")?;
    if n == 0 || c == 0 || hw == 0 {
        return Err(GpuError::Shape(format!(
            "instance-norm statistics of an empty tensor {:?}",
            x.shape()
        )));
    }
    let (shape, segs): (Vec<usize>, usize) = if joint { (vec![c], n) } else { (vec![n, c], 1) };
    let groups = shape.iter().product::<usize>();
    let mean = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let var = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    // Planes of whole vec4s take one pass of vec4 loads.
    let (k, units) = if hw.is_multiple_of(4) {
        let k = b
            .ctx()
            .kernel("nn/instance_norm_stats4.wgsl", "stats4", &[])?;
        (k, hw / 4)
    } else {
        (b.ctx().kernel("nn/instance_norm.wgsl", "stats", &[])?, hw)
    };
    let params = Params::new().u(c).u(units).u(segs).u(groups);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, &mean, &var],
        Grid::linear(groups as u64),
    )?;
    Ok(NormStats { mean, var })
}

/// Mean and biased variance of each channel of `x` `[N, C, ...]` over all images, each pixel weighted
/// by `weights` `[N, H·W]` (the same weight for every channel): `mean = Σ w·x / Σ w`,
/// `var = Σ w·(x − mean)² / Σ w`. Returns `[C]` statistics. The weights must have a positive sum.
pub fn instance_norm_stats_weighted(
    b: &mut Batch,
    x: &Tensor,
    weights: &Tensor,
) -> Result<NormStats> {
    instance_norm_stats_weighted_from(b, x, weights, 0)
}

/// [`instance_norm_stats_weighted`] of the views `first_view..first_view + N` of a larger set: `x`
/// `[N, C, ...]` holds those views, `weights` `[M, H·W]` all M of them (chunked batches share one
/// weight tensor).
pub fn instance_norm_stats_weighted_from(
    b: &mut Batch,
    x: &Tensor,
    weights: &Tensor,
    first_view: usize,
) -> Result<NormStats> {
    let (n, c, hw) = nc_hw(x, "instance-norm input")?;
    weights.expect_dtype(DType::F32, "instance-norm pixel weights")?;
    let m = weights.shape().first().copied().unwrap_or(0);
    if weights.numel() != m * hw || first_view + n > m {
        return Err(GpuError::Shape(format!(
            "instance-norm pixel weights {:?} do not cover views {first_view}..{} of input {:?} \
             (need [≥{}, {hw}])",
            weights.shape(),
            first_view + n,
            x.shape(),
            first_view + n
        )));
    }
    if n == 0 || c == 0 || hw == 0 {
        return Err(GpuError::Shape(format!(
            "instance-norm statistics of an empty tensor {:?}",
            x.shape()
        )));
    }
    let mean = Tensor::zeros(b.ctx(), &[c], DType::F32)?;
    let var = Tensor::zeros(b.ctx(), &[c], DType::F32)?;
    let k = b
        .ctx()
        .kernel("nn/instance_norm_weighted.wgsl", "weighted_stats", &[])?;
    let params = Params::new().u(n).u(c).u(hw).u(first_view);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, weights, &mean, &var],
        Grid::linear(c as u64),
    )?;
    Ok(NormStats { mean, var })
}

/// The statistics of the union of two disjoint parts of the data, from each part's statistics
/// (`[C]` each) and its total weight (pixel count, or sum of pixel weights): what chunked batches
/// use to pool statistics over views that do not fit one binding.
pub fn combine_stats(
    b: &mut Batch,
    a: &NormStats,
    weight_a: f64,
    other: &NormStats,
    weight_b: f64,
) -> Result<NormStats> {
    let c = a.mean.numel();
    for (t, what) in [
        (&a.mean, "mean"),
        (&a.var, "variance"),
        (&other.mean, "mean"),
        (&other.var, "variance"),
    ] {
        t.expect_dtype(DType::F32, what)?;
        if t.numel() != c {
            return Err(GpuError::Shape(format!(
                "combining statistics of {c} and {} channels",
                t.numel()
            )));
        }
    }
    let total = weight_a + weight_b;
    if !(weight_a >= 0.0 && weight_b >= 0.0 && total > 0.0 && total.is_finite()) {
        return Err(GpuError::Shape(format!(
            "combining statistics with weights {weight_a} and {weight_b}"
        )));
    }
    let shape = a.mean.shape().to_vec();
    let mean = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let var = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    if c == 0 {
        return Ok(NormStats { mean, var });
    }
    let k = b
        .ctx()
        .kernel("nn/norm_stats_combine.wgsl", "combine", &[])?;
    let params = Params::new()
        .u(c)
        .f((weight_a / total) as f32)
        .f((weight_b / total) as f32)
        .u(0);
    b.dispatch(
        &k,
        params.bytes(),
        &[&a.mean, &a.var, &other.mean, &other.var, &mean, &var],
        Grid::linear(c.div_ceil(64) as u64),
    )?;
    Ok(NormStats { mean, var })
}

const NORMALIZE: u32 = 1;
const HAS_SCALE: u32 = 2;
const HAS_SHIFT: u32 = 4;
const HAS_RESIDUAL: u32 = 8;
const PER_IMAGE_MEAN: u32 = 16;

/// Flag bit for a per-channel operand: 0 when `[C]`, `per_image` when `[N, C]`.
fn per_image_flag(t: &Tensor, n: usize, c: usize, per_image: u32, what: &str) -> Result<u32> {
    t.expect_dtype(DType::F32, what)?;
    let s = t.shape();
    if s == [c] || (n == 1 && s == [1, c]) {
        Ok(0)
    } else if s == [n, c] {
        Ok(per_image)
    } else {
        Err(GpuError::Shape(format!(
            "{what} must be [{c}] or [{n}, {c}], got {s:?}"
        )))
    }
}

/// The per-channel operands of a channel affine: `act((x − mean) · rsqrt(var + eps) · scale + shift)
/// + residual`, each optional (see [`instance_norm_apply`]).
#[derive(Clone, Copy, Default)]
pub struct ChannelAffine<'a> {
    /// (mean, variance): normalise first.
    pub stats: Option<(&'a Tensor, &'a Tensor)>,
    pub scale: Option<&'a Tensor>,
    pub shift: Option<&'a Tensor>,
    pub eps: f32,
    pub act: Activation,
    /// Added after the activation; the shape of the input.
    pub residual: Option<&'a Tensor>,
}

impl<'a> ChannelAffine<'a> {
    /// The kernels' flag word for an input `x`, after checking every operand's shape.
    pub(crate) fn flags(&self, x: &Tensor) -> Result<u32> {
        nc_hw(x, "channel affine input")?;
        self.flags_for(x.shape())
    }

    /// [`flags`](Self::flags) for an input of `shape` (`[N, C, ...]`, f32), held anywhere.
    pub(crate) fn flags_for(&self, shape: &[usize]) -> Result<u32> {
        let &[n, c, ..] = shape else {
            return Err(GpuError::Shape(format!(
                "channel affine input must be [N, C, ...], got {shape:?}"
            )));
        };
        let mut flags = 0;
        // Bits 4..7 mark mean, var, scale, shift as per image-channel.
        for (i, (what, t)) in self.operands().iter().enumerate() {
            if let Some(t) = t {
                flags |= per_image_flag(t, n, c, PER_IMAGE_MEAN << i, what)?;
            }
        }
        if self.stats.is_some() {
            flags |= NORMALIZE;
        }
        if self.scale.is_some() {
            flags |= HAS_SCALE;
        }
        if self.shift.is_some() {
            flags |= HAS_SHIFT;
        }
        if let Some(r) = self.residual {
            r.expect_dtype(DType::F32, "residual")?;
            if r.shape() != shape {
                return Err(GpuError::Shape(format!(
                    "residual {:?} does not match input {shape:?}",
                    r.shape(),
                )));
            }
            flags |= HAS_RESIDUAL;
        }
        Ok(flags)
    }

    /// (what, tensor) of mean, variance, scale, shift.
    fn operands(&self) -> [(&'static str, Option<&'a Tensor>); 4] {
        [
            ("mean", self.stats.map(|s| s.0)),
            ("variance", self.stats.map(|s| s.1)),
            ("scale", self.scale),
            ("shift", self.shift),
        ]
    }

    /// The mean, variance, scale, shift and residual tensors to bind (placeholders for absent ones).
    pub(crate) fn bindings(&self, placeholder: &'a Tensor) -> [&'a Tensor; 5] {
        let [m, v, s, t] = self.operands().map(|(_, t)| t.unwrap_or(placeholder));
        [m, v, s, t, self.residual.unwrap_or(placeholder)]
    }

    /// Nothing to do: no operand and no activation.
    pub fn is_identity(&self) -> bool {
        self.operands().iter().all(|o| o.1.is_none())
            && self.residual.is_none()
            && self.act == Activation::None
    }
}

/// [`instance_norm_stats`] of a feature map held in a buffer or a texture.
pub fn instance_norm_stats_map(b: &mut Batch, x: &FeatureMap, joint: bool) -> Result<NormStats> {
    match x {
        FeatureMap::Buffer(t) => instance_norm_stats(b, t, joint),
        FeatureMap::Texture(t) => stats_texture(b, t, joint),
    }
}

/// `act(affine(x)) + residual` of a feature map, as its own pass: a texture stays a texture (when the
/// residual is one too). `t.residual` must be `None`; the residual is given here.
pub fn channel_affine_map(
    b: &mut Batch,
    x: &FeatureMap,
    t: &ChannelAffine,
    residual: Option<&FeatureMap>,
) -> Result<FeatureMap> {
    match textures(x, residual) {
        Some((x, r)) => {
            let out = x.new_like(b.ctx())?;
            affine_texture(b, x, t, r, Target::Texture(&out))?;
            Ok(FeatureMap::Texture(out))
        }
        None => Ok(FeatureMap::Buffer(channel_affine_to_tensor(
            b, x, t, residual,
        )?)),
    }
}

/// [`channel_affine_map`] into a buffer.
pub fn channel_affine_to_tensor(
    b: &mut Batch,
    x: &FeatureMap,
    t: &ChannelAffine,
    residual: Option<&FeatureMap>,
) -> Result<Tensor> {
    if t.residual.is_some() {
        return Err(GpuError::Shape(
            "channel_affine_to_tensor takes its residual as an argument".into(),
        ));
    }
    if let Some((x, r)) = textures(x, residual) {
        let out = Tensor::zeros(b.ctx(), x.shape(), DType::F32)?;
        affine_texture(b, x, t, r, Target::Buffer(&out, 0))?;
        return Ok(out);
    }
    let x = x.to_tensor(b)?;
    let r = residual.map(|r| r.to_tensor(b)).transpose()?;
    let t = ChannelAffine {
        residual: r.as_ref(),
        ..*t
    };
    affine_with(b, &x, &t)
}

/// `x` and its residual as textures, where both are held in textures (the texture kernel's case).
fn textures<'a>(
    x: &'a FeatureMap,
    residual: Option<&'a FeatureMap>,
) -> Option<(&'a TextureTensor, Option<&'a TextureTensor>)> {
    match (x, residual) {
        (FeatureMap::Texture(x), None) => Some((x, None)),
        (FeatureMap::Texture(x), Some(FeatureMap::Texture(r))) => Some((x, Some(r))),
        _ => None,
    }
}

/// Records `act(affine(x)) + residual` as its own pass.
pub fn channel_affine(b: &mut Batch, x: &Tensor, t: &ChannelAffine) -> Result<Tensor> {
    affine_with(b, x, t)
}

#[allow(clippy::too_many_arguments)]
fn affine(
    b: &mut Batch,
    x: &Tensor,
    stats: Option<(&Tensor, &Tensor)>,
    scale: Option<&Tensor>,
    shift: Option<&Tensor>,
    eps: f32,
    act: Activation,
) -> Result<Tensor> {
    let t = ChannelAffine {
        stats,
        scale,
        shift,
        eps,
        act,
        residual: None,
    };
    affine_with(b, x, &t)
}

fn affine_with(b: &mut Batch, x: &Tensor, t: &ChannelAffine) -> Result<Tensor> {
    let (n, c, hw) = nc_hw(x, "channel affine input")?;
    let placeholder = b.ctx().placeholder();
    let flags = t.flags(x)?;
    let (eps, act) = (t.eps, t.act);
    let out = Tensor::zeros(b.ctx(), x.shape(), DType::F32)?;
    let planes = n * c;
    if planes == 0 || hw == 0 {
        return Ok(out);
    }
    // Planes of whole vec4s take 4 elements per load and store (lavapipe does both lane by lane).
    let vec4 = hw.is_multiple_of(4);
    let units = if vec4 { hw / 4 } else { hw };
    let chunks = units.div_ceil(APPLY_CHUNK);
    let k = if vec4 {
        b.ctx().kernel(
            "nn/channel_affine4.wgsl",
            "affine4",
            &crate::conv2d::act_constant(act),
        )?
    } else {
        b.ctx().kernel(
            "nn/channel_affine.wgsl",
            "affine",
            &crate::conv2d::act_constant(act),
        )?
    };
    let params = Params::new()
        .u(c)
        .u(units)
        .u(chunks)
        .u(planes)
        .u(flags as usize)
        .u(act.code() as usize)
        .f(eps);
    let [m, v, s, sh, r] = t.bindings(&placeholder);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, m, v, s, sh, &out, r],
        Grid::linear((planes * chunks) as u64),
    )?;
    Ok(out)
}

/// `act((x − mean) · rsqrt(var + eps) · scale + shift)` per channel of `x` `[N, C, ...]`. Each of `mean`,
/// `var`, `scale`, `shift` is `[C]` (per channel) or `[N, C]` (per image and channel); a missing scale
/// is 1 and a missing shift 0.
#[allow(clippy::too_many_arguments)]
pub fn instance_norm_apply(
    b: &mut Batch,
    x: &Tensor,
    mean: &Tensor,
    var: &Tensor,
    scale: Option<&Tensor>,
    shift: Option<&Tensor>,
    eps: f32,
    act: Activation,
) -> Result<Tensor> {
    affine(b, x, Some((mean, var)), scale, shift, eps, act)
}

/// Instance norm with per-image statistics: [`instance_norm_stats`] then [`instance_norm_apply`].
pub fn instance_norm(
    b: &mut Batch,
    x: &Tensor,
    scale: Option<&Tensor>,
    shift: Option<&Tensor>,
    eps: f32,
    act: Activation,
) -> Result<Tensor> {
    let s = instance_norm_stats(b, x, false)?;
    instance_norm_apply(b, x, &s.mean, &s.var, scale, shift, eps, act)
}

/// `act(x · scale + shift)` per channel of `x` `[N, C, ...]`; `scale` and `shift` are `[C]` or
/// `[N, C]`, a missing one is 1 or 0.
pub fn scale_shift(
    b: &mut Batch,
    x: &Tensor,
    scale: Option<&Tensor>,
    shift: Option<&Tensor>,
    act: Activation,
) -> Result<Tensor> {
    affine(b, x, None, scale, shift, 0.0, act)
}

/// CPU references (statistics in f64).
pub mod cpu {
    use crate::activation::Activation;

    /// (mean, biased variance) per `(n, c)`, or per `c` with `joint`.
    pub fn stats(x: &[f32], n: usize, c: usize, joint: bool) -> (Vec<f32>, Vec<f32>) {
        let hw = x.len() / (n * c);
        let groups: Vec<Vec<usize>> = if joint {
            (0..c)
                .map(|ci| (0..n).map(|ni| ni * c + ci).collect())
                .collect()
        } else {
            (0..n * c).map(|p| vec![p]).collect()
        };
        let mut means = Vec::new();
        let mut vars = Vec::new();
        for planes in groups {
            let vals = || {
                planes
                    .iter()
                    .flat_map(|&p| x[p * hw..(p + 1) * hw].iter().map(|&v| v as f64))
            };
            let count = (planes.len() * hw) as f64;
            let mean = vals().sum::<f64>() / count;
            let var = vals().map(|v| (v - mean) * (v - mean)).sum::<f64>() / count;
            means.push(mean as f32);
            vars.push(var as f32);
        }
        (means, vars)
    }

    /// Per-channel (mean, biased variance) over all images with a weight per pixel (`w` `[N, HW]`).
    pub fn stats_weighted(x: &[f32], n: usize, c: usize, w: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let hw = x.len() / (n * c);
        let (mut means, mut vars) = (Vec::new(), Vec::new());
        for ci in 0..c {
            let vals = || {
                (0..n).flat_map(move |ni| {
                    (0..hw).map(move |i| (w[ni * hw + i] as f64, x[(ni * c + ci) * hw + i] as f64))
                })
            };
            let total: f64 = vals().map(|(w, _)| w).sum();
            let mean = vals().map(|(w, v)| w * v).sum::<f64>() / total;
            let var = vals()
                .map(|(w, v)| w * (v - mean) * (v - mean))
                .sum::<f64>()
                / total;
            means.push(mean as f32);
            vars.push(var as f32);
        }
        (means, vars)
    }

    /// Statistics of the union of two parts with weights `wa`, `wb`.
    pub fn combine(
        (ma, va): (&[f32], &[f32]),
        wa: f64,
        (mb, vb): (&[f32], &[f32]),
        wb: f64,
    ) -> (Vec<f32>, Vec<f32>) {
        let (fa, fb) = (wa / (wa + wb), wb / (wa + wb));
        (0..ma.len())
            .map(|c| {
                let (a, b) = (ma[c] as f64, mb[c] as f64);
                let m = fa * a + fb * b;
                let v =
                    fa * (va[c] as f64 + (a - m).powi(2)) + fb * (vb[c] as f64 + (b - m).powi(2));
                (m as f32, v as f32)
            })
            .unzip()
    }

    /// An operand that is per channel (`len == c`) or per image-channel (`len == n·c`), at plane `p`.
    fn at(t: Option<&[f32]>, p: usize, c: usize, default: f64) -> f64 {
        t.map_or(default, |t| t[if t.len() == c { p % c } else { p }] as f64)
    }

    /// `act((x − mean) · rsqrt(var + eps) · scale + shift)`; with `stats` absent, `act(x · scale + shift)`.
    #[allow(clippy::too_many_arguments)]
    pub fn affine(
        x: &[f32],
        n: usize,
        c: usize,
        stats: Option<(&[f32], &[f32])>,
        scale: Option<&[f32]>,
        shift: Option<&[f32]>,
        eps: f32,
        act: Activation,
    ) -> Vec<f32> {
        let hw = x.len() / (n * c);
        x.iter()
            .enumerate()
            .map(|(i, &v)| {
                let p = i / hw;
                let (m, a) = match stats {
                    Some((mean, var)) => {
                        let var = at(Some(var), p, c, 0.0);
                        (at(Some(mean), p, c, 0.0), 1.0 / (var + eps as f64).sqrt())
                    }
                    None => (0.0, 1.0),
                };
                let y = (v as f64 - m) * a * at(scale, p, c, 1.0) + at(shift, p, c, 0.0);
                act.apply(y as f32)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    #[test]
    fn stats_match_the_cpu_reference_with_a_large_offset() {
        let ctx = test_ctx();
        let mut r = rng(31);
        let shapes: &[&[usize]] = &[
            &[1, 1, 1, 1],
            &[2, 3, 5, 7],
            &[1, 4, 33, 31],
            &[3, 2, 300],
            &[2, 1, 64, 64],
        ];
        let mut batch = Batch::new(&ctx);
        let mut pending = Vec::new();
        for &s in shapes {
            // Values around 100 ± 1.
            let xv: Vec<f32> = random_vec(&mut r, s.iter().product(), 1.0)
                .iter()
                .map(|v| v + 100.0)
                .collect();
            let mut xv = xv;
            // An outlying first element (a shift taken from it alone would cost accuracy).
            xv[0] = 0.0;
            let xt = Tensor::from_f32(&ctx, s, &xv).unwrap();
            for joint in [false, true] {
                let st = instance_norm_stats(&mut batch, &xt, joint).unwrap();
                let want_shape = if joint { vec![s[1]] } else { vec![s[0], s[1]] };
                assert_eq!(st.mean.shape(), want_shape);
                let want = cpu::stats(&xv, s[0], s[1], joint);
                pending.push((st, want, format!("{s:?} joint {joint}")));
            }
        }
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending
            .iter()
            .flat_map(|(st, _, _)| [&st.mean, &st.var])
            .collect();
        let got = ctx.read_all(&outs).unwrap();
        for (i, (_, (mean, var), what)) in pending.iter().enumerate() {
            assert_close(&got[2 * i], mean, 0.0, 2e-7, &format!("mean {what}"));
            // The variance (about 1/3) to a few parts in 10^6 despite the offset of 100.
            assert_close(&got[2 * i + 1], var, 1e-6, 1e-5, &format!("var {what}"));
        }
    }

    #[test]
    fn weighted_stats_match_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(35);
        for s in [[1usize, 1, 1, 1], [3, 5, 7, 9], [2, 4, 33, 40]] {
            let [n, c, h, w] = s;
            let xv: Vec<f32> = random_vec(&mut r, n * c * h * w, 1.0)
                .iter()
                .map(|v| v + 50.0)
                .collect();
            // Positive weights, some zero (pixels that do not count).
            let wv: Vec<f32> = random_vec(&mut r, n * h * w, 1.0)
                .iter()
                .enumerate()
                .map(|(i, v)| if i % 7 == 3 { 0.0 } else { v.abs() + 0.01 })
                .collect();
            let xt = Tensor::from_f32(&ctx, &s, &xv).unwrap();
            let wt = Tensor::from_f32(&ctx, &[n, h * w], &wv).unwrap();
            let mut b = Batch::new(&ctx);
            let st = instance_norm_stats_weighted(&mut b, &xt, &wt).unwrap();
            b.submit().unwrap();
            let got = ctx.read_all(&[&st.mean, &st.var]).unwrap();
            let (mean, var) = cpu::stats_weighted(&xv, n, c, &wv);
            assert_close(&got[0], &mean, 0.0, 2e-7, &format!("weighted mean {s:?}"));
            assert_close(&got[1], &var, 1e-6, 1e-5, &format!("weighted var {s:?}"));
            // Uniform weights give the joint statistics.
            let ones = Tensor::from_f32(&ctx, &[n, h * w], &vec![1.0; n * h * w]).unwrap();
            let mut b = Batch::new(&ctx);
            let uw = instance_norm_stats_weighted(&mut b, &xt, &ones).unwrap();
            let joint = instance_norm_stats(&mut b, &xt, true).unwrap();
            b.submit().unwrap();
            let got = ctx
                .read_all(&[&uw.mean, &uw.var, &joint.mean, &joint.var])
                .unwrap();
            assert_close(&got[0], &got[2], 0.0, 1e-6, "uniform weights: mean");
            assert_close(&got[1], &got[3], 1e-6, 1e-5, "uniform weights: var");
        }
        let xt = Tensor::from_f32(&ctx, &[1, 2, 2, 2], &[0.0; 8]).unwrap();
        let wt = Tensor::from_f32(&ctx, &[1, 3], &[1.0; 3]).unwrap();
        let mut b = Batch::new(&ctx);
        assert!(instance_norm_stats_weighted(&mut b, &xt, &wt).is_err());
    }

    #[test]
    fn chunked_statistics_combine_to_the_whole() {
        // Views split into chunks: joint and weighted statistics of each chunk, merged pairwise,
        // equal the statistics of all views at once (and the CPU reference of the merge).
        let ctx = test_ctx();
        let mut r = rng(36);
        for (n, c, h, w, cut) in [(5, 3, 7, 9, 2), (2, 1, 1, 1, 1), (4, 5, 16, 12, 3)] {
            let hw = h * w;
            let xv: Vec<f32> = random_vec(&mut r, n * c * hw, 1.0)
                .iter()
                .enumerate()
                .map(|(i, v)| v + 20.0 + (i / (c * hw)) as f32)
                .collect();
            let wv: Vec<f32> = random_vec(&mut r, n * hw, 1.0)
                .iter()
                .map(|v| v.abs() + 0.01)
                .collect();
            let whole = Tensor::from_f32(&ctx, &[n, c, h, w], &xv).unwrap();
            let split = cut * c * hw;
            let a = Tensor::from_f32(&ctx, &[cut, c, h, w], &xv[..split]).unwrap();
            let bt = Tensor::from_f32(&ctx, &[n - cut, c, h, w], &xv[split..]).unwrap();
            let wt = Tensor::from_f32(&ctx, &[n, hw], &wv).unwrap();
            let (wa, wb) = (
                wv[..cut * hw].iter().map(|&v| v as f64).sum::<f64>(),
                wv[cut * hw..].iter().map(|&v| v as f64).sum::<f64>(),
            );
            let mut b = Batch::new(&ctx);
            let (ja, jb) = (
                instance_norm_stats(&mut b, &a, true).unwrap(),
                instance_norm_stats(&mut b, &bt, true).unwrap(),
            );
            let joint = combine_stats(&mut b, &ja, cut as f64, &jb, (n - cut) as f64).unwrap();
            let joint_whole = instance_norm_stats(&mut b, &whole, true).unwrap();
            let (va, vb) = (
                instance_norm_stats_weighted_from(&mut b, &a, &wt, 0).unwrap(),
                instance_norm_stats_weighted_from(&mut b, &bt, &wt, cut).unwrap(),
            );
            let weighted = combine_stats(&mut b, &va, wa, &vb, wb).unwrap();
            let weighted_whole = instance_norm_stats_weighted(&mut b, &whole, &wt).unwrap();
            b.submit().unwrap();
            let got = ctx
                .read_all(&[
                    &joint.mean,
                    &joint.var,
                    &joint_whole.mean,
                    &joint_whole.var,
                    &weighted.mean,
                    &weighted.var,
                    &weighted_whole.mean,
                    &weighted_whole.var,
                    &ja.mean,
                    &ja.var,
                    &jb.mean,
                    &jb.var,
                ])
                .unwrap();
            let what = format!("{n}×{c}×{h}×{w} cut {cut}");
            assert_close(&got[0], &got[2], 0.0, 1e-6, &format!("joint mean {what}"));
            assert_close(&got[1], &got[3], 1e-6, 1e-5, &format!("joint var {what}"));
            assert_close(
                &got[4],
                &got[6],
                0.0,
                1e-6,
                &format!("weighted mean {what}"),
            );
            assert_close(
                &got[5],
                &got[7],
                1e-6,
                1e-5,
                &format!("weighted var {what}"),
            );
            let (m, v) = cpu::combine(
                (&got[8], &got[9]),
                cut as f64,
                (&got[10], &got[11]),
                (n - cut) as f64,
            );
            assert_close(&got[0], &m, 0.0, 1e-6, &format!("merge mean vs CPU {what}"));
            assert_close(&got[1], &v, 1e-6, 1e-5, &format!("merge var vs CPU {what}"));
        }
        // Weights that do not cover the chunk's views are refused.
        let x = Tensor::from_f32(&ctx, &[2, 1, 2, 2], &[0.0; 8]).unwrap();
        let wt = Tensor::from_f32(&ctx, &[2, 4], &[1.0; 8]).unwrap();
        let mut b = Batch::new(&ctx);
        assert!(instance_norm_stats_weighted_from(&mut b, &x, &wt, 1).is_err());
        let s = instance_norm_stats(&mut b, &x, true).unwrap();
        assert!(combine_stats(&mut b, &s, 0.0, &s, 0.0).is_err());
    }

    #[test]
    fn apply_and_scale_shift_match_the_cpu_reference() {
        // Odd planes take the scalar kernel, planes of a multiple of 4 the vec4 one (64x72: more than
        // one workgroup per plane).
        for (h, w) in [(37, 29), (4, 5), (64, 72)] {
            apply_case(2, 3, h, w);
        }
    }

    fn apply_case(n: usize, c: usize, h: usize, w: usize) {
        let ctx = test_ctx();
        let mut r = rng(32 + h as u64);
        let xv: Vec<f32> = random_vec(&mut r, n * c * h * w, 2.0)
            .iter()
            .map(|v| v + 100.0)
            .collect();
        let xt = Tensor::from_f32(&ctx, &[n, c, h, w], &xv).unwrap();
        let per_c = |r: &mut _, off: f32| -> Vec<f32> {
            random_vec(r, c, 1.0).iter().map(|v| v + off).collect()
        };
        let per_nc = |r: &mut _, off: f32| -> Vec<f32> {
            random_vec(r, n * c, 1.0).iter().map(|v| v + off).collect()
        };
        let (scale_c, scale_nc) = (per_c(&mut r, 1.0), per_nc(&mut r, 1.0));
        let (shift_c, shift_nc) = (per_c(&mut r, 0.0), per_nc(&mut r, 0.0));
        let up = |v: &[f32], s: &[usize]| Tensor::from_f32(&ctx, s, v).unwrap();
        let (tsc, tsnc) = (up(&scale_c, &[c]), up(&scale_nc, &[n, c]));
        let (tbc, tbnc) = (up(&shift_c, &[c]), up(&shift_nc, &[n, c]));
        let eps = 1e-5;
        let (m_nc, v_nc) = cpu::stats(&xv, n, c, false);
        let (m_c, v_c) = cpu::stats(&xv, n, c, true);

        let mut batch = Batch::new(&ctx);
        let s_nc = instance_norm_stats(&mut batch, &xt, false).unwrap();
        let s_c = instance_norm_stats(&mut batch, &xt, true).unwrap();
        let relu = Activation::Relu;
        let none = Activation::None;
        let mut pending: Vec<(Tensor, Vec<f32>, &str)> = vec![
            (
                instance_norm(&mut batch, &xt, Some(&tsc), Some(&tbc), eps, none).unwrap(),
                cpu::affine(
                    &xv,
                    n,
                    c,
                    Some((&m_nc, &v_nc)),
                    Some(&scale_c),
                    Some(&shift_c),
                    eps,
                    none,
                ),
                "per-image stats, per-channel affine",
            ),
            (
                instance_norm_apply(
                    &mut batch,
                    &xt,
                    &s_nc.mean,
                    &s_nc.var,
                    Some(&tsnc),
                    Some(&tbnc),
                    eps,
                    relu,
                )
                .unwrap(),
                cpu::affine(
                    &xv,
                    n,
                    c,
                    Some((&m_nc, &v_nc)),
                    Some(&scale_nc),
                    Some(&shift_nc),
                    eps,
                    relu,
                ),
                "per-image stats and affine, relu",
            ),
            (
                instance_norm_apply(&mut batch, &xt, &s_c.mean, &s_c.var, None, None, 1e-3, none)
                    .unwrap(),
                cpu::affine(&xv, n, c, Some((&m_c, &v_c)), None, None, 1e-3, none),
                "joint stats, no affine",
            ),
            (
                instance_norm_apply(
                    &mut batch,
                    &xt,
                    &s_c.mean,
                    &s_nc.var,
                    Some(&tsnc),
                    None,
                    eps,
                    none,
                )
                .unwrap(),
                cpu::affine(
                    &xv,
                    n,
                    c,
                    Some((&m_c, &v_nc)),
                    Some(&scale_nc),
                    None,
                    eps,
                    none,
                ),
                "mixed operands",
            ),
        ];
        pending.push((
            scale_shift(&mut batch, &xt, Some(&tsc), Some(&tbnc), Activation::Silu).unwrap(),
            cpu::affine(
                &xv,
                n,
                c,
                None,
                Some(&scale_c),
                Some(&shift_nc),
                0.0,
                Activation::Silu,
            ),
            "scale and shift",
        ));
        pending.push((
            scale_shift(&mut batch, &xt, None, Some(&tbc), none).unwrap(),
            cpu::affine(&xv, n, c, None, None, Some(&shift_c), 0.0, none),
            "shift only",
        ));
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|(y, _, _)| y).collect();
        let got = ctx.read_all(&outs).unwrap();
        for (g, (_, want, what)) in got.iter().zip(&pending) {
            // Normalised values are O(1); x·scale + shift is O(100).
            assert_close(g, want, 2e-5, 2e-5, &format!("{what} {h}x{w}"));
        }
    }

    #[test]
    fn affine_operands_must_be_per_channel_or_per_image() {
        let ctx = test_ctx();
        let t = |s: &[usize]| Tensor::zeros(&ctx, s, DType::F32).unwrap();
        let mut b = Batch::new(&ctx);
        let x = t(&[2, 3, 4, 4]);
        let none = Activation::None;
        assert!(scale_shift(&mut b, &x, Some(&t(&[4])), None, none).is_err());
        assert!(scale_shift(&mut b, &x, Some(&t(&[3, 2])), None, none).is_err());
        assert!(scale_shift(&mut b, &x, Some(&t(&[2, 3])), None, none).is_ok());
        let (m, v) = (t(&[3]), t(&[2, 2]));
        assert!(instance_norm_apply(&mut b, &x, &m, &v, None, None, 1e-5, none).is_err());
        assert!(instance_norm_stats(&mut b, &t(&[3]), false).is_err());
    }
}

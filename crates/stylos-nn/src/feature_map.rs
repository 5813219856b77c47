//! Feature maps held in 3-D textures. CPU drivers (lavapipe) gather texel fetches into vectors but
//! load storage buffers one lane at a time, so on CPU adapters the conv kernels write their outputs to
//! textures and the passes that read them (the next conv's padding, instance-norm statistics,
//! residual adds) fetch texels. Texel `(x4, y, n·C + c)` holds columns `4·x4 .. 4·x4 + 3` of row `y` of
//! channel `c` of image `n`; columns past the width are undefined.
use std::sync::Arc;

use stylos_gpu::{
    Batch, Binding, DType, GpuContext, GpuError, Grid, PooledTexture, Result, Tensor,
};

use crate::conv2d::{FUSED_PLANES, input_factors};
use crate::instance_norm::ChannelAffine;
use crate::params::Params;

/// An `[N, C, H, W]` f32 feature map in a 3-D rgba32float texture (see the module docs).
#[derive(Clone, Debug)]
pub struct TextureTensor {
    texture: Arc<PooledTexture>,
    shape: [usize; 4],
}

impl TextureTensor {
    /// Whether a feature map of `shape` fits one texture on this adapter.
    pub fn fits(ctx: &GpuContext, shape: [usize; 4]) -> bool {
        let max = ctx.limits.max_texture_dimension_3d as usize;
        let [n, c, h, w] = shape;
        n * c <= max && h <= max && w.div_ceil(4) <= max && n * c * h * w > 0
    }

    /// An uninitialised feature map of `shape`.
    pub fn new(ctx: &GpuContext, shape: [usize; 4]) -> Result<Self> {
        if !Self::fits(ctx, shape) {
            return Err(GpuError::Shape(format!(
                "a feature map of {shape:?} does not fit a texture on this adapter"
            )));
        }
        let [n, c, h, w] = shape;
        let texture = ctx.texture_3d([w.div_ceil(4) as u32, h as u32, (n * c) as u32]);
        Ok(Self { texture, shape })
    }

    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// A new feature map of the same shape.
    pub fn new_like(&self, ctx: &GpuContext) -> Result<Self> {
        Self::new(ctx, self.shape)
    }

    pub(crate) fn texture(&self) -> &wgpu::Texture {
        &self.texture.texture
    }

    pub fn view(&self) -> &wgpu::TextureView {
        &self.texture.view
    }

    /// The texture itself, for a cache that keeps it (see `Tensor::derived_texture`).
    pub(crate) fn into_pooled(self) -> Arc<PooledTexture> {
        self.texture
    }

    /// The values in an `[N, C, H, W]` buffer.
    pub fn to_tensor(&self, b: &mut Batch) -> Result<Tensor> {
        let out = Tensor::zeros(b.ctx(), &self.shape, DType::F32)?;
        self.copy_into(b, &out, 0)?;
        Ok(out)
    }

    /// Copies the values into images `n0 ..` of `out` (`[≥ n0 + N, C, H, W]`).
    pub(crate) fn copy_into(&self, b: &mut Batch, out: &Tensor, n0: usize) -> Result<()> {
        let [n, c, ..] = self.shape;
        if out.shape().len() != 4 || out.shape()[1..] != self.shape[1..] || out.shape()[0] < n0 + n
        {
            return Err(GpuError::Shape(format!(
                "cannot copy a {:?} feature map into images {n0}.. of {:?}",
                self.shape,
                out.shape()
            )));
        }
        let t = ChannelAffine::default();
        affine_texture(b, self, &t, None, Target::Buffer(out, n0 * c))?;
        Ok(())
    }
}

/// Where a feature map is held.
#[derive(Clone, Debug)]
pub enum FeatureMap {
    Buffer(Tensor),
    Texture(TextureTensor),
}

impl From<Tensor> for FeatureMap {
    fn from(t: Tensor) -> Self {
        FeatureMap::Buffer(t)
    }
}

impl FeatureMap {
    pub fn shape(&self) -> &[usize] {
        match self {
            FeatureMap::Buffer(t) => t.shape(),
            FeatureMap::Texture(t) => t.shape(),
        }
    }

    /// The values in a buffer: the tensor itself, or a copy out of the texture.
    pub fn to_tensor(&self, b: &mut Batch) -> Result<Tensor> {
        match self {
            FeatureMap::Buffer(t) => Ok(t.clone()),
            FeatureMap::Texture(t) => t.to_tensor(b),
        }
    }
}

/// What [`affine_texture`] writes.
pub(crate) enum Target<'a> {
    /// A feature-map texture of the input's shape.
    Texture(&'a TextureTensor),
    /// Planes `plane0 ..` of a buffer.
    Buffer(&'a Tensor, usize),
}

/// `act(affine(x)) + residual` of a feature-map texture into `target` (`t.residual` must be `None`;
/// the residual comes as a texture).
pub(crate) fn affine_texture(
    b: &mut Batch,
    x: &TextureTensor,
    t: &ChannelAffine,
    residual: Option<&TextureTensor>,
    target: Target,
) -> Result<()> {
    if t.residual.is_some() {
        return Err(GpuError::Shape(
            "a texture channel affine takes its residual as a texture".into(),
        ));
    }
    let flags = t.flags_for(x.shape())?;
    let output = match target {
        Target::Texture(o) => Some(o),
        Target::Buffer(..) => None,
    };
    for (what, other) in [("residual", residual), ("output", output)] {
        if let Some(o) = other
            && o.shape() != x.shape()
        {
            return Err(GpuError::Shape(format!(
                "{what} {:?} does not match input {:?}",
                o.shape(),
                x.shape()
            )));
        }
    }
    let [n, c, h, w] = x.shape;
    let planes = n * c;
    let chunks = (h * w.div_ceil(4)).div_ceil(1024);
    let plane0 = match target {
        Target::Buffer(_, plane0) => plane0,
        Target::Texture(_) => 0,
    };
    let params = Params::new()
        .u(c)
        .u(h)
        .u(w)
        .u(chunks)
        .u(planes)
        .u(flags as usize)
        .f(t.eps)
        .u(plane0);
    let constants = [
        ("ACT", t.act.code() as f64),
        ("RESIDUAL", residual.is_some() as u8 as f64),
    ];
    // Up to FUSED_PLANES planes the factors are computed once, into a uniform block (the _tf entry
    // points); past that every invocation computes its plane's from the statistics.
    let factors = if planes <= FUSED_PLANES {
        Some(input_factors(b, t, &x.shape)?)
    } else {
        None
    };
    let placeholder = b.ctx().placeholder();
    let [m, v, s, sh, _] = match factors {
        Some(_) => std::array::from_fn(|_| Binding::Unused),
        None => t.bindings(&placeholder).map(Binding::Tensor),
    };
    // Without a residual the input stands in for it (the kernel does not read it).
    let r = Binding::Texture(residual.unwrap_or(x).view());
    let x = Binding::Texture(x.view());
    // Each entry point binds its own output: 6 a texture, 8 vec4s, 9 scalars; 10 the factors.
    let (entry, mut bindings) = match target {
        Target::Texture(o) => (
            "affine_to_texture",
            vec![x, m, v, s, sh, Binding::Texture(o.view()), r],
        ),
        Target::Buffer(dst, _) if w.is_multiple_of(4) => (
            "affine_to_buffer4",
            vec![x, m, v, s, sh, Binding::Unused, r, Binding::Tensor(dst)],
        ),
        Target::Buffer(dst, _) => (
            "affine_to_buffer",
            vec![
                x,
                m,
                v,
                s,
                sh,
                Binding::Unused,
                r,
                Binding::Unused,
                Binding::Tensor(dst),
            ],
        ),
    };
    let entry = match &factors {
        Some(f) => {
            bindings.resize_with(9, || Binding::Unused);
            bindings.push(Binding::Tensor(f));
            format!("{entry}_tf")
        }
        None => entry.to_string(),
    };
    let k = b
        .ctx()
        .kernel("nn/channel_affine_texture.wgsl", &entry, &constants)?;
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &bindings,
        Grid::linear((planes * chunks) as u64),
    )
}

/// Mean and biased variance per plane (`[N, C]`), or with `joint` per channel over the images (`[C]`),
/// of a feature-map texture.
pub(crate) fn stats_texture(
    b: &mut Batch,
    x: &TextureTensor,
    joint: bool,
) -> Result<crate::instance_norm::NormStats> {
    let [n, c, h, w] = x.shape;
    let (shape, segs): (Vec<usize>, usize) = if joint { (vec![c], n) } else { (vec![n, c], 1) };
    let groups = shape.iter().product::<usize>();
    let mean = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let var = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let k = b
        .ctx()
        .kernel("nn/instance_norm_stats_texture.wgsl", "stats_texture", &[])?;
    let params = Params::new().u(c).u(h).u(w).u(segs).u(groups);
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &[
            Binding::Texture(x.view()),
            Binding::Tensor(&mean),
            Binding::Tensor(&var),
        ],
        Grid::linear(groups as u64),
    )?;
    Ok(crate::instance_norm::NormStats { mean, var })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Activation;
    use crate::conv2d::{
        Conv2dOptions, InputTransform, PadMode, Padding, conv2d_map, cpu as conv_cpu,
        texture_from_tensor,
    };
    use crate::instance_norm::{
        channel_affine_map, channel_affine_to_tensor, cpu as norm_cpu, instance_norm_stats_map,
    };
    use crate::testing::*;

    #[test]
    fn feature_map_textures_match_the_cpu_reference() {
        // A conv on a texture input through each texture kernel (3×3 with 8 and 16 channels per block,
        // 9×9 with 8, 4 and 3, 3×3 stride 2), with a pending normalisation, activation and upsampling, reflect and
        // zero padding, widths that leave a partial last texel; then statistics, a residual add and
        // the copies out, against the CPU ops.
        let ctx = test_ctx();
        let profile = takes_texture_kernels(&ctx) && ctx.caps.timestamps;
        ctx.set_profiling(profile);
        let mut r = rng(91);
        let rf = PadMode::Reflect;
        // (input, cout, kernel side, options, upsampling, activation)
        type Case = ([usize; 4], usize, usize, Conv2dOptions, usize, Activation);
        // TF-SAME padding (bottom and right only) has no fused kernel: a padding pass from the texture.
        let same = |stride| Conv2dOptions {
            padding: Padding::new(0, 1, 0, 1),
            ..Conv2dOptions::new(stride, 0)
        };
        let cases: [Case; 22] = [
            (
                [2, 8, 16, 30],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                1,
                Activation::Relu,
            ),
            (
                [1, 4, 8, 13],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                Activation::Relu,
            ),
            (
                [1, 3, 16, 40],
                8,
                9,
                Conv2dOptions::new(1, 4).with_mode(rf),
                1,
                Activation::None,
            ),
            (
                [1, 8, 16, 36],
                3,
                9,
                Conv2dOptions::new(1, 4).with_mode(rf),
                1,
                Activation::Relu,
            ),
            (
                [1, 8, 16, 22],
                16,
                3,
                Conv2dOptions::new(2, 1).with_mode(rf),
                1,
                Activation::Relu,
            ),
            (
                [1, 4, 16, 17],
                4,
                3,
                Conv2dOptions::new(1, 1),
                1,
                Activation::Relu,
            ),
            // A width just past a block boundary: an earlier block's window reaches the edge too.
            (
                [1, 3, 16, 33],
                8,
                9,
                Conv2dOptions::new(1, 4).with_mode(rf),
                1,
                Activation::Relu,
            ),
            ([1, 4, 16, 18], 8, 3, same(1), 2, Activation::Relu),
            ([1, 8, 16, 22], 16, 3, same(2), 1, Activation::None),
            // 16 or more output channels: the wide 3×3 entry, with a partial last block of channels.
            (
                [2, 16, 16, 30],
                32,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                1,
                Activation::Relu,
            ),
            (
                [1, 8, 8, 13],
                24,
                3,
                Conv2dOptions::new(1, 1),
                2,
                Activation::None,
            ),
            // Upsampled ×2 with the taps folded (conv3x3_up2_*): low-resolution rows of whole texels
            // (the fixed column falls on the next texel) and of 4k + 2 and 4k + 3 columns (within
            // it), reflect and zero padding, four output texels per invocation and, where that
            // split would leave a subgroup across two channel blocks, two; an odd number of inputs
            // takes the unfolded entry.
            (
                [1, 4, 6, 16],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                Activation::Relu,
            ),
            (
                [2, 6, 8, 16],
                32,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                Activation::Relu,
            ),
            (
                [1, 16, 8, 10],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                Activation::None,
            ),
            (
                [1, 2, 8, 7],
                8,
                3,
                Conv2dOptions::new(1, 1),
                2,
                Activation::Relu,
            ),
            (
                [1, 3, 4, 8],
                16,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                Activation::Relu,
            ),
            // Rows of whole texels (the windows' aligned right edges): 3×3 with 8 and 16 channels per
            // block, and stride 2 with zero padding.
            (
                [1, 8, 16, 32],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                1,
                Activation::Relu,
            ),
            (
                [1, 16, 8, 32],
                16,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                1,
                Activation::None,
            ),
            (
                [1, 8, 16, 24],
                16,
                3,
                Conv2dOptions::new(2, 1),
                1,
                Activation::Relu,
            ),
            // Stride 2 with two output rows per invocation (an odd number of them, a partial block of
            // channels, zero padding) and, where that split would leave a subgroup across two
            // channel blocks, one.
            (
                [1, 4, 18, 128],
                24,
                3,
                Conv2dOptions::new(2, 1),
                1,
                Activation::Relu,
            ),
            (
                [1, 8, 16, 16],
                16,
                3,
                Conv2dOptions::new(2, 1).with_mode(rf),
                1,
                Activation::None,
            ),
            // Four output channels of a 9×9 (three take their own entry), zero padding.
            (
                [1, 8, 16, 36],
                4,
                9,
                Conv2dOptions::new(1, 4),
                1,
                Activation::Relu,
            ),
        ];
        let mut b = Batch::new(&ctx);
        let mut pending: Vec<(Tensor, Vec<f32>, String, f32)> = Vec::new();
        for (xs, cout, k, o, up, act) in cases {
            let [n, c, h, w] = xs;
            let what = format!("{xs:?} k{k} up {up} {o:?}");
            let xv = random_vec(&mut r, n * c * h * w, 1.0);
            let wv = random_vec(&mut r, cout * c * k * k, 0.3);
            let scale: Vec<f32> = random_vec(&mut r, c, 0.5).iter().map(|v| v + 1.0).collect();
            let shift = random_vec(&mut r, c, 0.5);
            let (mean, var) = norm_cpu::stats(&xv, n, c, false);
            let t = |v: &[f32], s: &[usize]| Tensor::from_f32(&ctx, s, v).unwrap();
            let (xt, wt) = (t(&xv, &xs), t(&wv, &[cout, c, k, k]));
            let (mt, vt, st, bt) = (
                t(&mean, &[n, c]),
                t(&var, &[n, c]),
                t(&scale, &[c]),
                t(&shift, &[c]),
            );
            let x = FeatureMap::Texture(texture_from_tensor(&mut b, &xt).unwrap());
            let transform = InputTransform {
                affine: ChannelAffine {
                    stats: Some((&mt, &vt)),
                    scale: Some(&st),
                    shift: Some(&bt),
                    eps: 1e-5,
                    act,
                    residual: None,
                },
                upsample: up,
            };
            let y = conv2d_map(&mut b, &x, Some(&transform), &wt, None, &o).unwrap();
            assert_eq!(
                matches!(y, FeatureMap::Texture(_)),
                takes_texture_kernels(&ctx),
                "{what}: texture output"
            );
            let tx = norm_cpu::affine(
                &xv,
                n,
                c,
                Some((&mean, &var)),
                Some(&scale),
                Some(&shift),
                1e-5,
                act,
            );
            let upsampled = crate::resize::cpu::upsample_nearest(&tx, (h, w), up);
            let want = conv_cpu::conv2d(
                &upsampled,
                [n, c, h * up, w * up],
                &wv,
                [cout, c, k, k],
                None,
                &o,
            );
            let (ym, yv) = norm_cpu::stats(&want, n, cout, false);
            let (jm, jv) = norm_cpu::stats(&want, n, cout, true);
            let stats = instance_norm_stats_map(&mut b, &y, false).unwrap();
            let joint = instance_norm_stats_map(&mut b, &y, true).unwrap();
            // A residual add of the normalised output to itself, kept in a texture, then copied out;
            // and the same straight into a buffer.
            let norm = ChannelAffine {
                stats: Some((&stats.mean, &stats.var)),
                eps: 1e-5,
                act: Activation::Relu,
                ..Default::default()
            };
            let summed = channel_affine_map(&mut b, &y, &norm, Some(&y)).unwrap();
            let direct = channel_affine_to_tensor(&mut b, &y, &norm, Some(&y)).unwrap();
            let normed = norm_cpu::affine(
                &want,
                n,
                cout,
                Some((&ym, &yv)),
                None,
                None,
                1e-5,
                Activation::Relu,
            );
            let want_sum: Vec<f32> = normed.iter().zip(&want).map(|(a, b)| a + b).collect();
            pending.push((
                y.to_tensor(&mut b).unwrap(),
                want,
                format!("{what}: conv"),
                1e-4,
            ));
            pending.push((stats.mean, ym, format!("{what}: means"), 1e-4));
            pending.push((stats.var, yv, format!("{what}: variances"), 1e-4));
            pending.push((joint.mean, jm, format!("{what}: joint means"), 1e-4));
            pending.push((joint.var, jv, format!("{what}: joint variances"), 1e-4));
            pending.push((
                summed.to_tensor(&mut b).unwrap(),
                want_sum.clone(),
                format!("{what}: residual add"),
                2e-4,
            ));
            pending.push((
                direct,
                want_sum,
                format!("{what}: residual add into a buffer"),
                2e-4,
            ));
        }
        b.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|p| &p.0).collect();
        let got = ctx.read_all(&outs).unwrap();
        for (g, (_, want, what, tol)) in got.iter().zip(&pending) {
            assert_close(g, want, *tol, *tol, what);
        }
        // On CPU adapters the convs of texture inputs ran on the fused kernels, with no padding pass.
        if profile {
            let labels: Vec<String> = ctx.take_timings().into_iter().map(|t| t.label).collect();
            ctx.set_profiling(false);
            for entry in [
                "conv3x3_fused",
                "conv3x3_m16_fused",
                "conv3x3_up2_m8_fused",
                "conv3x3_up2_m8x4_fused",
                "conv_s2_fused",
                "conv_s2_r2_fused",
                "conv_row9_m8_fused",
                "conv_row9_m4_fused",
                "conv_row9_m3_fused",
                "stats_texture",
                "affine_to_texture",
                "affine_to_buffer",
            ] {
                assert!(
                    labels.iter().any(|l| l.contains(entry)),
                    "{entry} did not run: {labels:?}"
                );
            }
            let pads = labels
                .iter()
                .filter(|l| l.contains("pad_from_texture"))
                .count();
            assert_eq!(
                pads, 2,
                "padding passes from a texture (the two TF-SAME cases): {labels:?}"
            );
        }
    }

    #[test]
    fn channel_affine_of_many_planes_matches_the_cpu_reference() {
        // Past FUSED_PLANES planes the texture affine computes each plane's factors itself (the
        // entry points without _tf); up to it they come from one uniform block. Both, with scale,
        // shift, statistics, an activation and a residual, into a texture and into a buffer.
        let ctx = test_ctx();
        let mut r = rng(17);
        for (n, c, h, w) in [(3, 350, 2, 8), (1, 40, 3, 5)] {
            let shape = [n, c, h, w];
            let xv = random_vec(&mut r, n * c * h * w, 1.0);
            let rv = random_vec(&mut r, n * c * h * w, 1.0);
            let scale = random_vec(&mut r, c, 0.5);
            let shift = random_vec(&mut r, c, 0.5);
            let (mean, var) = norm_cpu::stats(&xv, n, c, false);
            let t = |v: &[f32], s: &[usize]| Tensor::from_f32(&ctx, s, v).unwrap();
            let mut b = Batch::new(&ctx);
            let x = FeatureMap::Texture(texture_from_tensor(&mut b, &t(&xv, &shape)).unwrap());
            let res = FeatureMap::Texture(texture_from_tensor(&mut b, &t(&rv, &shape)).unwrap());
            let (mt, vt, st, bt) = (
                t(&mean, &[n, c]),
                t(&var, &[n, c]),
                t(&scale, &[c]),
                t(&shift, &[c]),
            );
            let affine = ChannelAffine {
                stats: Some((&mt, &vt)),
                scale: Some(&st),
                shift: Some(&bt),
                eps: 1e-5,
                act: Activation::Relu,
                residual: None,
            };
            let kept = channel_affine_map(&mut b, &x, &affine, Some(&res)).unwrap();
            let kept = kept.to_tensor(&mut b).unwrap();
            let direct = channel_affine_to_tensor(&mut b, &x, &affine, Some(&res)).unwrap();
            b.submit().unwrap();
            let normed = norm_cpu::affine(
                &xv,
                n,
                c,
                Some((&mean, &var)),
                Some(&scale),
                Some(&shift),
                1e-5,
                Activation::Relu,
            );
            let want: Vec<f32> = normed.iter().zip(&rv).map(|(a, b)| a + b).collect();
            let got = ctx.read_all(&[&kept, &direct]).unwrap();
            assert_close(
                &got[0],
                &want,
                1e-5,
                1e-5,
                &format!("{shape:?} into a texture"),
            );
            assert_close(
                &got[1],
                &want,
                1e-5,
                1e-5,
                &format!("{shape:?} into a buffer"),
            );
        }
    }

    #[test]
    fn texture_round_trip_keeps_every_value() {
        let ctx = test_ctx();
        let mut r = rng(5);
        // The last two have rows of a multiple of 256 bytes: copied, not padded by a pass.
        for shape in [
            [1, 1, 1, 1],
            [2, 3, 5, 7],
            [1, 2, 4, 8],
            [2, 3, 5, 64],
            [1, 1, 2, 192],
        ] {
            let v = random_vec(&mut r, shape.iter().product(), 10.0);
            let x = Tensor::from_f32(&ctx, &shape, &v).unwrap();
            let mut b = Batch::new(&ctx);
            let y = texture_from_tensor(&mut b, &x)
                .unwrap()
                .to_tensor(&mut b)
                .unwrap();
            b.submit().unwrap();
            assert_eq!(y.to_f32_vec(&ctx).unwrap(), v, "{shape:?}");
        }
        // Statistics of values far from zero (100 ± 1) keep their accuracy: sums about a shift.
        let (n, c, h, w) = (2, 3, 9, 11);
        let v: Vec<f32> = random_vec(&mut r, n * c * h * w, 1.0)
            .iter()
            .map(|x| x + 100.0)
            .collect();
        let x = Tensor::from_f32(&ctx, &[n, c, h, w], &v).unwrap();
        let mut b = Batch::new(&ctx);
        let x = FeatureMap::Texture(texture_from_tensor(&mut b, &x).unwrap());
        let s = crate::instance_norm::instance_norm_stats_map(&mut b, &x, false).unwrap();
        let j = crate::instance_norm::instance_norm_stats_map(&mut b, &x, true).unwrap();
        b.submit().unwrap();
        let got = ctx.read_all(&[&s.mean, &s.var, &j.mean, &j.var]).unwrap();
        let (m, var) = crate::instance_norm::cpu::stats(&v, n, c, false);
        let (jm, jv) = crate::instance_norm::cpu::stats(&v, n, c, true);
        assert_close(&got[0], &m, 1e-4, 1e-6, "means about 100");
        assert_close(&got[1], &var, 1e-4, 1e-3, "variances about 100");
        assert_close(&got[2], &jm, 1e-4, 1e-6, "joint means about 100");
        assert_close(&got[3], &jv, 1e-4, 1e-3, "joint variances about 100");

        let mut b = Batch::new(&ctx);
        let bad = Tensor::zeros(&ctx, &[2, 3], DType::F32).unwrap();
        assert!(texture_from_tensor(&mut b, &bad).is_err());
        assert!(TextureTensor::new(&ctx, [0, 1, 1, 1]).is_err());
    }
}

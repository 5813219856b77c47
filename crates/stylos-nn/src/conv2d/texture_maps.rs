//! Convs on CPU adapters whose input and output can stay in feature-map textures (the style
//! predictor's pointwise and depthwise layers): CPU drivers gather texels but run lane-varying storage
//! loads one lane at a time, so a chain of such convs passes textures from one to the next with no
//! padding or staging pass between them.
use stylos_gpu::{Batch, Binding, GpuError, Grid, Result, Tensor};

use super::{
    Conv2dOptions, ConvPath, POINTWISE_P, PadMode, Padding, Shape, act_constant, is_depthwise3x3,
    is_pointwise, pack_weights, texture_from_tensor, uses_subgroups, work_groups,
};
use crate::feature_map::{FeatureMap, TextureTensor};
use crate::params::Params;

/// Output channels per invocation of the CPU-adapter 1×1 kernels (nn/conv2d_1x1_texture.wgsl,
/// nn/conv2d_1x1_subgroup.wgsl).
pub(super) const POINTWISE_TEXTURE_M: usize = 32;

/// Where the texture 1×1 kernel writes.
pub(super) enum PointwiseOut<'a> {
    Buffer(&'a Tensor),
    Map(&'a TextureTensor),
}

/// The weight texture of the texture 1×1 kernel: the weights packed `[groups][ncob][cin_g][32]`
/// (see `pack_weights`) as a feature map `[1, blocks, cin_g, 32]`, so texel (q, ci, blk) holds output
/// channels 4q .. 4q + 3 of channel block blk for input channel ci.
fn weight_map_shape(s: &Shape, o: &Conv2dOptions) -> [usize; 4] {
    let m = POINTWISE_TEXTURE_M;
    [
        1,
        o.groups * (s.cout / o.groups).div_ceil(m),
        s.cin / o.groups,
        m,
    ]
}

/// Whether the texture 1×1 kernel takes this 1×1 conv (see `is_pointwise`) on `path`: a CPU adapter
/// whose subgroups share a channel block, rows of whole texels, and the input and the weights within
/// the texture limits.
pub(super) fn pointwise_on_textures(
    ctx: &stylos_gpu::GpuContext,
    path: ConvPath,
    s: &Shape,
    o: &Conv2dOptions,
) -> bool {
    path == ConvPath::Auto
        && uses_subgroups(ctx, path, (s.h * s.w).div_ceil(POINTWISE_P))
        && s.w.is_multiple_of(4)
        && TextureTensor::fits(ctx, [s.n, s.cin, s.h, s.w])
        && TextureTensor::fits(ctx, weight_map_shape(s, o))
}

/// The conv `x` → a feature-map texture where a kernel here serves it (CPU adapters): a 1×1 conv on
/// the texture kernel, or a 3×3 depthwise conv with its padding inside the window. `None`: the caller
/// takes the general path.
pub(super) fn conv_map(
    b: &mut Batch,
    x: &FeatureMap,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
) -> Result<Option<TextureTensor>> {
    let ctx = b.ctx();
    let out_shape = [s.n, s.cout, s.ho, s.wo];
    if !TextureTensor::fits(ctx, out_shape) {
        return Ok(None);
    }
    if is_pointwise(s, o) && pointwise_on_textures(ctx, ConvPath::Auto, s, o) {
        let y = TextureTensor::new(ctx, out_shape)?;
        conv_pointwise_texture(b, x, weight, bias, o, s, PointwiseOut::Map(&y))?;
        return Ok(Some(y));
    }
    if let FeatureMap::Texture(x) = x
        && let Some(stride) = depthwise_window(ctx, s, o)
    {
        let y = TextureTensor::new(ctx, out_shape)?;
        conv_depthwise_window(b, x, weight, bias, o, s, stride, &y)?;
        return Ok(Some(y));
    }
    Ok(None)
}

/// The stride of a 3×3 depthwise conv that nn/conv2d_dw3x3_window.wgsl computes straight from the
/// feature map (CPU adapters): zero padding of 1 on every side at stride 1, or none at the top and
/// left at stride 2 (TensorFlow's "SAME"), on rows of whole texels in and out.
fn depthwise_window(ctx: &stylos_gpu::GpuContext, s: &Shape, o: &Conv2dOptions) -> Option<usize> {
    let p = o.padding;
    let stride = match o.stride {
        (1, 1) if p == Padding::uniform(1) => 1,
        (2, 2) if p.top == 0 && p.left == 0 && p.bottom <= 1 && p.right <= 1 => 2,
        _ => return None,
    };
    let eligible = is_depthwise3x3(s, o)
        && o.mode == PadMode::Zero
        && ctx.is_cpu()
        && s.w.is_multiple_of(4)
        && s.wo.is_multiple_of(4);
    eligible.then_some(stride)
}

#[allow(clippy::too_many_arguments)]
fn conv_depthwise_window(
    b: &mut Batch,
    x: &TextureTensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    stride: usize,
    out: &TextureTensor,
) -> Result<()> {
    let k = b.ctx().kernel(
        "nn/conv2d_dw3x3_window.wgsl",
        &format!("conv_dw3x3_s{stride}_window"),
        &act_constant(o.activation),
    )?;
    let xb = s.wo.div_ceil(8);
    let params = Params::new()
        .u(s.cin)
        .u(s.h)
        .u(s.w / 4)
        .u(s.ho)
        .u(s.wo)
        .u(xb)
        .u(s.n)
        .u(bias.is_some() as usize);
    let placeholder = b.ctx().placeholder();
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &[
            Binding::Texture(x.view()),
            Binding::Tensor(weight),
            Binding::Tensor(bias.unwrap_or(&placeholder)),
            Binding::Texture(out.view()),
        ],
        Grid::linear(work_groups(s.n, s.ho * xb, s.cout)),
    )
}

/// The 1×1 conv on CPU adapters: the input as a feature-map texture (a buffer is copied into one) and
/// the weights laid out as a texture (made once for constant weights), so that the kernel's loads are
/// gathers.
pub(super) fn conv_pointwise_texture(
    b: &mut Batch,
    x: &FeatureMap,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    out: PointwiseOut,
) -> Result<()> {
    let m = POINTWISE_TEXTURE_M;
    let (cin_g, cout_g) = (s.cin / o.groups, s.cout / o.groups);
    let hw = s.h * s.w;
    let [_, nblk, ..] = weight_map_shape(s, o);
    let ncob = nblk / o.groups;
    let key = format!("conv 1x1 weight texture: m {m}, groups {}", o.groups);
    let wt = weight.derived_texture(b, &key, |b| {
        let packed = pack_weights(b, weight, o.groups, m, 0)?;
        let map = texture_from_tensor(b, &packed.reshape(&weight_map_shape(s, o))?)?;
        Ok(map.into_pooled())
    })?;
    let staged;
    let xt = match x {
        FeatureMap::Texture(t) => t,
        FeatureMap::Buffer(t) => {
            staged = texture_from_tensor(b, t)?;
            &staged
        }
    };
    if xt.shape() != [s.n, s.cin, s.h, s.w] {
        return Err(GpuError::Shape(format!(
            "1x1 conv input {:?} is not {:?}",
            xt.shape(),
            [s.n, s.cin, s.h, s.w]
        )));
    }
    let entry = match out {
        PointwiseOut::Buffer(_) => "conv1x1_texture",
        PointwiseOut::Map(_) => "conv1x1_texture_map",
    };
    let k = b.ctx().kernel(
        "nn/conv2d_1x1_texture.wgsl",
        entry,
        &act_constant(o.activation),
    )?;
    let items = hw.div_ceil(POINTWISE_P);
    let params = Params::new()
        .u(s.cin)
        .u(cin_g)
        .u(s.cout)
        .u(cout_g)
        .u(hw)
        .u(hw / 4)
        .u(items)
        .u(ncob)
        .u(nblk)
        .u(s.n)
        .u(bias.is_some() as usize)
        .u(s.w / 4);
    let placeholder = b.ctx().placeholder();
    let (out_buffer, out_map) = match out {
        PointwiseOut::Buffer(t) => (Binding::Tensor(t), Binding::Unused),
        PointwiseOut::Map(t) => (Binding::Unused, Binding::Texture(t.view())),
    };
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &[
            Binding::Texture(xt.view()),
            Binding::Texture(&wt.view),
            Binding::Tensor(bias.unwrap_or(&placeholder)),
            out_buffer,
            out_map,
        ],
        Grid::linear(work_groups(s.n, items, nblk)),
    )
}

#[cfg(test)]
mod tests {
    use super::super::{conv2d_map, cpu};
    use super::*;
    use crate::Activation;
    use crate::testing::*;

    #[test]
    fn texture_map_convs_match_the_cpu_reference() {
        // Inverted-residual chains as the style predictor runs them (1×1 expand, 3×3 depthwise,
        // 1×1 project), each conv reading the previous one's texture: partial channel blocks, odd
        // input channel counts, a plane of an odd number of texels, two images, groups, stride 1 with
        // a pad of 1 and stride 2 with TF "SAME" padding. A depthwise conv whose output rows are not
        // whole texels (stride 2, no padding) takes the buffer path and still matches.
        let ctx = test_ctx();
        let mut r = rng(123);
        let same = Padding::new(0, 1, 0, 1);
        // (input, expanded channels, output channels, depthwise stride, depthwise padding, groups of
        // the expand conv, whether the depthwise conv stays in textures)
        type Chain = ([usize; 4], usize, usize, usize, Padding, usize, bool);
        let chains: [Chain; 5] = [
            ([1, 16, 16, 16], 96, 24, 2, same, 1, true),
            ([2, 24, 8, 8], 40, 17, 1, Padding::uniform(1), 1, true),
            ([1, 33, 15, 4], 20, 33, 1, Padding::uniform(1), 1, true),
            ([1, 16, 8, 32], 16, 8, 2, same, 2, true),
            ([1, 8, 16, 16], 24, 16, 2, Padding::uniform(0), 1, false),
        ];
        for (xs, cexp, cout, stride, pad, groups, dw_texture) in chains {
            let what = format!("{xs:?} -> {cexp} -> {cout}, stride {stride}, {pad:?}");
            let [n, cin, h, w] = xs;
            let mut b = Batch::new(&ctx);
            let t = |v: &[f32], s: &[usize]| Tensor::from_f32(&ctx, s, v).unwrap();
            let xv = random_vec(&mut r, n * cin * h * w, 1.0);
            let we = random_vec(&mut r, cexp * cin / groups, 0.3);
            let be = random_vec(&mut r, cexp, 0.3);
            let wd = random_vec(&mut r, cexp * 9, 0.3);
            let bd = random_vec(&mut r, cexp, 0.3);
            let wp = random_vec(&mut r, cout * cexp, 0.3);
            let o_e = Conv2dOptions::new(1, 0)
                .with_groups(groups)
                .with_activation(Activation::Relu6);
            let o_d = Conv2dOptions {
                padding: pad,
                ..Conv2dOptions::new(stride, 0)
                    .with_groups(cexp)
                    .with_activation(Activation::Relu6)
            };
            let o_p = Conv2dOptions::new(1, 0);
            let x = FeatureMap::Texture(texture_from_tensor(&mut b, &t(&xv, &xs)).unwrap());
            let (we_t, be_t) = (t(&we, &[cexp, cin / groups, 1, 1]), t(&be, &[cexp]));
            let (wd_t, bd_t) = (t(&wd, &[cexp, 1, 3, 3]), t(&bd, &[cexp]));
            let wp_t = t(&wp, &[cout, cexp, 1, 1]);
            let e = conv2d_map(&mut b, &x, None, &we_t, Some(&be_t), &o_e).unwrap();
            let d = conv2d_map(&mut b, &e, None, &wd_t, Some(&bd_t), &o_d).unwrap();
            let y = conv2d_map(&mut b, &d, None, &wp_t, None, &o_p).unwrap();
            let tex = takes_texture_kernels(&ctx);
            assert_eq!(matches!(e, FeatureMap::Texture(_)), tex, "{what}: expand");
            assert_eq!(
                matches!(d, FeatureMap::Texture(_)),
                tex && dw_texture,
                "{what}: depthwise"
            );
            let (e_t, d_t, y_t) = (
                e.to_tensor(&mut b).unwrap(),
                d.to_tensor(&mut b).unwrap(),
                y.to_tensor(&mut b).unwrap(),
            );
            b.submit().unwrap();
            let ew = cpu::conv2d(
                &xv,
                xs,
                &we,
                [cexp, cin / groups, 1, 1],
                Some(&be[..]),
                &o_e,
            );
            let (ho, wo) = o_d.output_hw(h, w, 3, 3).unwrap();
            let dw = cpu::conv2d(
                &ew,
                [n, cexp, h, w],
                &wd,
                [cexp, 1, 3, 3],
                Some(&bd[..]),
                &o_d,
            );
            let yw = cpu::conv2d(&dw, [n, cexp, ho, wo], &wp, [cout, cexp, 1, 1], None, &o_p);
            let got = |t: &Tensor| t.to_f32_vec(&ctx).unwrap();
            assert_close(&got(&e_t), &ew, 1e-4, 1e-4, &format!("{what}: expand"));
            assert_close(&got(&d_t), &dw, 1e-4, 1e-4, &format!("{what}: depthwise"));
            assert_close(&got(&y_t), &yw, 1e-4, 1e-4, &format!("{what}: project"));
        }
    }
}

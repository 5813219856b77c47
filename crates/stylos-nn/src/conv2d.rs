//! 2-D convolution of NCHW tensors: any kernel size, stride, per-side zero or reflect padding, groups
//! (depthwise included), optional bias and a fused activation.
//!
//! Each kernel computes several outputs per invocation so that every lane-varying load feeds several
//! multiply-adds (what lavapipe rewards; see PLATFORM.md):
//! * 1×1, stride 1, unpadded, planes of a multiple of 4 pixels: read in place as vec4s, 16 output
//!   channels × 8 pixels per invocation.
//!
//! The others read a padded copy of the input (made per chunk of images so that it fits a binding),
//! which keeps bounds checks out of the inner loops:
//! * 3×3, stride 1, no groups: 8 output channels × 2 rows × 8 pixels, the input row window loaded as
//!   vec4s once for all three kernel columns;
//! * any other kernel, stride or grouping with at least 3 output channels per group: 16 output
//!   channels × 8 pixels;
//! * at most 2 output channels per group (depthwise): one channel × 8 pixels.
//!
//! A direct kernel with one output per invocation and the padding computed inline is the fallback when
//! a single padded image would not fit a binding.
//!
//! On CPU adapters with 8-lane subgroups the 3×3 (stride 1 and 2) and 9×9 kernels read the padded input
//! from a 3-D texture and the weights from a uniform block, and write a feature-map texture
//! ([`crate::feature_map`]); [`conv2d_map`] keeps it as the result, and a conv on such a texture reads
//! its window straight from it (the fused kernels: normalisation, activation, padding and upsampling
//! applied on the fetch, no padded copy).
use stylos_gpu::{Batch, Binding, DType, GpuError, Grid, Result, Tensor, wgpu};

use crate::feature_map::{FeatureMap, TextureTensor};
use crate::instance_norm::{ChannelAffine, channel_affine};
use crate::{activation::Activation, params::Params};

mod texture_maps;
use texture_maps::{
    POINTWISE_TEXTURE_M, PointwiseOut, conv_pointwise_texture, pointwise_on_textures,
};

/// How padded positions are filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PadMode {
    #[default]
    Zero,
    /// As PyTorch's `ReflectionPad2d`: mirrored about the edge, the edge itself not repeated. Each pad
    /// must be smaller than its axis.
    Reflect,
}

/// Padding per side, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Padding {
    pub top: usize,
    pub bottom: usize,
    pub left: usize,
    pub right: usize,
}

impl Padding {
    pub fn new(top: usize, bottom: usize, left: usize, right: usize) -> Self {
        Self {
            top,
            bottom,
            left,
            right,
        }
    }

    /// The same pad on all four sides.
    pub fn uniform(p: usize) -> Self {
        Self::new(p, p, p, p)
    }
}

/// Everything about a convolution except its tensors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Conv2dOptions {
    /// (vertical, horizontal) stride.
    pub stride: (usize, usize),
    pub padding: Padding,
    pub mode: PadMode,
    /// Input and output channels split into this many independent groups (`groups = C_in = C_out`
    /// is a depthwise convolution).
    pub groups: usize,
    pub activation: Activation,
}

impl Default for Conv2dOptions {
    fn default() -> Self {
        Self {
            stride: (1, 1),
            padding: Padding::default(),
            mode: PadMode::Zero,
            groups: 1,
            activation: Activation::None,
        }
    }
}

impl Conv2dOptions {
    /// Stride `s` both ways and pad `p` on every side, zero padding, no groups, no activation.
    pub fn new(stride: usize, pad: usize) -> Self {
        Self {
            stride: (stride, stride),
            padding: Padding::uniform(pad),
            ..Self::default()
        }
    }

    pub fn with_mode(mut self, mode: PadMode) -> Self {
        self.mode = mode;
        self
    }

    pub fn with_groups(mut self, groups: usize) -> Self {
        self.groups = groups;
        self
    }

    pub fn with_activation(mut self, activation: Activation) -> Self {
        self.activation = activation;
        self
    }

    /// The output's (height, width) for an `h`×`w` input and a `kh`×`kw` kernel.
    pub fn output_hw(&self, h: usize, w: usize, kh: usize, kw: usize) -> Result<(usize, usize)> {
        let (sy, sx) = self.stride;
        if sy == 0 || sx == 0 {
            return Err(GpuError::Shape("conv2d stride must be at least 1".into()));
        }
        let pad = self.padding;
        if self.mode == PadMode::Reflect
            && (pad.top >= h || pad.bottom >= h || pad.left >= w || pad.right >= w)
        {
            return Err(GpuError::Shape(format!(
                "reflect padding {pad:?} needs every pad smaller than the input's {h}x{w}"
            )));
        }
        let (hp, wp) = (h + pad.top + pad.bottom, w + pad.left + pad.right);
        if kh == 0 || kw == 0 || hp < kh || wp < kw {
            return Err(GpuError::Shape(format!(
                "a {kh}x{kw} kernel does not fit the padded {hp}x{wp} input"
            )));
        }
        Ok(((hp - kh) / sy + 1, (wp - kw) / sx + 1))
    }
}

/// Which kernel runs a convolution.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConvPath {
    /// The fastest kernel that handles the case.
    Auto,
    /// As `Auto` but never a subgroup variant (the kernels for adapters without subgroups).
    Portable,
    /// Always the direct one-output-per-invocation kernel.
    General,
    /// As `Auto` but the padded input always in a storage buffer (the subgroup kernels without the
    /// texture variants).
    Buffers,
}

/// Floats in the uniform block the texture kernels read their packed weights from (64 KiB, the
/// smallest uniform binding limit WebGPU guarantees).
const UNIFORM_WEIGHTS: usize = 16384;

/// Output channels per invocation of the tiled 3×3 kernel (its WGSL is written for this value).
const TILE_M: usize = 8;
/// Output channels per invocation of the wide fused 3×3 entry (`conv3x3_m16_fused`).
const WIDE_M: usize = 16;
/// Output channels per invocation of the blocked kernel (its WGSL is written for this value).
const BLOCKED_M: usize = 16;
/// Output rows per invocation of the tiled 3×3 kernel.
const TILE_R: usize = 2;
/// Pixels per row per invocation (two vec4s) of every padded-input kernel.
const TILE_P: usize = 8;
/// Output channels per invocation of the 1×1 kernel (its WGSL is written for this value).
const POINTWISE_M: usize = 16;
/// Pixels per invocation of the 1×1 kernel.
const POINTWISE_P: usize = 8;
/// Invocations per workgroup of every blocked kernel.
const TILE_WG: usize = 64;

/// The `ACT` pipeline constant of the kernels that fuse an activation.
pub(crate) fn act_constant(act: Activation) -> [(&'static str, f64); 1] {
    [("ACT", act.code() as f64)]
}

/// Validated sizes of one convolution.
#[derive(Clone, Copy, Debug)]
struct Shape {
    n: usize,
    cin: usize,
    h: usize,
    w: usize,
    cout: usize,
    kh: usize,
    kw: usize,
    ho: usize,
    wo: usize,
}

impl Shape {
    fn new(x: [usize; 4], weight: [usize; 4], o: &Conv2dOptions) -> Result<Self> {
        let ([n, cin, h, w], [cout, cin_g, kh, kw]) = (x, weight);
        let g = o.groups;
        if g == 0 || cin % g != 0 || cout % g != 0 || cin_g * g != cin || cin == 0 || cout == 0 {
            return Err(GpuError::Shape(format!(
                "conv2d with {g} groups cannot take input {x:?} and weights {weight:?}"
            )));
        }
        if h == 0 || w == 0 {
            return Err(GpuError::Shape(format!("conv2d input {x:?} has no pixels")));
        }
        let (ho, wo) = o.output_hw(h, w, kh, kw)?;
        Ok(Shape {
            n,
            cin,
            h,
            w,
            cout,
            kh,
            kw,
            ho,
            wo,
        })
    }
}

fn check(x: &Tensor, weight: &Tensor, bias: Option<&Tensor>, o: &Conv2dOptions) -> Result<Shape> {
    check_scaled(x, 1, weight, bias, o)
}

/// As [`check`] for the input `x` upsampled by `up`.
fn check_scaled(
    x: &Tensor,
    up: usize,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
) -> Result<Shape> {
    x.expect_dtype(DType::F32, "conv2d input")?;
    check_dims(x.shape(), up, weight, bias, o)
}

/// As [`check_scaled`] for an f32 input of `shape` held anywhere.
fn check_dims(
    shape: &[usize],
    up: usize,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
) -> Result<Shape> {
    weight.expect_dtype(DType::F32, "conv2d weight")?;
    let (&[n, cin, h, w], &[cout, cin_g, kh, kw]) = (shape, weight.shape()) else {
        return Err(GpuError::Shape(format!(
            "conv2d needs an NCHW input and [C_out, C_in/groups, kh, kw] weights, got {:?} and {:?}",
            shape,
            weight.shape()
        )));
    };
    if let Some(b) = bias {
        b.expect_dtype(DType::F32, "conv2d bias")?;
        if b.shape() != [cout] {
            return Err(GpuError::Shape(format!(
                "conv2d bias must be [{cout}], got {:?}",
                b.shape()
            )));
        }
    }
    Shape::new([n, cin, h * up, w * up], [cout, cin_g, kh, kw], o)
}

/// How a conv's input is made from the tensor it is given, inside the padding pass so that it is
/// never stored on its own: `up(act(affine(x)) + residual)`.
#[derive(Clone, Copy, Default)]
pub struct InputTransform<'a> {
    /// Instance norm, scale, shift, activation and residual, per channel (see [`ChannelAffine`]).
    pub affine: ChannelAffine<'a>,
    /// Nearest upsampling factor, 1 or 2 (0 counts as 1).
    pub upsample: usize,
}

impl InputTransform<'_> {
    fn up(&self) -> usize {
        self.upsample.max(1)
    }

    /// The upsampling factor, after checking that the kernels take it.
    fn checked_up(&self) -> Result<usize> {
        match self.up() {
            up @ (1 | 2) => Ok(up),
            up => Err(GpuError::Shape(format!(
                "conv input upsampling by {up}: only 1 or 2"
            ))),
        }
    }
}

/// `act(conv(T(x), weight) + bias)` with `T` the input transform: a conv on the normalised,
/// activated, residual-added and upsampled `x` without a pass that stores `T(x)`. Kernels that take
/// no padded copy fall back to computing `T(x)` first.
pub fn conv2d_transformed(
    b: &mut Batch,
    x: &Tensor,
    t: &InputTransform,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
) -> Result<Tensor> {
    conv2d_transformed_with_path(b, x, t, weight, bias, o, ConvPath::Auto)
}

/// [`conv2d_transformed`] with the kernel chosen by the caller (for tests).
#[doc(hidden)]
pub fn conv2d_transformed_with_path(
    b: &mut Batch,
    x: &Tensor,
    t: &InputTransform,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    path: ConvPath,
) -> Result<Tensor> {
    let up = t.checked_up()?;
    t.affine.flags(x)?;
    if up == 1 && t.affine.is_identity() {
        return conv2d_with_path(b, x, weight, bias, o, path);
    }
    let s = check_scaled(x, up, weight, bias, o)?;
    let out = Tensor::zeros(b.ctx(), &[s.n, s.cout, s.ho, s.wo], DType::F32)?;
    if s.n == 0 {
        return Ok(out);
    }
    let limit = b.ctx().max_binding_bytes();
    if path != ConvPath::General
        && conv_padded(b, x, Some(t), weight, bias, o, &s, &out, limit, path)?
    {
        return Ok(out);
    }
    // No padded copy: the transform as passes of its own.
    let mut y = x.clone();
    if !t.affine.is_identity() {
        y = channel_affine(b, &y, &t.affine)?;
    }
    if up == 2 {
        y = crate::resize::upsample_nearest(b, &y, 2)?;
    }
    conv2d_with_path(b, &y, weight, bias, o, path)
}

/// [`conv2d_transformed`] (or [`conv2d`] without a transform) of a feature map held in a buffer or a
/// texture. Where the texture kernels serve the conv (CPU adapters), the result is a feature-map
/// texture, which the next conv, the statistics and the residual adds read with texel fetches;
/// elsewhere it is a buffer.
pub fn conv2d_map(
    b: &mut Batch,
    x: &FeatureMap,
    transform: Option<&InputTransform>,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
) -> Result<FeatureMap> {
    let up = transform.map_or(Ok(1), |t| t.checked_up())?;
    if let FeatureMap::Buffer(t) = x {
        t.expect_dtype(DType::F32, "conv2d input")?;
    }
    if let Some(t) = transform {
        t.affine.flags_for(x.shape())?;
    }
    let s = check_dims(x.shape(), up, weight, bias, o)?;
    let texture_input_ok =
        matches!(x, FeatureMap::Buffer(_)) || transform.is_none_or(|t| t.affine.residual.is_none());
    let limit = b.ctx().max_binding_bytes();
    if s.n > 0
        && texture_input_ok
        && let Some((geo, plan)) = texture_plan(b.ctx(), &s, o, ConvPath::Auto, limit)
        && plan.chunk >= s.n
        && TextureTensor::fits(b.ctx(), [s.n, s.cout, s.ho, s.wo])
        && let Some(y) = conv_textured(b, x, transform, weight, bias, o, &s, &geo, &plan, None)?
    {
        return Ok(FeatureMap::Texture(y));
    }
    if s.n > 0
        && transform.is_none()
        && let Some(y) = texture_maps::conv_map(b, x, weight, bias, o, &s)?
    {
        return Ok(FeatureMap::Texture(y));
    }
    let x = x.to_tensor(b)?;
    Ok(FeatureMap::Buffer(match transform {
        Some(t) => conv2d_transformed(b, &x, t, weight, bias, o)?,
        None => conv2d(b, &x, weight, bias, o)?,
    }))
}

/// `act(conv(x, weight) + bias)`. `x` is `[N, C_in, H, W]`, `weight` `[C_out, C_in/groups, kh, kw]`,
/// `bias` `[C_out]`; the result is `[N, C_out, H_out, W_out]`.
pub fn conv2d(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
) -> Result<Tensor> {
    conv2d_with_path(b, x, weight, bias, o, ConvPath::Auto)
}

/// [`conv2d`] with the kernel chosen by the caller (for tests and benchmarks).
#[doc(hidden)]
pub fn conv2d_with_path(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    path: ConvPath,
) -> Result<Tensor> {
    let limit = b.ctx().max_binding_bytes();
    conv2d_impl(b, x, weight, bias, o, path, limit)
}

fn conv2d_impl(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    path: ConvPath,
    chunk_limit: u64,
) -> Result<Tensor> {
    let s = check(x, weight, bias, o)?;
    let out = Tensor::zeros(b.ctx(), &[s.n, s.cout, s.ho, s.wo], DType::F32)?;
    if s.n == 0 {
        return Ok(out);
    }
    let done = path != ConvPath::General
        && (conv_pointwise(b, x, weight, bias, o, &s, &out, path)?
            || conv_padded(b, x, None, weight, bias, o, &s, &out, chunk_limit, path)?);
    if !done {
        conv_general(b, x, weight, bias, o, &s, &out)?;
    }
    Ok(out)
}

fn conv_general(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    out: &Tensor,
) -> Result<()> {
    let k = b
        .ctx()
        .kernel("nn/conv2d.wgsl", "conv2d", &act_constant(o.activation))?;
    let total = out.numel();
    let params = Params::new()
        .u(s.cin)
        .u(s.h)
        .u(s.w)
        .u(s.cout)
        .u(s.ho)
        .u(s.wo)
        .u(s.kh)
        .u(s.kw)
        .u(o.stride.0)
        .u(o.stride.1)
        .u(o.padding.top)
        .u(o.padding.left)
        .u(s.cin / o.groups)
        .u(s.cout / o.groups)
        .u((o.mode == PadMode::Reflect) as usize)
        .u(bias.is_some() as usize)
        .u(o.activation.code() as usize)
        .u(total);
    let placeholder = b.ctx().placeholder();
    let bias = bias.unwrap_or(&placeholder);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, weight, bias, out],
        Grid::cover(total as u64, 256),
    )
}

/// Packs `weight` into blocks of `m` output channels per group, `[groups][ncob][cin_g][taps][m]`, in a
/// tensor of at least `min_len` floats (zeros past the packed weights).
fn pack_weights(
    b: &mut Batch,
    weight: &Tensor,
    groups: usize,
    m: usize,
    min_len: usize,
) -> Result<Tensor> {
    let &[cout, cin_g, kh, kw] = weight.shape() else {
        return Err(GpuError::Shape(format!(
            "conv2d weights must be 4-D, got {:?}",
            weight.shape()
        )));
    };
    let (cout_g, taps) = (cout / groups, kh * kw);
    let layout = PackLayout {
        groups,
        cout_g,
        cin_g,
        taps,
        g_stride: cout_g * cin_g * taps,
        co_stride: cin_g * taps,
        ci_stride: taps,
    };
    pack_strided(b, weight, &layout, m, min_len)
}

/// Where the weight of (group, channel within the group, input channel, tap) lies in the source.
pub(crate) struct PackLayout {
    pub groups: usize,
    pub cout_g: usize,
    pub cin_g: usize,
    pub taps: usize,
    pub g_stride: usize,
    pub co_stride: usize,
    pub ci_stride: usize,
}

/// Packs weights described by `l` into `[groups][ncob][cin_g][taps][m]`, zero-filling channels past
/// each group's end.
pub(crate) fn pack_strided(
    b: &mut Batch,
    weight: &Tensor,
    l: &PackLayout,
    m: usize,
    min_len: usize,
) -> Result<Tensor> {
    let ncob = l.cout_g.div_ceil(m);
    let len = l.groups * ncob * m * l.cin_g * l.taps;
    let packed = Tensor::zeros(b.ctx(), &[len.max(min_len)], DType::F32)?;
    let k = b.ctx().kernel("nn/conv2d_pack.wgsl", "pack", &[])?;
    let params = Params::new()
        .u(l.cout_g)
        .u(l.cin_g)
        .u(l.taps)
        .u(m)
        .u(ncob)
        .u(len / m)
        .u(l.g_stride)
        .u(l.co_stride)
        .u(l.ci_stride);
    b.dispatch(
        &k,
        params.bytes(),
        &[weight, &packed],
        Grid::cover((len / m) as u64, 256),
    )?;
    Ok(packed)
}

/// Workgroups for `n` images of `items` invocations × `nblk` channel blocks, as `conv_work` in
/// shaders/nn/common/conv_work.wgsl splits them.
pub(crate) fn work_groups(n: usize, items: usize, nblk: usize) -> u64 {
    let span = items.clamp(1, TILE_WG);
    (n * items.div_ceil(TILE_WG) * nblk.div_ceil(TILE_WG / span)) as u64
}

/// Whether a 1×1 kernel takes the conv: stride 1, unpadded, planes of a multiple of 4 pixels and at
/// least 3 output channels per group.
fn is_pointwise(s: &Shape, o: &Conv2dOptions) -> bool {
    (s.kh, s.kw) == (1, 1)
        && o.stride == (1, 1)
        && o.padding == Padding::default()
        && (s.h * s.w).is_multiple_of(4)
        && s.cout / o.groups > 2
}

/// Whether the conv is 3×3 depthwise: one input channel per output channel.
fn is_depthwise3x3(s: &Shape, o: &Conv2dOptions) -> bool {
    (s.kh, s.kw) == (3, 3) && s.cout == o.groups && s.cin == o.groups
}

/// Records a 1×1 kernel; `Ok(false)` when the case is not a stride-1 unpadded 1×1 convolution on
/// planes of a multiple of 4 pixels with at least 3 output channels per group, or the packed weights
/// would not fit a binding. On CPU adapters (subgroups of 8 sharing a channel block) the kernels with
/// 32 output channels per invocation that share each input channel's weights by subgroup broadcast:
/// from textures where the rows are whole texels, else reading the input in place.
#[allow(clippy::too_many_arguments)]
fn conv_pointwise(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    out: &Tensor,
    path: ConvPath,
) -> Result<bool> {
    if !is_pointwise(s, o) {
        return Ok(false);
    }
    let (cin_g, cout_g) = (s.cin / o.groups, s.cout / o.groups);
    let hw = s.h * s.w;
    let items = hw.div_ceil(POINTWISE_P);
    let subgroup = uses_subgroups(b.ctx(), path, items);
    if pointwise_on_textures(b.ctx(), path, s, o) {
        let x = FeatureMap::Buffer(x.clone());
        conv_pointwise_texture(b, &x, weight, bias, o, s, PointwiseOut::Buffer(out))?;
        return Ok(true);
    }
    let m = if subgroup {
        POINTWISE_TEXTURE_M
    } else {
        POINTWISE_M
    };
    let ncob = cout_g.div_ceil(m);
    let nblk = o.groups * ncob;
    if (nblk * m * cin_g * 4) as u64 > b.ctx().max_binding_bytes() {
        return Ok(false);
    }
    let key = format!("conv pack: m {m}, groups {}", o.groups);
    let packed = weight.derived(b, &key, |b| pack_weights(b, weight, o.groups, m, 0))?;
    let act = act_constant(o.activation);
    let k = if subgroup {
        b.ctx()
            .kernel("nn/conv2d_1x1_subgroup.wgsl", "conv1x1_subgroup", &act)?
    } else {
        b.ctx().kernel("nn/conv2d_1x1.wgsl", "conv1x1", &act)?
    };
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
        .u(o.activation.code() as usize);
    let placeholder = b.ctx().placeholder();
    let bias = bias.unwrap_or(&placeholder);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, &packed, bias, out],
        Grid::linear(work_groups(s.n, items, nblk)),
    )?;
    Ok(true)
}

/// Copies images `n0..n0 + count` of `x` into `dst`, `[count, C, hp, wp]`, with `pad` on the sides (zero
/// or reflected) and zeros past the padded extent.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pad_images(
    b: &mut Batch,
    x: &Tensor,
    transform: Option<&InputTransform>,
    dst: &Tensor,
    n0: usize,
    count: usize,
    pad: Padding,
    mode: PadMode,
) -> Result<()> {
    let (&[_, c, hs, ws], &[_, _, hp, wp]) = (x.shape(), dst.shape()) else {
        return Err(GpuError::Shape(format!(
            "padding needs NCHW tensors, got {:?} and {:?}",
            x.shape(),
            dst.shape()
        )));
    };
    let up = transform.map_or(1, |t| t.up());
    let pass = PadPass {
        c,
        h: hs * up,
        w: ws * up,
        hp,
        wp,
        n0,
        count,
        pad,
        mode,
    };
    if let Some(t) = transform {
        return pad_transformed(b, x, t, Binding::Tensor(dst), &pass);
    }
    let k = b.ctx().kernel("nn/conv2d_pad.wgsl", "pad", &[])?;
    b.dispatch(
        &k,
        pass.params(PAD_ROW_ELEMENTS).bytes(),
        &[x, dst],
        Grid::cover(pass.invocations(PAD_ROW_ELEMENTS) as u64, 256),
    )
}

/// One padding pass: images `n0 .. n0 + count` of `c` channels, `h × w` after any upsampling, into
/// planes of `hp × wp` with `pad` on the sides.
struct PadPass {
    c: usize,
    h: usize,
    w: usize,
    hp: usize,
    wp: usize,
    n0: usize,
    count: usize,
    pad: Padding,
    mode: PadMode,
}

impl PadPass {
    /// The pass that pads images `n0 .. n0 + count` of the input of conv `s`, `o` into planes of
    /// `hp × wp`.
    fn for_conv(
        s: &Shape,
        o: &Conv2dOptions,
        hp: usize,
        wp: usize,
        n0: usize,
        count: usize,
    ) -> Self {
        Self {
            c: s.cin,
            h: s.h,
            w: s.w,
            hp,
            wp,
            n0,
            count,
            pad: o.padding,
            mode: o.mode,
        }
    }
}

/// Elements of a padded row per invocation of the buffer-input padding kernels.
const PAD_ROW_ELEMENTS: usize = 8;
/// The same for the feature-map-input padding kernel (`conv2d_pad_from_texture.wgsl`).
const PAD_FROM_TEXTURE_ELEMENTS: usize = 16;

impl PadPass {
    /// One invocation per `per` elements of a padded row.
    fn invocations(&self, per: usize) -> usize {
        self.count * self.c * self.hp * self.wp.div_ceil(per)
    }

    /// The parameter words every padding kernel starts with, for kernels that take `per` elements of
    /// a padded row per invocation.
    fn params(&self, per: usize) -> Params {
        let p = self.pad;
        Params::new()
            .u(self.c)
            .u(self.h)
            .u(self.w)
            .u(self.hp)
            .u(self.wp)
            .u(p.top)
            .u(p.left)
            .u(self.h + p.top + p.bottom)
            .u(self.w + p.left + p.right)
            .u((self.mode == PadMode::Reflect) as usize)
            .u(self.n0)
            .u(self.invocations(per))
    }
}

/// [`pad_images`] writing `T(x)` (see [`InputTransform`]) into `dst`: a padded buffer, or the
/// padded texture of the CPU-adapter kernels (`conv2d_pad_texture.wgsl`).
fn pad_transformed(
    b: &mut Batch,
    x: &Tensor,
    t: &InputTransform,
    dst: Binding,
    pass: &PadPass,
) -> Result<()> {
    let flags = t.affine.flags(x)?;
    let act = [("ACT", t.affine.act.code() as f64)];
    let k = match dst {
        Binding::Texture(_) => b
            .ctx()
            .kernel("nn/conv2d_pad_texture.wgsl", "pad_texture", &act)?,
        _ => b
            .ctx()
            .kernel("nn/conv2d_pad_transform.wgsl", "pad_transform", &act)?,
    };
    let params = pass
        .params(PAD_ROW_ELEMENTS)
        .u(t.up().trailing_zeros() as usize)
        .u(flags as usize)
        .u(t.affine.act.code() as usize)
        .f(t.affine.eps);
    let placeholder = b.ctx().placeholder();
    let [m, v, s, sh, r] = t.affine.bindings(&placeholder).map(Binding::Tensor);
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &[Binding::Tensor(x), m, v, s, sh, dst, r],
        Grid::cover(pass.invocations(PAD_ROW_ELEMENTS) as u64, 256),
    )
}

/// The kernels that run on a pre-padded copy of the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Padded {
    /// 3×3, stride 1, no groups: 8 channels × 2 rows × 8 pixels per invocation, vec4 loads.
    Tiled3x3,
    /// Any kernel, stride and groups: 16 channels of a group × 8 pixels per invocation.
    Blocked,
    /// 9×9, stride 1, at least 3 output channels per group (the style networks' image convs): 8
    /// channels × 16 pixels, or 4 × 32 for at most 4 channels, per invocation, the input row window
    /// reused for all kernel columns.
    Row9,
    /// At most two output channels per group (depthwise included): one channel × 8 pixels.
    PerChannel,
}

impl Padded {
    fn pick(s: &Shape, o: &Conv2dOptions) -> Self {
        if s.kh == 3 && s.kw == 3 && o.stride == (1, 1) && o.groups == 1 {
            Padded::Tiled3x3
        } else if s.cout / o.groups <= 2 {
            // Blocks of 16 channels would be mostly zeros.
            Padded::PerChannel
        } else if s.kh == 9 && s.kw == 9 && o.stride == (1, 1) {
            Padded::Row9
        } else {
            Padded::Blocked
        }
    }
}

/// Sizes of the padded copy and of the work split.
struct Geometry {
    /// Rows and columns allocated per padded channel plane.
    hp: usize,
    wp: usize,
    /// Blocks of 8 output pixels per row.
    xb: usize,
    /// Invocations per (image, channel block).
    items: usize,
}

/// (output channels, pixels) per invocation of the 9×9 row kernel for `cout_g` channels.
fn row9_block(cout_g: usize) -> (usize, usize) {
    if cout_g <= 4 { (4, 32) } else { (8, 16) }
}

impl Geometry {
    fn new(kind: Padded, s: &Shape, o: &Conv2dOptions) -> Self {
        let pixels = match kind {
            Padded::Row9 => row9_block(s.cout / o.groups).1,
            _ => TILE_P,
        };
        let xb = s.wo.div_ceil(pixels);
        let p = o.padding;
        match kind {
            Padded::Tiled3x3 => {
                // Every invocation reads rows oy0..oy0+R+1 and vec4 columns 2xb..2xb+2; allocating
                // them all keeps the inner loop free of bounds checks.
                let rows_b = s.ho.div_ceil(TILE_R);
                Self {
                    hp: rows_b * TILE_R + 2,
                    wp: xb * TILE_P + 4,
                    xb,
                    items: rows_b * xb,
                }
            }
            Padded::Blocked | Padded::Row9 | Padded::PerChannel => Self {
                hp: s.h + p.top + p.bottom,
                wp: (s.w + p.left + p.right).max((xb * pixels - 1) * o.stride.1 + s.kw),
                xb,
                items: s.ho * xb,
            },
        }
    }
}

/// Whether the subgroup variants serve this conv: they share weights by broadcast, so every subgroup
/// must work on one channel block (conv_work gives each block min(items, 64) consecutive lanes). Only
/// CPU adapters gain from it (GPUs load uniform weights once per subgroup anyway).
fn uses_subgroups(ctx: &stylos_gpu::GpuContext, path: ConvPath, items: usize) -> bool {
    let caps = &ctx.caps;
    matches!(path, ConvPath::Auto | ConvPath::Buffers)
        && caps.subgroups
        && caps.subgroup_min_size >= 8
        && ctx.is_cpu()
        && subgroups_align(items)
}

/// Output channels per invocation of the padded-input kernel `kind`.
fn block_channels(kind: Padded, cout_g: usize) -> usize {
    match kind {
        Padded::Tiled3x3 => TILE_M,
        Padded::Blocked => BLOCKED_M,
        Padded::Row9 => row9_block(cout_g).0,
        Padded::PerChannel => 1,
    }
}

/// Images per padded copy within the binding limit, or `None` when one padded image or the
/// repacked weights would not fit a binding.
fn padded_chunk(
    ctx: &stylos_gpu::GpuContext,
    kind: Padded,
    s: &Shape,
    o: &Conv2dOptions,
    geo: &Geometry,
    chunk_limit: u64,
) -> Option<usize> {
    let (cin_g, cout_g) = (s.cin / o.groups, s.cout / o.groups);
    let m = block_channels(kind, cout_g);
    let packed_len = o.groups * cout_g.div_ceil(m) * m * cin_g * s.kh * s.kw;
    let per_image = (s.cin * geo.hp * geo.wp * 4) as u64;
    let limit = chunk_limit.min(ctx.max_binding_bytes());
    if per_image > limit || (packed_len * 4) as u64 > limit {
        return None;
    }
    Some(((limit / per_image) as usize).min(s.n))
}

/// The texture kernels' plan for this conv, where they serve it: CPU adapters read the padded input
/// from a texture and the weights from a uniform block where both fit (see tools/gen_conv_texture.py),
/// and write the output to a feature-map texture.
fn texture_plan(
    ctx: &stylos_gpu::GpuContext,
    s: &Shape,
    o: &Conv2dOptions,
    path: ConvPath,
    chunk_limit: u64,
) -> Option<(Geometry, TexturePlan)> {
    let kind = Padded::pick(s, o);
    let geo = Geometry::new(kind, s, o);
    let eligible = path == ConvPath::Auto
        && uses_subgroups(ctx, path, geo.items)
        && (matches!(kind, Padded::Tiled3x3 | Padded::Row9) || is_stride2_3x3(kind, s, o));
    if !eligible {
        return None;
    }
    let chunk = padded_chunk(ctx, kind, s, o, &geo, chunk_limit)?;
    let cout_g = s.cout / o.groups;
    let m = block_channels(kind, cout_g);
    let nblk = o.groups * cout_g.div_ceil(m);
    let window = weight_window(ctx, kind, m * (s.cin / o.groups) * s.kh * s.kw, nblk)?;
    let max_3d = ctx.limits.max_texture_dimension_3d as usize;
    let fits = geo.wp.div_ceil(4) + 4 <= max_3d
        && geo.hp <= max_3d
        && s.cin <= max_3d
        && TextureTensor::fits(ctx, [1, s.cout, s.ho, s.wo]);
    if !fits {
        return None;
    }
    let chunk = chunk.min(max_3d / s.cin).min(max_3d / s.cout).max(1);
    Some((
        geo,
        TexturePlan {
            kind,
            chunk,
            m,
            window,
        },
    ))
}

/// Records a kernel that reads a padded copy of the input; `Ok(false)` when one padded image or the
/// repacked weights would not fit a binding (the caller then takes the general path).
#[allow(clippy::too_many_arguments)]
fn conv_padded(
    b: &mut Batch,
    x: &Tensor,
    transform: Option<&InputTransform>,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    out: &Tensor,
    chunk_limit: u64,
    path: ConvPath,
) -> Result<bool> {
    let ctx = b.ctx();
    if let Some((geo, plan)) = texture_plan(ctx, s, o, path, chunk_limit) {
        let x = FeatureMap::Buffer(x.clone());
        conv_textured(b, &x, transform, weight, bias, o, s, &geo, &plan, Some(out))?;
        return Ok(true);
    }
    let kind = Padded::pick(s, o);
    let mut geo = Geometry::new(kind, s, o);
    // A 3×3 depthwise conv of stride 1 or 2 takes the kernel that loads whole vec4s of padded rows,
    // so its rows are a whole number of them and reach every invocation's window.
    let dw3x3 =
        kind == Padded::PerChannel && is_depthwise3x3(s, o) && matches!(o.stride, (1, 1) | (2, 2));
    if dw3x3 {
        geo.wp = geo.wp.max(8 * geo.xb * o.stride.1 + 4).next_multiple_of(4);
    }
    let subgroup = uses_subgroups(ctx, path, geo.items);
    let Some(mut chunk) = padded_chunk(ctx, kind, s, o, &geo, chunk_limit) else {
        return Ok(false);
    };
    // On CPU adapters the depthwise 3×3 kernel reads its padded input from a texture (gathers, where
    // storage loads run lane by lane).
    let max_3d = ctx.limits.max_texture_dimension_3d as usize;
    let dw_texture = dw3x3
        && path == ConvPath::Auto
        && ctx.is_cpu()
        && geo.wp / 4 <= max_3d
        && geo.hp <= max_3d
        && s.cin <= max_3d;
    if dw_texture {
        chunk = chunk.min(max_3d / s.cin).max(1);
    }
    let (cin_g, cout_g) = (s.cin / o.groups, s.cout / o.groups);
    let m = block_channels(kind, cout_g);
    let ncob = cout_g.div_ceil(m);
    let nblk = o.groups * ncob;

    let packed = if kind == Padded::PerChannel {
        weight.clone()
    } else {
        let key = format!("conv pack: m {m}, groups {}", o.groups);
        weight.derived(b, &key, |b| pack_weights(b, weight, o.groups, m, 0))?
    };

    let act = act_constant(o.activation);
    let conv = match kind {
        Padded::Tiled3x3 if subgroup => {
            ctx.kernel("nn/conv2d_3x3_subgroup.wgsl", "conv3x3_subgroup", &act)?
        }
        Padded::Tiled3x3 => ctx.kernel("nn/conv2d_3x3.wgsl", "conv3x3", &act)?,
        Padded::Blocked => ctx.kernel("nn/conv2d_blocked.wgsl", "conv_blocked", &act)?,
        Padded::Row9 => {
            let m = row9_block(cout_g).0;
            let (file, entry) = if subgroup {
                (
                    "nn/conv2d_row9_subgroup.wgsl",
                    format!("conv_row9_m{m}_subgroup"),
                )
            } else {
                ("nn/conv2d_row9.wgsl", format!("conv_row9_m{m}"))
            };
            ctx.kernel(file, &entry, &act)?
        }
        Padded::PerChannel if dw3x3 => ctx.kernel(
            if dw_texture {
                "nn/conv2d_dw3x3_texture.wgsl"
            } else {
                "nn/conv2d_dw3x3.wgsl"
            },
            &format!("conv_dw3x3_s{}", o.stride.0),
            &act,
        )?,
        Padded::PerChannel => ctx.kernel("nn/conv2d_dw.wgsl", "conv_dw", &act)?,
    };
    let placeholder = ctx.placeholder();
    let bias_t = bias.unwrap_or(&placeholder);
    let has_bias = bias.is_some() as usize;
    let act = o.activation.code() as usize;
    let (padded, padded_texture) = if dw_texture {
        let t = padded_texture(ctx, geo.wp, geo.hp, chunk * s.cin);
        (placeholder.clone(), Some(t))
    } else {
        let t = Tensor::zeros(ctx, &[chunk, s.cin, geo.hp, geo.wp], DType::F32)?;
        (t, None)
    };
    let mut n0 = 0;
    while n0 < s.n {
        let nc = chunk.min(s.n - n0);
        match &padded_texture {
            Some(t) => {
                let pass = PadPass::for_conv(s, o, geo.hp, geo.wp, n0, nc);
                let identity = InputTransform::default();
                let t_in = transform.unwrap_or(&identity);
                pad_transformed(b, x, t_in, Binding::Texture(&t.view), &pass)?;
            }
            None => pad_images(b, x, transform, &padded, n0, nc, o.padding, o.mode)?,
        }
        let params = match kind {
            Padded::PerChannel => Params::new()
                .u(s.cin)
                .u(cin_g)
                .u(s.cout)
                .u(cout_g)
                .u(s.ho)
                .u(s.wo)
                .u(geo.hp)
                .u(geo.wp)
                .u(s.kh)
                .u(s.kw)
                .u(o.stride.0)
                .u(o.stride.1)
                .u(geo.xb)
                .u(nc)
                .u(n0)
                .u(has_bias)
                .u(act),
            _ => {
                let pass = ConvPass {
                    n0,
                    nc,
                    ncob,
                    cob0: 0,
                    blocks: nblk,
                };
                padded_conv_params(kind, s, o, &geo, geo.wp, &pass, bias.is_some())
            }
        };
        let groups = work_groups(nc, geo.items, nblk);
        let input = match &padded_texture {
            Some(t) => Binding::Texture(&t.view),
            None => Binding::Tensor(&padded),
        };
        b.dispatch_bindings(
            &conv,
            params.bytes(),
            &[
                input,
                Binding::Tensor(&packed),
                Binding::Tensor(bias_t),
                Binding::Tensor(out),
            ],
            Grid::linear(groups),
        )?;
        n0 += nc;
    }
    Ok(true)
}

/// The images and channel blocks one dispatch of a padded-input kernel covers: images `n0 .. n0 + nc`,
/// blocks `cob0 .. cob0 + blocks` of the `ncob` per group.
struct ConvPass {
    n0: usize,
    nc: usize,
    ncob: usize,
    cob0: usize,
    blocks: usize,
}

/// The parameter block of the tiled 3×3, blocked and 9×9 kernels, storage or texture (`wp` is the
/// padded row the kernel reads, in elements).
fn padded_conv_params(
    kind: Padded,
    s: &Shape,
    o: &Conv2dOptions,
    geo: &Geometry,
    wp: usize,
    pass: &ConvPass,
    has_bias: bool,
) -> Params {
    let act = o.activation.code() as usize;
    match kind {
        Padded::Tiled3x3 => Params::new()
            .u(s.cin)
            .u(s.cout)
            .u(s.ho)
            .u(s.wo)
            .u(geo.hp)
            .u(wp / 4)
            .u(pass.blocks)
            .u(geo.xb)
            .u(s.ho.div_ceil(TILE_R))
            .u(pass.nc)
            .u(pass.n0)
            .u(has_bias as usize)
            .u(act)
            .u(pass.cob0),
        _ => Params::new()
            .u(s.cin)
            .u(s.cin / o.groups)
            .u(s.cout)
            .u(s.cout / o.groups)
            .u(s.ho)
            .u(s.wo)
            .u(geo.hp)
            .u(wp)
            .u(s.kh)
            .u(s.kw)
            .u(o.stride.0)
            .u(o.stride.1)
            .u(pass.ncob)
            .u(pass.blocks)
            .u(geo.xb)
            .u(pass.nc)
            .u(pass.n0)
            .u(has_bias as usize)
            .u(act)
            .u(pass.cob0),
    }
}

/// How many channel blocks of `block_len` packed weights one uniform binding of the texture kernels
/// holds: all `nblk` where they fit, else the most whose bytes are a multiple of the adapter's
/// uniform offset alignment (windows bound one after another). `None`: no window fits.
fn weight_window(
    ctx: &stylos_gpu::GpuContext,
    kind: Padded,
    block_len: usize,
    nblk: usize,
) -> Option<usize> {
    if block_len * nblk <= UNIFORM_WEIGHTS {
        return Some(nblk);
    }
    // The 9×9 kernels take their block from conv_work directly (and never need more than one).
    if kind == Padded::Row9 {
        return None;
    }
    let align = ctx.limits.min_uniform_buffer_offset_alignment as usize;
    (1..=UNIFORM_WEIGHTS / block_len)
        .rev()
        .find(|w| (w * block_len * 4).is_multiple_of(align))
}

/// What [`conv_textured`] runs: the kernel, images per pass, channels per block and channel blocks
/// per weight window.
struct TexturePlan {
    kind: Padded,
    chunk: usize,
    m: usize,
    window: usize,
}

/// Whether a blocked-kernel conv is the 3×3 stride-2 case that has a texture kernel.
fn is_stride2_3x3(kind: Padded, s: &Shape, o: &Conv2dOptions) -> bool {
    kind == Padded::Blocked && s.kh == 3 && s.kw == 3 && o.stride == (2, 2) && o.groups == 1
}

/// A texture for the padded input of `planes` image-channels, written by the padding pass and read
/// by the conv: texel (x4, y, plane) holds padded columns 4·x4 .. 4·x4 + 3 of row y.
fn padded_texture(
    ctx: &stylos_gpu::GpuContext,
    wp: usize,
    hp: usize,
    planes: usize,
) -> std::sync::Arc<stylos_gpu::PooledTexture> {
    ctx.texture_3d([wp.div_ceil(4) as u32, hp as u32, planes as u32])
}

/// Packed taps per (output, input) channel pair of the upsampling entries (see [`up2_folded_weights`]).
const UP2_TAPS: usize = 16;

/// Planes the fused kernels' uniform block of input factors holds (16 KiB of vec4s).
pub(crate) const FUSED_PLANES: usize = 1024;

/// A fused texture kernel: its file and entry point, output channels per block, packed taps per
/// (output, input) channel pair (9 for 3×3, 81 for 9×9, 16 for the upsampling entries, whose taps
/// are folded by [`up2_folded_weights`]), and the output rows and columns of an invocation where they
/// are not the padded kernel's.
struct FusedKernel {
    file: &'static str,
    entry: String,
    m: usize,
    taps: usize,
    split: Option<(usize, usize)>,
}

/// Invocations per (image, channel block) of a fused entry that computes `rows` × `pixels` outputs,
/// and its blocks per row.
fn fused_items(s: &Shape, rows: usize, pixels: usize) -> (usize, usize) {
    let xb = s.wo.div_ceil(pixels);
    (s.ho.div_ceil(rows) * xb, xb)
}

/// Whether a split into `items` invocations per channel block keeps every subgroup on one block
/// (see [`uses_subgroups`]).
fn subgroups_align(items: usize) -> bool {
    items.min(TILE_WG).is_multiple_of(8)
}

/// The fused texture kernel that reads this conv's window straight from a feature-map texture
/// (nn/common/conv_window.part.wgsl), where there is one: 3×3 stride 1 (input upsampled or not) and
/// stride 2 with pad 1, 9×9 with pad 4, zero or reflect. A 3×3 layer of 16 or more channels and an even
/// number of inputs takes a wide entry (16 per block, so each fetched window feeds twice the
/// multiply-adds) when its weight windows fit. A 3×3 layer on an input upsampled ×2 with an even number
/// of inputs takes an upsampling entry (conv3x3_up2_m8x4, or _m8 on narrow maps), which reads the
/// low-resolution map with the 3×3 taps folded into 2×2 per output parity: 16 multiply-adds per four
/// outputs instead of 36. 8 channels and 16 output columns per invocation ran as fast as 16 × 8 on
/// the transformer's layers.
fn fused_kernel(
    ctx: &stylos_gpu::GpuContext,
    kind: Padded,
    s: &Shape,
    o: &Conv2dOptions,
    up: usize,
    m: usize,
) -> Option<FusedKernel> {
    let pad = o.padding;
    let uniform = |p: usize| pad == Padding::uniform(p);
    let planes_fit = s.n * s.cin <= FUSED_PLANES;
    let cout_g = s.cout / o.groups;
    let kernel = |file, entry: String, m, taps| FusedKernel {
        file,
        entry,
        m,
        taps,
        split: None,
    };
    let fits = |m: usize, taps: usize| {
        weight_window(ctx, kind, m * s.cin * taps, cout_g.div_ceil(m)).is_some()
    };
    let file = "nn/conv2d_3x3_fused.wgsl";
    match kind {
        // The upsampling and wide entries take two input channels per loop iteration.
        Padded::Tiled3x3
            if uniform(1)
                && planes_fit
                && up == 2
                && s.cin.is_multiple_of(2)
                && fits(TILE_M, UP2_TAPS) =>
        {
            // Four output texels per invocation where the narrower split keeps every subgroup on
            // one channel block (see uses_subgroups), else two.
            let split = (TILE_R, 2 * TILE_P);
            Some(if subgroups_align(fused_items(s, split.0, split.1).0) {
                FusedKernel {
                    split: Some(split),
                    ..kernel(file, "conv3x3_up2_m8x4_fused".into(), TILE_M, UP2_TAPS)
                }
            } else {
                kernel(file, "conv3x3_up2_m8_fused".into(), TILE_M, UP2_TAPS)
            })
        }
        Padded::Tiled3x3 if uniform(1) && planes_fit => Some(
            if cout_g >= WIDE_M && s.cin.is_multiple_of(2) && fits(WIDE_M, 9) {
                kernel(file, format!("conv3x3_m{WIDE_M}_fused"), WIDE_M, 9)
            } else {
                kernel(file, "conv3x3_fused".into(), m, 9)
            },
        ),
        // Two output rows per invocation where that split keeps subgroups on one block.
        Padded::Blocked if uniform(1) && up == 1 && planes_fit => {
            let file = "nn/conv2d_s2_fused.wgsl";
            Some(if subgroups_align(fused_items(s, 2, TILE_P).0) {
                FusedKernel {
                    split: Some((2, TILE_P)),
                    ..kernel(file, "conv_s2_r2_fused".into(), m, 9)
                }
            } else {
                kernel(file, "conv_s2_fused".into(), m, 9)
            })
        }
        // Three channels (an RGB output) take the 4-channel entry without its unused fourth.
        Padded::Row9 if uniform(4) && up == 1 && planes_fit => Some(kernel(
            "nn/conv2d_row9_fused.wgsl",
            match cout_g {
                3 => "conv_row9_m3_fused".into(),
                _ => format!("conv_row9_m{}_fused", row9_block(cout_g).0),
            },
            m,
            81,
        )),
        _ => None,
    }
}

/// 3×3 weights `[cout, cin, 3, 3]` folded for an input upsampled ×2: `[cout, cin, 4, 4]`, tap
/// ((py·2 + dy)·2 + px)·2 + dx the sum of the 3×3 taps that read low-resolution row i + py − 1 + dy and
/// column c + px − 1 + dx for the output of parity (py, px) (nn/conv2d_pack.wgsl, up2_taps).
fn up2_folded_weights(b: &mut Batch, weight: &Tensor) -> Result<Tensor> {
    let &[cout, cin, 3, 3] = weight.shape() else {
        return Err(GpuError::Shape(format!(
            "folding for an upsampled input takes 3x3 weights, got {:?}",
            weight.shape()
        )));
    };
    let total = cout * cin * UP2_TAPS;
    let folded = Tensor::zeros(b.ctx(), &[cout, cin, 4, 4], DType::F32)?;
    let k = b.ctx().kernel("nn/conv2d_pack.wgsl", "up2_taps", &[])?;
    let params = Params::new()
        .u(0)
        .u(0)
        .u(0)
        .u(0)
        .u(0)
        .u(total)
        .u(0)
        .u(0)
        .u(0);
    b.dispatch(
        &k,
        params.bytes(),
        &[weight, &folded],
        Grid::cover(total as u64, 256),
    )?;
    Ok(folded)
}

/// (m, a, b, 0) per input plane of the transform `t` for the fused kernels, in a tensor that binds as
/// their uniform block.
pub(crate) fn input_factors(b: &mut Batch, t: &ChannelAffine, shape: &[usize]) -> Result<Tensor> {
    let flags = t.flags_for(shape)?;
    let (c, planes) = (shape[1], shape[0] * shape[1]);
    let out = Tensor::zeros(b.ctx(), &[FUSED_PLANES, 4], DType::F32)?;
    let k = b
        .ctx()
        .kernel("nn/conv_input_factors.wgsl", "input_factors", &[])?;
    let params = Params::new().u(c).u(planes).u(flags as usize).f(t.eps);
    let placeholder = b.ctx().placeholder();
    let [m, v, s, sh, _] = t.bindings(&placeholder);
    b.dispatch(
        &k,
        params.bytes(),
        &[&out, m, v, s, sh],
        Grid::cover(planes as u64, 64),
    )?;
    Ok(out)
}

/// [`conv_padded`] for CPU adapters: the padded copy goes to a texture and the packed weights to a
/// uniform block, so the conv's loads are gathers instead of one-lane-at-a-time storage loads, and the
/// output goes to a feature-map texture per chunk of images. With `out`, each chunk is copied into it
/// (`Ok(None)`); without, the conv must take one chunk and its texture is returned.
#[allow(clippy::too_many_arguments)]
fn conv_textured(
    b: &mut Batch,
    x: &FeatureMap,
    transform: Option<&InputTransform>,
    weight: &Tensor,
    bias: Option<&Tensor>,
    o: &Conv2dOptions,
    s: &Shape,
    geo: &Geometry,
    plan: &TexturePlan,
    out: Option<&Tensor>,
) -> Result<Option<TextureTensor>> {
    let ctx = b.ctx();
    let &TexturePlan {
        kind,
        chunk,
        m,
        window,
    } = plan;
    if out.is_none() && chunk < s.n {
        return Err(GpuError::Shape(format!(
            "a conv of {} images into one feature-map texture takes {chunk} at a time",
            s.n
        )));
    }
    let cout_g = s.cout / o.groups;
    // The texture kernels read whole texels, so rows are a whole number of them; the stride-2
    // kernel reads 20 columns from 16 per block of 8 outputs.
    let wp = if kind == Padded::Blocked {
        geo.wp.max(16 * geo.xb + 4)
    } else {
        geo.wp
    }
    .next_multiple_of(4);
    let identity = InputTransform::default();
    let t = transform.unwrap_or(&identity);
    // A buffer whose rows copy straight into a feature-map texture (a memcpy on CPU drivers) is
    // read from such a copy, instead of by a padding pass of lane-by-lane storage loads.
    let staged = match x {
        FeatureMap::Buffer(xb)
            if t.affine.residual.is_none()
                && rows_copy_into_texture(s.w)
                && TextureTensor::fits(ctx, [s.n, s.cin, s.h, s.w]) =>
        {
            Some(FeatureMap::Texture(texture_from_tensor(b, xb)?))
        }
        _ => None,
    };
    let x = staged.as_ref().unwrap_or(x);
    // A staged input takes the padded-copy kernels: a padding pass from a texture costs less than
    // the fused window's per-texel transform and edge selects on the wide 9×9 input rows.
    let fused = match x {
        FeatureMap::Texture(x) if t.affine.residual.is_none() && staged.is_none() => {
            fused_kernel(ctx, kind, s, o, t.up(), m).map(|kernel| (x, kernel))
        }
        _ => None,
    };
    // The wide and upsampling fused entries pack their own channel blocks and taps, with their own
    // weight window.
    let taps = fused.as_ref().map_or(s.kh * s.kw, |(_, k)| k.taps);
    // A fused entry with more outputs per invocation splits the work into fewer items.
    let wide_geo;
    let geo = match fused.as_ref().and_then(|(_, k)| k.split) {
        Some((rows, pixels)) => {
            let (items, xb) = fused_items(s, rows, pixels);
            wide_geo = Geometry { xb, items, ..*geo };
            &wide_geo
        }
        None => geo,
    };
    let (m, window) = match &fused {
        Some((_, k)) if k.m != m || k.taps != s.kh * s.kw => {
            let nblk = o.groups * cout_g.div_ceil(k.m);
            let len = k.m * (s.cin / o.groups) * k.taps;
            (k.m, weight_window(ctx, kind, len, nblk).unwrap_or(1))
        }
        _ => (m, window),
    };
    // Every window binds a whole uniform block, so the weights have one block of slack past the end.
    let ncob = cout_g.div_ceil(m);
    let nblk = o.groups * ncob;
    let block_len = m * (s.cin / o.groups) * taps;
    let uniform_len = if window >= nblk {
        UNIFORM_WEIGHTS
    } else {
        nblk * block_len + UNIFORM_WEIGHTS
    };
    // Model weights are constant: their packing is made once per layout and kept.
    let key = format!(
        "conv uniform pack: m {m}, taps {taps}, groups {}, len {uniform_len}",
        o.groups
    );
    let uniform = weight.derived(b, &key, |b| {
        if taps == UP2_TAPS {
            let folded = up2_folded_weights(b, weight)?;
            pack_weights(b, &folded, o.groups, m, uniform_len)
        } else {
            pack_weights(b, weight, o.groups, m, uniform_len)
        }
    })?;
    let act = act_constant(o.activation);
    // A fused kernel reads the feature map itself, all images at once, with its window's geometry and
    // input factors bound after the output; the others read a padded copy made per chunk of images.
    let (conv, window_bindings, source, chunk) = match fused {
        Some((x, FusedKernel { file, entry, .. })) => {
            // The right edge falls on a texel boundary (see conv_window.part.wgsl).
            let aligned = t.up() == 1 && s.w.is_multiple_of(4) && s.w >= 8;
            let constants = [
                act[0],
                ("ACT_IN", t.affine.act.code() as f64),
                ("UP", t.up().trailing_zeros() as f64),
                ("ALIGNED", aligned as u8 as f64),
            ];
            let factors = input_factors(b, &t.affine, x.shape())?;
            let geometry = Params::new()
                .u(s.h)
                .u(s.w)
                .u(x.shape()[3].div_ceil(4))
                .u((o.mode == PadMode::Reflect) as usize)
                .u(o.padding.top)
                .u(o.padding.left)
                .u(0)
                .u(0);
            let geometry = Tensor::from_u32(ctx, &[8], bytemuck::cast_slice(geometry.bytes()))?;
            (
                ctx.kernel(file, &entry, &constants)?,
                Some((geometry, factors)),
                ConvSource::FeatureMap(x),
                s.n,
            )
        }
        None => {
            let conv = match kind {
                Padded::Tiled3x3 => {
                    ctx.kernel("nn/conv2d_3x3_texture.wgsl", "conv3x3_texture", &act)?
                }
                Padded::Blocked => {
                    ctx.kernel("nn/conv2d_s2_texture.wgsl", "conv_s2_texture", &act)?
                }
                _ => ctx.kernel(
                    "nn/conv2d_row9_texture.wgsl",
                    &format!("conv_row9_m{}_texture", row9_block(cout_g).0),
                    &act,
                )?,
            };
            let padded = padded_texture(ctx, wp, geo.hp, chunk * s.cin);
            (conv, None, ConvSource::Padded(padded), chunk)
        }
    };
    let placeholder = ctx.placeholder();
    let bias_t = bias.unwrap_or(&placeholder);
    let mut last = None;
    let mut n0 = 0;
    while n0 < s.n {
        let nc = chunk.min(s.n - n0);
        let input = match &source {
            ConvSource::FeatureMap(x) => x.view(),
            ConvSource::Padded(padded) => {
                let pass = PadPass::for_conv(s, o, geo.hp, wp, n0, nc);
                match x {
                    FeatureMap::Buffer(x) => {
                        pad_transformed(b, x, t, Binding::Texture(&padded.view), &pass)?
                    }
                    FeatureMap::Texture(x) => pad_from_texture(b, x, t, &padded.view, &pass)?,
                }
                &padded.view
            }
        };
        let y = TextureTensor::new(ctx, [nc, s.cout, s.ho, s.wo])?;
        // One dispatch per window of channel blocks cob0 .. cob0 + blocks.
        for cob0 in (0..nblk).step_by(window) {
            let pass = ConvPass {
                n0: 0,
                nc,
                ncob,
                cob0,
                blocks: window.min(nblk - cob0),
            };
            let params = padded_conv_params(kind, s, o, geo, wp, &pass, bias.is_some());
            let offset = (cob0 * block_len * 4) as u64;
            let mut bindings = vec![
                Binding::Texture(input),
                Binding::TensorRange(&uniform, offset, (UNIFORM_WEIGHTS * 4) as u64),
                Binding::Tensor(bias_t),
                Binding::Texture(y.view()),
            ];
            if let Some((geometry, factors)) = &window_bindings {
                bindings.extend([Binding::Tensor(geometry), Binding::Tensor(factors)]);
            }
            b.dispatch_bindings(
                &conv,
                params.bytes(),
                &bindings,
                Grid::linear(work_groups(nc, geo.items, pass.blocks)),
            )?;
        }
        match out {
            Some(out) => y.copy_into(b, out, n0)?,
            None => last = Some(y),
        }
        n0 += nc;
    }
    Ok(last)
}

/// Where a texture conv kernel reads its input window.
enum ConvSource<'a> {
    /// The feature map itself (the fused kernels).
    FeatureMap(&'a TextureTensor),
    /// A padded copy, made per chunk of images.
    Padded(std::sync::Arc<stylos_gpu::PooledTexture>),
}

/// Whether rows of `w` f32 values copy straight into a feature-map texture: whole texels whose rows
/// are a multiple of 256 bytes (the buffer-to-texture copy's row alignment), so the layouts agree and
/// a copy (a memcpy on CPU drivers) replaces a pass of storage loads that lavapipe runs lane by lane.
fn rows_copy_into_texture(w: usize) -> bool {
    (4 * w).is_multiple_of(256)
}

/// `x` `[N, C, H, W]` (f32) copied into a feature-map texture: by a buffer-to-texture copy where its
/// rows allow one ([`rows_copy_into_texture`]), else by the texture padding pass with no padding.
pub fn texture_from_tensor(b: &mut Batch, x: &Tensor) -> Result<TextureTensor> {
    x.expect_dtype(DType::F32, "feature map")?;
    let &[n, c, h, w] = x.shape() else {
        return Err(GpuError::Shape(format!(
            "a feature-map texture holds an NCHW tensor, not {:?}",
            x.shape()
        )));
    };
    let t = TextureTensor::new(b.ctx(), [n, c, h, w])?;
    if rows_copy_into_texture(w) {
        b.copy_to_texture(x, 4 * w as u32, t.texture())?;
        return Ok(t);
    }
    let pass = PadPass {
        c,
        h,
        w,
        hp: h,
        wp: w.next_multiple_of(4),
        n0: 0,
        count: n,
        pad: Padding::uniform(0),
        mode: PadMode::Zero,
    };
    pad_transformed(
        b,
        x,
        &InputTransform::default(),
        Binding::Texture(t.view()),
        &pass,
    )?;
    Ok(t)
}

/// [`pad_transformed`] from a feature-map texture (no residual).
fn pad_from_texture(
    b: &mut Batch,
    x: &TextureTensor,
    t: &InputTransform,
    dst: &wgpu::TextureView,
    pass: &PadPass,
) -> Result<()> {
    if t.affine.residual.is_some() {
        return Err(GpuError::Shape(
            "a conv input transform on a texture takes no residual".into(),
        ));
    }
    let flags = t.affine.flags_for(x.shape())?;
    let act = [("ACT", t.affine.act.code() as f64)];
    let k = b
        .ctx()
        .kernel("nn/conv2d_pad_from_texture.wgsl", "pad_from_texture", &act)?;
    let invocations = pass.invocations(PAD_FROM_TEXTURE_ELEMENTS);
    let params = pass
        .params(PAD_FROM_TEXTURE_ELEMENTS)
        .u(t.up().trailing_zeros() as usize)
        .u(flags as usize)
        .u(t.affine.act.code() as usize)
        .f(t.affine.eps);
    let placeholder = b.ctx().placeholder();
    let [m, v, s, sh, _] = t.affine.bindings(&placeholder).map(Binding::Tensor);
    b.dispatch_bindings(
        &k,
        params.bytes(),
        &[
            Binding::Texture(x.view()),
            m,
            v,
            s,
            sh,
            Binding::Texture(dst),
        ],
        Grid::cover(invocations as u64, 256),
    )
}

/// CPU reference.
pub mod cpu {
    use super::{Conv2dOptions, PadMode};

    /// Index along one axis of the unpadded input, or `None` for a zero.
    fn source(i: isize, n: usize, mode: PadMode) -> Option<usize> {
        let n = n as isize;
        if (0..n).contains(&i) {
            return Some(i as usize);
        }
        match mode {
            PadMode::Zero => None,
            PadMode::Reflect if i < 0 => Some((-i) as usize),
            PadMode::Reflect => Some((2 * n - 2 - i) as usize),
        }
    }

    /// `x` is `[n, cin, h, w]`, `w` is `[cout, cin/groups, kh, kw]`; returns `[n, cout, ho, wo]`.
    /// Panics on shapes that [`super::conv2d`] would refuse.
    pub fn conv2d(
        x: &[f32],
        [n, cin, h, wd]: [usize; 4],
        w: &[f32],
        [cout, cin_g, kh, kw]: [usize; 4],
        bias: Option<&[f32]>,
        o: &Conv2dOptions,
    ) -> Vec<f32> {
        let (ho, wo) = o.output_hw(h, wd, kh, kw).expect("valid shape");
        assert_eq!(cin_g * o.groups, cin);
        let cout_g = cout / o.groups;
        let mut out = vec![0.0; n * cout * ho * wo];
        for b in 0..n {
            for co in 0..cout {
                let g = co / cout_g;
                for oy in 0..ho {
                    for ox in 0..wo {
                        let mut acc = bias.map_or(0.0, |b| b[co] as f64);
                        for c in 0..cin_g {
                            let ci = g * cin_g + c;
                            for ky in 0..kh {
                                let iy = (oy * o.stride.0 + ky) as isize - o.padding.top as isize;
                                let Some(sy) = source(iy, h, o.mode) else {
                                    continue;
                                };
                                for kx in 0..kw {
                                    let ix =
                                        (ox * o.stride.1 + kx) as isize - o.padding.left as isize;
                                    let Some(sx) = source(ix, wd, o.mode) else {
                                        continue;
                                    };
                                    let xv = x[((b * cin + ci) * h + sy) * wd + sx] as f64;
                                    let wv = w[((co * cin_g + c) * kh + ky) * kw + kx] as f64;
                                    acc += xv * wv;
                                }
                            }
                        }
                        out[((b * cout + co) * ho + oy) * wo + ox] = o.activation.apply(acc as f32);
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    struct Case {
        x: [usize; 4],
        w: [usize; 4],
        bias: bool,
        o: Conv2dOptions,
    }

    fn case(x: [usize; 4], cout: usize, k: (usize, usize), bias: bool, o: Conv2dOptions) -> Case {
        Case {
            x,
            w: [cout, x[1] / o.groups, k.0, k.1],
            bias,
            o,
        }
    }

    /// Runs every case through `path` in one batch and compares with the CPU reference.
    fn run(cases: &[Case], path: ConvPath, limit: Option<u64>, seed: u64) {
        run_on(&test_ctx(), cases, path, limit, seed);
    }

    fn run_on(
        ctx: &stylos_gpu::GpuContext,
        cases: &[Case],
        path: ConvPath,
        limit: Option<u64>,
        seed: u64,
    ) {
        let mut r = rng(seed);
        let mut batch = Batch::new(ctx);
        let mut pending = Vec::new();
        for c in cases {
            let xv = random_vec(&mut r, c.x.iter().product(), 1.0);
            let wv = random_vec(&mut r, c.w.iter().product(), 0.5);
            let bv = random_vec(&mut r, c.w[0], 1.0);
            let xt = Tensor::from_f32(ctx, &c.x, &xv).unwrap();
            let wt = Tensor::from_f32(ctx, &c.w, &wv).unwrap();
            let bt = Tensor::from_f32(ctx, &[c.w[0]], &bv).unwrap();
            let bias = c.bias.then_some(&bt);
            let lim = limit.unwrap_or(ctx.max_binding_bytes());
            let y = conv2d_impl(&mut batch, &xt, &wt, bias, &c.o, path, lim).unwrap();
            let want = cpu::conv2d(&xv, c.x, &wv, c.w, c.bias.then_some(&bv[..]), &c.o);
            let (ho, wo) = c.o.output_hw(c.x[2], c.x[3], c.w[2], c.w[3]).unwrap();
            assert_eq!(y.shape(), [c.x[0], c.w[0], ho, wo]);
            pending.push((y, want));
        }
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|(y, _)| y).collect();
        let got = ctx.read_all(&outs).unwrap();
        for ((g, (_, want)), c) in got.iter().zip(&pending).zip(cases) {
            let what = format!("x {:?} w {:?} bias {} {:?}", c.x, c.w, c.bias, c.o);
            assert_close(g, want, 1e-4, 1e-4, &what);
        }
    }

    fn conv3x3_cases() -> Vec<Case> {
        let z = Conv2dOptions::new(1, 1);
        let r = z.with_mode(PadMode::Reflect);
        vec![
            case([1, 1, 1, 1], 1, (3, 3), false, z),
            case([1, 3, 5, 7], 9, (3, 3), true, z),
            case(
                [2, 5, 9, 13],
                8,
                (3, 3),
                true,
                r.with_activation(Activation::Relu),
            ),
            case([1, 4, 2, 2], 3, (3, 3), false, r),
            case([1, 2, 17, 9], 17, (3, 3), true, Conv2dOptions::new(1, 0)),
            case(
                [1, 6, 6, 5],
                4,
                (3, 3),
                true,
                Conv2dOptions {
                    padding: Padding::new(0, 2, 1, 0),
                    activation: Activation::Silu,
                    ..z
                },
            ),
            case([1, 16, 24, 19], 16, (3, 3), true, r),
            // Enough work items for whole subgroups per channel block (the subgroup variant).
            case([2, 16, 40, 64], 24, (3, 3), true, r),
            // More packed weights than one uniform block: the texture kernel binds windows of
            // three channel blocks (3, 3, 2).
            case([1, 64, 16, 32], 64, (3, 3), true, r),
            // Fewer items than a workgroup: one workgroup takes several channel blocks.
            case([2, 5, 3, 5], 40, (3, 3), true, z),
        ]
    }

    /// Shapes for the blocked and per-channel kernels (and the general one).
    fn other_cases() -> Vec<Case> {
        let z = Conv2dOptions::new(1, 0);
        let r = PadMode::Reflect;
        vec![
            case([1, 3, 5, 7], 4, (1, 1), true, z),
            case([2, 3, 11, 10], 5, (3, 3), true, Conv2dOptions::new(2, 1)),
            // MobileNetV2 stem: TF "SAME" pads bottom/right only.
            case(
                [1, 3, 8, 8],
                4,
                (3, 3),
                false,
                Conv2dOptions {
                    stride: (2, 2),
                    padding: Padding::new(0, 1, 0, 1),
                    activation: Activation::Relu6,
                    ..z
                },
            ),
            case(
                [1, 3, 12, 9],
                2,
                (9, 9),
                true,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case(
                [1, 4, 13, 17],
                11,
                (9, 9),
                true,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case([1, 4, 7, 6], 6, (5, 3), true, z.with_groups(2)),
            // The style networks' 9×9 image convs (the row kernel: 8 and 4 channels per invocation),
            // rows spanning several pixel blocks.
            case(
                [2, 3, 11, 70],
                8,
                (9, 9),
                true,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case(
                [1, 8, 9, 45],
                3,
                (9, 9),
                false,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case([1, 6, 10, 37], 7, (3, 3), true, Conv2dOptions::new(2, 1)),
            // Stride 2 with whole subgroups per channel block (the texture kernel on CPU adapters):
            // reflect padding, and TF "SAME" bottom/right padding with a partial second block.
            case(
                [2, 8, 40, 70],
                16,
                (3, 3),
                true,
                Conv2dOptions::new(2, 1)
                    .with_mode(r)
                    .with_activation(Activation::Relu),
            ),
            // Windows of two 16-channel blocks of weights (2, 1).
            case(
                [1, 48, 32, 64],
                48,
                (3, 3),
                true,
                Conv2dOptions::new(2, 1).with_mode(r),
            ),
            case(
                [1, 5, 33, 47],
                24,
                (3, 3),
                true,
                Conv2dOptions {
                    stride: (2, 2),
                    padding: Padding::new(0, 1, 0, 1),
                    ..z
                },
            ),
            case(
                [1, 3, 40, 50],
                32,
                (9, 9),
                true,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case(
                [1, 8, 24, 70],
                3,
                (9, 9),
                false,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case(
                [1, 6, 10, 9],
                20,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1).with_groups(2),
            ),
            case(
                [2, 6, 9, 8],
                6,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1)
                    .with_groups(6)
                    .with_activation(Activation::Relu6),
            ),
            case(
                [1, 4, 9, 9],
                4,
                (3, 3),
                false,
                Conv2dOptions::new(2, 1).with_groups(4).with_mode(r),
            ),
            // 3×3 depthwise on the vec4 kernel: several blocks of 8 per row, stride 1 and 2, TF
            // "SAME" padding (bottom and right only, as the style predictor's), odd sizes.
            case(
                [1, 5, 6, 37],
                5,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1)
                    .with_groups(5)
                    .with_activation(Activation::Relu6),
            ),
            case(
                [2, 3, 9, 35],
                3,
                (3, 3),
                false,
                Conv2dOptions {
                    padding: Padding::new(0, 1, 0, 1),
                    ..Conv2dOptions::new(2, 0).with_groups(3)
                },
            ),
            case(
                [1, 4, 8, 16],
                4,
                (3, 3),
                true,
                Conv2dOptions::new(2, 1).with_groups(4),
            ),
            // Channel multiplier 2: two output channels per single-channel group.
            case(
                [1, 3, 7, 11],
                6,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1).with_groups(3),
            ),
            case(
                [1, 2, 5, 6],
                3,
                (2, 3),
                true,
                Conv2dOptions {
                    stride: (1, 2),
                    padding: Padding::new(1, 0, 2, 1),
                    ..z
                },
            ),
            case(
                [1, 16, 17, 19],
                24,
                (1, 1),
                false,
                z.with_activation(Activation::Gelu),
            ),
            case([1, 1, 1, 1], 1, (1, 1), false, z),
            case([1, 1, 1, 1], 9, (1, 1), true, z),
            // 1x1 kernel on planes of a multiple of 4 pixels (20: the last item is half outside).
            case(
                [2, 7, 4, 5],
                20,
                (1, 1),
                true,
                z.with_activation(Activation::Relu),
            ),
            case([1, 33, 8, 8], 17, (1, 1), false, z),
            // The subgroup 1x1 kernel (items a multiple of 8): odd and even input channels,
            // partial channel blocks, several images, groups, more items than a workgroup.
            case(
                [2, 24, 16, 16],
                40,
                (1, 1),
                true,
                z.with_activation(Activation::Relu6),
            ),
            case([1, 16, 8, 32], 16, (1, 1), true, z.with_groups(2)),
            case([1, 5, 32, 32], 20, (1, 1), false, z),
            case([1, 8, 2, 6], 12, (1, 1), true, z.with_groups(2)),
            case([3, 1, 2, 2], 3, (1, 1), true, z),
            // Rows of whole vec4s: reflect pads of 1 and 4, a pad of 3 on a 4-wide row, and the
            // predictor's bottom-right zero pad with stride 2.
            case(
                [1, 5, 12, 16],
                8,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1).with_mode(r),
            ),
            case(
                [2, 3, 20, 24],
                8,
                (9, 9),
                true,
                Conv2dOptions::new(1, 4).with_mode(r),
            ),
            case(
                [1, 2, 6, 4],
                3,
                (7, 7),
                false,
                Conv2dOptions::new(1, 3).with_mode(r),
            ),
            case(
                [1, 4, 8, 12],
                6,
                (3, 3),
                true,
                Conv2dOptions {
                    stride: (2, 2),
                    padding: Padding::new(0, 1, 0, 1),
                    ..z
                },
            ),
            // Fewer items than a workgroup, with 64 not a multiple of the items.
            case([2, 6, 5, 9], 50, (3, 3), true, Conv2dOptions::new(2, 1)),
            case(
                [1, 70, 5, 4],
                70,
                (3, 3),
                true,
                Conv2dOptions::new(1, 1).with_groups(70),
            ),
        ]
    }

    #[test]
    fn conv3x3_tiled_matches_the_cpu_reference() {
        run(&conv3x3_cases(), ConvPath::Auto, None, 1);
        run(&conv3x3_cases(), ConvPath::Buffers, None, 8);
        run(&conv3x3_cases(), ConvPath::Portable, None, 6);
    }

    #[test]
    fn conv_blocked_and_per_channel_match_the_cpu_reference() {
        run(&other_cases(), ConvPath::Auto, None, 2);
        run(&other_cases(), ConvPath::Buffers, None, 9);
        run(&other_cases(), ConvPath::Portable, None, 5);
    }

    #[test]
    fn cpu_adapters_take_the_texture_kernels() {
        // The shapes of the style networks' convs: on a CPU adapter with subgroups of 8 or more
        // lanes they must run on the texture kernels (the others are checked by the tests above).
        let ctx = test_ctx();
        let caps = &ctx.caps;
        let cpu = ctx.is_cpu();
        if !(cpu && caps.subgroups && caps.subgroup_min_size >= 8 && caps.timestamps) {
            eprintln!("not a CPU adapter with subgroups and timestamps: no texture kernels here");
            return;
        }
        let r = Conv2dOptions::new(1, 4).with_mode(PadMode::Reflect);
        let cases = [
            case([1, 16, 40, 64], 24, (3, 3), true, Conv2dOptions::new(1, 1)),
            case([2, 8, 40, 70], 16, (3, 3), true, Conv2dOptions::new(2, 1)),
            case([1, 3, 40, 50], 32, (9, 9), true, r),
            case([1, 8, 24, 70], 3, (9, 9), false, r),
        ];
        ctx.set_profiling(true);
        run_on(&ctx, &cases, ConvPath::Auto, None, 10);
        let labels: Vec<String> = ctx.take_timings().into_iter().map(|t| t.label).collect();
        ctx.set_profiling(false);
        for entry in [
            "conv3x3_texture",
            "conv_s2_texture",
            "conv_row9_m8_texture",
            "conv_row9_m4_texture",
            "pad_texture",
        ] {
            assert!(
                labels.iter().any(|l| l.contains(entry)),
                "{entry} did not run: {labels:?}"
            );
        }
    }

    #[test]
    fn conv_general_matches_the_cpu_reference() {
        let mut cases = other_cases();
        cases.extend(conv3x3_cases());
        run(&cases, ConvPath::General, None, 3);
    }

    #[test]
    fn padded_kernels_chunk_over_the_batch() {
        // A binding limit of about two padded images forces several chunks of images.
        let o = Conv2dOptions::new(1, 1);
        for (c, per_image) in [
            // Tiled 3x3: rows 2*ceil(5/2) + 2, columns 8*ceil(11/8) + 4.
            (case([5, 3, 5, 11], 10, (3, 3), true, o), 3 * 8 * 20 * 4),
            // Blocked: rows 5 + 2; 6 outputs a row, so columns max(13, 7 * 2 + 3).
            (
                case([5, 3, 5, 11], 10, (3, 3), true, Conv2dOptions::new(2, 1)),
                3 * 7 * 17 * 4,
            ),
            // Per channel: rows 7, columns max(13, 15 + 3).
            (
                case([5, 3, 5, 11], 3, (3, 3), true, o.with_groups(3)),
                3 * 7 * 18 * 4,
            ),
        ] {
            let s = Shape::new(c.x, c.w, &c.o).unwrap();
            let geo = Geometry::new(Padded::pick(&s, &c.o), &s, &c.o);
            assert_eq!(c.x[1] * geo.hp * geo.wp * 4, per_image, "{:?}", c.o);
            run(&[c], ConvPath::Auto, Some(2 * per_image as u64 + 7), 4);
        }
    }

    #[test]
    fn conv2d_rejects_bad_shapes() {
        let ctx = test_ctx();
        let t = |s: &[usize]| Tensor::zeros(&ctx, s, DType::F32).unwrap();
        let mut b = Batch::new(&ctx);
        let z = Conv2dOptions::new(1, 1);
        let x = t(&[1, 4, 5, 5]);
        // Input channels do not match the weights.
        assert!(conv2d(&mut b, &x, &t(&[2, 3, 3, 3]), None, &z).is_err());
        // Groups that do not divide the channels.
        assert!(conv2d(&mut b, &x, &t(&[3, 4, 3, 3]), None, &z.with_groups(3)).is_err());
        // Bias of the wrong length.
        assert!(conv2d(&mut b, &x, &t(&[2, 4, 3, 3]), Some(&t(&[3])), &z).is_err());
        // Kernel larger than the padded input.
        assert!(conv2d(&mut b, &x, &t(&[2, 4, 9, 9]), None, &z).is_err());
        // Reflect padding as large as the input.
        let r = Conv2dOptions::new(1, 5).with_mode(PadMode::Reflect);
        assert!(conv2d(&mut b, &x, &t(&[2, 4, 3, 3]), None, &r).is_err());
        // Not NCHW.
        assert!(conv2d(&mut b, &t(&[4, 5, 5]), &t(&[2, 4, 3, 3]), None, &z).is_err());
        assert!(
            conv2d(
                &mut b,
                &x,
                &t(&[2, 4, 3, 3]),
                None,
                &Conv2dOptions::new(0, 1)
            )
            .is_err()
        );
    }

    #[test]
    fn transformed_inputs_match_the_cpu_reference() {
        // conv(up(act(norm(x)·γ + β) + residual)) on the padded kernels (3×3 tiled, 9×9 rows,
        // stride-2 blocked) and on the general kernel's fallback, against the CPU ops in turn.
        use crate::instance_norm::cpu as norm_cpu;
        let ctx = test_ctx();
        let mut r = rng(77);
        let rf = PadMode::Reflect;
        // (input, cout, kernel side, options, upsampling, per-image γ and β, residual)
        type TCase = ([usize; 4], usize, usize, Conv2dOptions, usize, bool, bool);
        let cases: [TCase; 6] = [
            (
                [2, 4, 6, 8],
                5,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                1,
                true,
                false,
            ),
            (
                [1, 3, 5, 7],
                8,
                3,
                Conv2dOptions::new(1, 1).with_mode(rf),
                2,
                false,
                true,
            ),
            (
                [2, 8, 6, 6],
                3,
                9,
                Conv2dOptions::new(1, 4).with_mode(rf),
                2,
                false,
                true,
            ),
            (
                [1, 6, 9, 10],
                4,
                9,
                Conv2dOptions::new(1, 4).with_mode(rf),
                1,
                true,
                true,
            ),
            (
                [1, 5, 8, 9],
                6,
                3,
                Conv2dOptions::new(2, 1).with_mode(rf),
                1,
                true,
                false,
            ),
            ([1, 2, 4, 4], 3, 3, Conv2dOptions::new(1, 1), 2, true, true),
        ];
        for path in [ConvPath::Auto, ConvPath::General] {
            let mut batch = Batch::new(&ctx);
            let mut pending = Vec::new();
            for (xs, cout, k, o, up, per_image, residual) in cases {
                let [n, c, h, w] = xs;
                let xv = random_vec(&mut r, n * c * h * w, 1.0);
                let rv = random_vec(&mut r, n * c * h * w, 1.0);
                let wv = random_vec(&mut r, cout * c * k * k, 0.3);
                let pc = if per_image { n * c } else { c };
                let scale: Vec<f32> = random_vec(&mut r, pc, 0.5)
                    .iter()
                    .map(|v| v + 1.0)
                    .collect();
                let shift = random_vec(&mut r, pc, 0.5);
                let (mean, var) = norm_cpu::stats(&xv, n, c, false);
                let up_t = |v: &[f32], s: &[usize]| Tensor::from_f32(&ctx, s, v).unwrap();
                let ps: Vec<usize> = if per_image { vec![n, c] } else { vec![c] };
                let (xt, rt, wt) = (up_t(&xv, &xs), up_t(&rv, &xs), up_t(&wv, &[cout, c, k, k]));
                let (mt, vt) = (up_t(&mean, &[n, c]), up_t(&var, &[n, c]));
                let (st, bt) = (up_t(&scale, &ps), up_t(&shift, &ps));
                let act = if residual {
                    Activation::None
                } else {
                    Activation::Relu
                };
                let t = InputTransform {
                    affine: ChannelAffine {
                        stats: Some((&mt, &vt)),
                        scale: Some(&st),
                        shift: Some(&bt),
                        eps: 1e-5,
                        act,
                        residual: residual.then_some(&rt),
                    },
                    upsample: up,
                };
                let y =
                    conv2d_transformed_with_path(&mut batch, &xt, &t, &wt, None, &o, path).unwrap();
                // CPU: affine, residual, upsample, conv.
                let mut tx = norm_cpu::affine(
                    &xv,
                    n,
                    c,
                    Some((&mean, &var)),
                    Some(&scale),
                    Some(&shift),
                    1e-5,
                    act,
                );
                if residual {
                    tx.iter_mut().zip(&rv).for_each(|(a, b)| *a += b);
                }
                let (hu, wu) = (h * up, w * up);
                let upsampled = crate::resize::cpu::upsample_nearest(&tx, (h, w), up);
                let want = cpu::conv2d(&upsampled, [n, c, hu, wu], &wv, [cout, c, k, k], None, &o);
                pending.push((y, want, format!("{xs:?} k{k} up {up} {o:?} {path:?}")));
            }
            batch.submit().unwrap();
            let outs: Vec<&Tensor> = pending.iter().map(|p| &p.0).collect();
            let got = ctx.read_all(&outs).unwrap();
            for (g, (_, want, what)) in got.iter().zip(&pending) {
                assert_close(g, want, 1e-4, 1e-4, what);
            }
        }
        // Upsampling by 3 and a residual of another shape are refused.
        let mut b = Batch::new(&ctx);
        let x = Tensor::zeros(&ctx, &[1, 2, 4, 4], DType::F32).unwrap();
        let wt = Tensor::zeros(&ctx, &[2, 2, 3, 3], DType::F32).unwrap();
        let o = Conv2dOptions::new(1, 1);
        let t = InputTransform {
            upsample: 3,
            ..Default::default()
        };
        assert!(conv2d_transformed(&mut b, &x, &t, &wt, None, &o).is_err());
        let other = Tensor::zeros(&ctx, &[1, 2, 4, 5], DType::F32).unwrap();
        let t = InputTransform {
            affine: ChannelAffine {
                residual: Some(&other),
                ..Default::default()
            },
            upsample: 1,
        };
        assert!(conv2d_transformed(&mut b, &x, &t, &wt, None, &o).is_err());
    }

    #[test]
    fn reflect_padding_matches_pytorch() {
        // ReflectionPad2d(2) of [[1, 2, 3]] rows: [3, 2, 1, 2, 3, 2, 1]; a 1x1 identity conv shows it.
        let x = [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0];
        let o = Conv2dOptions {
            padding: Padding::new(1, 1, 2, 2),
            mode: PadMode::Reflect,
            ..Conv2dOptions::default()
        };
        let y = cpu::conv2d(&x, [1, 1, 2, 3], &[1.0], [1, 1, 1, 1], None, &o);
        #[rustfmt::skip]
        let want = [
            6.0, 5.0, 4.0, 5.0, 6.0, 5.0, 4.0,
            3.0, 2.0, 1.0, 2.0, 3.0, 2.0, 1.0,
            6.0, 5.0, 4.0, 5.0, 6.0, 5.0, 4.0,
            3.0, 2.0, 1.0, 2.0, 3.0, 2.0, 1.0,
        ];
        assert_eq!(y, want);
    }
}

// stylos-nn: the per-plane factors shared by channel_affine.wgsl, channel_affine4.wgsl and
// conv2d_pad_transform.wgsl: y = (x − m)·a + b with a = rsqrt(var + eps)·scale and b = shift (or
// without the normalisation).
@group(0) @binding(2) var<storage, read> mean: array<f32>;
@group(0) @binding(3) var<storage, read> variance: array<f32>;
@group(0) @binding(4) var<storage, read> scale: array<f32>;
@group(0) @binding(5) var<storage, read> shift: array<f32>;

const NORMALIZE: u32 = 1u;
const HAS_SCALE: u32 = 2u;
const HAS_SHIFT: u32 = 4u;
// A residual added after the activation.
const HAS_RESIDUAL: u32 = 8u;
// Per image-channel instead of per channel, for mean, var, scale, shift.
const PER_IMAGE_MEAN: u32 = 16u;
const PER_IMAGE_VAR: u32 = 32u;
const PER_IMAGE_SCALE: u32 = 64u;
const PER_IMAGE_SHIFT: u32 = 128u;

fn param_index(plane: u32, c: u32, flags: u32, flag: u32) -> u32 {
    return select(c, plane, (flags & flag) != 0u);
}

// (m, a, b) for one plane (image-channel) of a tensor of `channels` channels.
fn plane_factors(plane: u32, channels: u32, flags: u32, eps: f32) -> vec3f {
    let c = plane % channels;
    var a = 1.0;
    var m = 0.0;
    if ((flags & NORMALIZE) != 0u) {
        m = mean[param_index(plane, c, flags, PER_IMAGE_MEAN)];
        a = inverseSqrt(variance[param_index(plane, c, flags, PER_IMAGE_VAR)] + eps);
    }
    if ((flags & HAS_SCALE) != 0u) {
        a *= scale[param_index(plane, c, flags, PER_IMAGE_SCALE)];
    }
    var b = 0.0;
    if ((flags & HAS_SHIFT) != 0u) {
        b = shift[param_index(plane, c, flags, PER_IMAGE_SHIFT)];
    }
    return vec3f(m, a, b);
}

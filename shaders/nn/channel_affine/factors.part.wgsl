// stylos-nn: the per-plane factors shared by channel_affine.wgsl and channel_affine4.wgsl:
// y = (x − m)·a + b with a = rsqrt(var + eps)·scale and b = shift (or without the normalisation).
struct Params {
    c: u32, hw: u32, chunks: u32, planes: u32,
    flags: u32, act: u32, eps: f32, _p0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(2) var<storage, read> mean: array<f32>;
@group(0) @binding(3) var<storage, read> variance: array<f32>;
@group(0) @binding(4) var<storage, read> scale: array<f32>;
@group(0) @binding(5) var<storage, read> shift: array<f32>;

const NORMALIZE: u32 = 1u;
const HAS_SCALE: u32 = 2u;
const HAS_SHIFT: u32 = 4u;
// Per image-channel instead of per channel, for mean, var, scale, shift.
const PER_IMAGE_MEAN: u32 = 16u;
const PER_IMAGE_VAR: u32 = 32u;
const PER_IMAGE_SCALE: u32 = 64u;
const PER_IMAGE_SHIFT: u32 = 128u;

fn param_index(plane: u32, c: u32, flag: u32) -> u32 {
    return select(c, plane, (p.flags & flag) != 0u);
}

// (m, a, b) for one plane (image-channel).
fn factors(plane: u32) -> vec3f {
    let c = plane % p.c;
    var a = 1.0;
    var m = 0.0;
    if ((p.flags & NORMALIZE) != 0u) {
        m = mean[param_index(plane, c, PER_IMAGE_MEAN)];
        a = inverseSqrt(variance[param_index(plane, c, PER_IMAGE_VAR)] + p.eps);
    }
    if ((p.flags & HAS_SCALE) != 0u) {
        a *= scale[param_index(plane, c, PER_IMAGE_SCALE)];
    }
    var b = 0.0;
    if ((p.flags & HAS_SHIFT) != 0u) {
        b = shift[param_index(plane, c, PER_IMAGE_SHIFT)];
    }
    return vec3f(m, a, b);
}

// stylos-nn: y = act((x - mean) * rsqrt(var + eps) * scale + shift) per channel of an [N, C, ...] tensor,
// or without the normalisation act(x * scale + shift). Each of mean, var, scale, shift is per channel
// ([C]) or per image-channel ([N, C]).
struct Params {
    c: u32, hw: u32, chunks: u32, planes: u32,
    flags: u32, act: u32, eps: f32, _p0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> mean: array<f32>;
@group(0) @binding(3) var<storage, read> variance: array<f32>;
@group(0) @binding(4) var<storage, read> scale: array<f32>;
@group(0) @binding(5) var<storage, read> shift: array<f32>;
@group(0) @binding(6) var<storage, read_write> out: array<f32>;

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

// Each workgroup covers 1024 elements of one plane (4 per invocation), so the per-plane factors are
// computed once per 4 elements.
@compute @workgroup_size(256)
fn affine(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    let plane = wid / p.chunks;
    if (plane >= p.planes) {
        return;
    }
    let chunk = wid % p.chunks;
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
    let base = plane * p.hw;
    for (var k = 0u; k < 4u; k++) {
        let i = chunk * 1024u + k * 256u + li;
        if (i < p.hw) {
            out[base + i] = activate(fma(x[base + i] - m, a, b), p.act);
        }
    }
}

//!include nn/common/activation.wgsl

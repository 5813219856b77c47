// stylos-nn: conv2d_pad_transform.wgsl writing a 3-D rgba32float texture instead of a buffer: texel
// (x4, y, plane) holds padded columns 4·x4 .. 4·x4 + 3 of row y of image-channel `plane` of the chunk.
// CPU drivers fetch texels with vector gathers, where every storage-buffer load runs one lane at a time,
// so the conv kernels that read this copy spend far less on their input. The value written is
// T(x) = up(act((x − m)·a + b) + residual), as conv2d_pad_transform.wgsl; flags 0 makes it a plain copy.
struct Params {
    c: u32, h: u32, w: u32, hp: u32,
    wp: u32, pt: u32, pl: u32, hl: u32,
    wl: u32, reflect: u32, n0: u32, total: u32,
    up_log2: u32, flags: u32, act: u32, eps: f32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: a switch on a uniform runs every case on lavapipe.
override ACT: u32 = 0u;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(6) var out: texture_storage_3d<rgba32float, write>;
@group(0) @binding(7) var<storage, read> residual: array<f32>;

struct Row {
    ok: bool,
    src: u32,
    f: vec3f,
    has_residual: bool,
}

fn value(r: Row, xx: u32) -> f32 {
    let sx = source(i32(xx) - i32(p.pl), i32(p.w), p.reflect != 0u);
    if (!r.ok || xx >= p.wl || sx < 0) {
        return 0.0;
    }
    let k = r.src + (u32(sx) >> p.up_log2);
    var v = activate(fma(x[k] - r.f.x, r.f.y, r.f.z), ACT);
    if (r.has_residual) {
        v += residual[k];
    }
    return v;
}

// Each invocation writes two texels (8 elements) of a padded row; the row's source and its plane's
// factors are found once. p.wp is a multiple of 4.
@compute @workgroup_size(256)
fn pad_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let segs = (p.wp + 7u) / 8u;
    let x0 = (i % segs) * 8u;
    let row = i / segs;
    let yy = row % p.hp;
    let plane = row / p.hp;
    let sy = source(i32(yy) - i32(p.pt), i32(p.h), p.reflect != 0u);
    let g = p.n0 * p.c + plane;
    var r: Row;
    r.ok = yy < p.hl && sy >= 0;
    r.src = (g * (p.h >> p.up_log2) + (u32(max(sy, 0)) >> p.up_log2)) * (p.w >> p.up_log2);
    r.f = plane_factors(g, p.c, p.flags, p.eps);
    r.has_residual = (p.flags & HAS_RESIDUAL) != 0u;
    for (var t = 0u; t < 2u; t++) {
        let xx = x0 + 4u * t;
        if (xx < p.wp) {
            let v = vec4f(value(r, xx), value(r, xx + 1u), value(r, xx + 2u), value(r, xx + 3u));
            textureStore(out, vec3i(i32(xx / 4u), i32(yy), i32(plane)), v);
        }
    }
}

//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/activation.wgsl
//!include nn/common/pad_source.wgsl

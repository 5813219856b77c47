// stylos-nn: conv2d_pad.wgsl with the conv's input computed on the way, so that it is never stored on
// its own: the padded buffer receives T(x) = up(act((x − m)·a + b) + residual), with per-plane factors
// as channel_affine.wgsl (instance norm, scale, shift), an optional residual of x's shape, and nearest
// upsampling by 2^up_log2 (1 or 2). h and w are T(x)'s size, x is h/up × w/up. Shifts, not divisions:
// lavapipe emulates vector integer division.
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
@group(0) @binding(6) var<storage, read_write> out: array<f32>;
@group(0) @binding(7) var<storage, read> residual: array<f32>;

// Each invocation writes 8 consecutive elements of a padded row; the row's source and its plane's
// factors are found once.
@compute @workgroup_size(256)
fn pad_transform(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let segs = (p.wp + 7u) / 8u;
    let x0 = (i % segs) * 8u;
    let row = i / segs;
    let yy = row % p.hp;
    let plane = row / p.hp;
    let refl = p.reflect != 0u;
    let sy = source(i32(yy) - i32(p.pt), i32(p.h), refl);
    let row_ok = yy < p.hl && sy >= 0;
    let ws = p.w >> p.up_log2;
    let g = (p.n0 * p.c + plane);
    let src = (g * (p.h >> p.up_log2) + (u32(max(sy, 0)) >> p.up_log2)) * ws;
    let f = plane_factors(g, p.c, p.flags, p.eps);
    let has_residual = (p.flags & HAS_RESIDUAL) != 0u;
    let dst = row * p.wp;
    for (var j = 0u; j < 8u; j++) {
        let xx = x0 + j;
        if (xx < p.wp) {
            var v = 0.0;
            let sx = source(i32(xx) - i32(p.pl), i32(p.w), refl);
            if (row_ok && xx < p.wl && sx >= 0) {
                let k = src + (u32(sx) >> p.up_log2);
                v = activate(fma(x[k] - f.x, f.y, f.z), ACT);
                if (has_residual) {
                    v += residual[k];
                }
            }
            out[dst + xx] = v;
        }
    }
}

//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/activation.wgsl
//!include nn/common/pad_source.wgsl

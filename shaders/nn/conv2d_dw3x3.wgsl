// stylos-nn: 3x3 depthwise convolution (one input channel per output channel), stride 1 or 2, on a
// pre-padded input whose rows are whole vec4s: each invocation computes 8 pixels of a row of one
// channel from three (stride 1) or five (stride 2) vec4 loads per kernel row, each reused for every
// kernel column, where the general kernel (conv2d_dw.wgsl) makes one scalar load per tap and pixel,
// which CPU drivers run lane by lane. The nine weights are loaded once.
struct Params {
    cin: u32, cin_g: u32, cout: u32, cout_g: u32,
    ho: u32, wo: u32, hp: u32, wp: u32,
    kh: u32, kw: u32, sy: u32, sx: u32,
    xb: u32, n_img: u32, n0: u32, has_bias: u32,
    act: u32, _p0: u32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// [n][c][hp][wp / 4], padding already applied (wp a multiple of 4, reaching every window).
@group(0) @binding(1) var<storage, read> xp: array<vec4f>;
// [c][3][3]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.wo) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}

struct Tile {
    co: u32,
    // The first vec4 of the invocation's window in padded row 0 of its plane, and vec4s per row.
    at: u32,
    row4: u32,
    oy: u32,
    x0: u32,
    n: u32,
    valid: bool,
}

fn tile(wid: u32, li: u32, stride: u32) -> Tile {
    let wk = conv_work(wid, li, WG, p.ho * p.xb, p.cout, p.n_img);
    var t: Tile;
    t.co = wk.blk;
    t.n = wk.n;
    t.valid = wk.valid;
    t.oy = wk.item / p.xb;
    t.x0 = (wk.item % p.xb) * 8u;
    t.row4 = p.wp / 4u;
    t.at = ((wk.n * p.cin + t.co) * p.hp + t.oy * stride) * t.row4 + t.x0 * stride / 4u;
    return t;
}

fn finish(t: Tile, a0: vec4f, a1: vec4f) {
    if (!t.valid) {
        return;
    }
    let b = select(0.0, bias[t.co], p.has_bias != 0u);
    let base = ((p.n0 + t.n) * p.cout + t.co) * p.ho * p.wo + t.oy * p.wo;
    store4(base, t.x0, a0, b);
    store4(base, t.x0 + 4u, a1, b);
}

@compute @workgroup_size(WG)
fn conv_dw3x3_s1(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let t = tile(wg.x + wg.y * nwg.x, li, 1u);
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    for (var ky = 0u; ky < 3u; ky++) {
        let i = t.at + ky * t.row4;
        let u0 = xp[i];
        let u1 = xp[i + 1u];
        let u2 = xp[i + 2u];
        let w0 = vec4f(wt[t.co * 9u + ky * 3u]);
        let w1 = vec4f(wt[t.co * 9u + ky * 3u + 1u]);
        let w2 = vec4f(wt[t.co * 9u + ky * 3u + 2u]);
        a0 = fma(w0, u0, a0);
        a0 = fma(w1, vec4f(u0.yzw, u1.x), a0);
        a0 = fma(w2, vec4f(u0.zw, u1.xy), a0);
        a1 = fma(w0, u1, a1);
        a1 = fma(w1, vec4f(u1.yzw, u2.x), a1);
        a1 = fma(w2, vec4f(u1.zw, u2.xy), a1);
    }
    finish(t, a0, a1);
}

@compute @workgroup_size(WG)
fn conv_dw3x3_s2(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let t = tile(wg.x + wg.y * nwg.x, li, 2u);
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    for (var ky = 0u; ky < 3u; ky++) {
        let i = t.at + ky * t.row4;
        let u0 = xp[i];
        let u1 = xp[i + 1u];
        let u2 = xp[i + 2u];
        let u3 = xp[i + 3u];
        let u4 = xp[i + 4u];
        let w0 = vec4f(wt[t.co * 9u + ky * 3u]);
        let w1 = vec4f(wt[t.co * 9u + ky * 3u + 1u]);
        let w2 = vec4f(wt[t.co * 9u + ky * 3u + 2u]);
        // Output pixel j reads padded columns 2j .. 2j + 2 of the window.
        a0 = fma(w0, vec4f(u0.x, u0.z, u1.x, u1.z), a0);
        a0 = fma(w1, vec4f(u0.y, u0.w, u1.y, u1.w), a0);
        a0 = fma(w2, vec4f(u0.z, u1.x, u1.z, u2.x), a0);
        a1 = fma(w0, vec4f(u2.x, u2.z, u3.x, u3.z), a1);
        a1 = fma(w1, vec4f(u2.y, u2.w, u3.y, u3.w), a1);
        a1 = fma(w2, vec4f(u2.z, u3.x, u3.z, u4.x), a1);
    }
    finish(t, a0, a1);
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

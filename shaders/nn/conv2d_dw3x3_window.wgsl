// stylos-nn: 3x3 depthwise convolution from one feature-map texture into another (texel (x4, y, plane) =
// columns 4·x4 .. 4·x4 + 3 of row y; rows a whole number of texels), the zero padding taken inside the
// window instead of by a padded copy: stride 1 with a pad of 1 on every side, or stride 2 with no pad
// at the top and left (TensorFlow's "SAME", zeros past the bottom and right edges). Each invocation
// computes 8 outputs of a row of one channel from four (stride 1) or five (stride 2) texels per kernel
// row, each reused for every kernel column. CPU drivers gather texels, where they run lane-varying
// storage loads one lane at a time.
struct Params {
    c: u32, h: u32, w4: u32, ho: u32,
    wo: u32, xb: u32, n_img: u32, has_bias: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;
// [c][3][3]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var out: texture_storage_3d<rgba32float, write>;

const WG: u32 = 64u;

struct Tile {
    c: u32,
    plane: i32,
    oy: u32,
    x0: u32,
    valid: bool,
}

fn tile(wid: u32, li: u32) -> Tile {
    let wk = conv_work(wid, li, WG, p.ho * p.xb, p.c, p.n_img);
    var t: Tile;
    t.c = wk.blk;
    t.plane = i32(wk.n * p.c + wk.blk);
    t.oy = wk.item / p.xb;
    t.x0 = (wk.item % p.xb) * 8u;
    t.valid = wk.valid;
    return t;
}

// Texel tx of input row y of the tile's plane; zero outside the map (the padding).
fn texel(t: Tile, y: i32, tx: i32) -> vec4f {
    let inside = y >= 0 && y < i32(p.h) && tx >= 0 && tx < i32(p.w4);
    let v = textureLoad(xt, vec3i(clamp(tx, 0, i32(p.w4) - 1), clamp(y, 0, i32(p.h) - 1), t.plane));
    return select(vec4f(0.0), v, inside);
}

fn weights(t: Tile, ky: u32) -> vec3f {
    let i = t.c * 9u + ky * 3u;
    return vec3f(wt[i], wt[i + 1u], wt[i + 2u]);
}

fn finish(t: Tile, a0: vec4f, a1: vec4f) {
    if (!t.valid) {
        return;
    }
    let b = vec4f(select(0.0, bias[t.c], p.has_bias != 0u));
    let y0 = a0 + b;
    let y1 = a1 + b;
    let at = vec3i(i32(t.x0 / 4u), i32(t.oy), t.plane);
    textureStore(out, at, vec4f(activate(y0.x, ACT), activate(y0.y, ACT), activate(y0.z, ACT), activate(y0.w, ACT)));
    if (t.x0 + 4u < p.wo) {
        textureStore(out, at + vec3i(1, 0, 0), vec4f(activate(y1.x, ACT), activate(y1.y, ACT), activate(y1.z, ACT), activate(y1.w, ACT)));
    }
}

@compute @workgroup_size(WG)
fn conv_dw3x3_s1_window(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let t = tile(wg.x + wg.y * nwg.x, li);
    let tx = i32(t.x0 / 4u);
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    for (var ky = 0u; ky < 3u; ky++) {
        let y = i32(t.oy + ky) - 1;
        // Input columns x0 - 4 .. x0 + 11: output j reads x0 + j - 1 .. x0 + j + 1.
        let u0 = texel(t, y, tx - 1);
        let u1 = texel(t, y, tx);
        let u2 = texel(t, y, tx + 1);
        let u3 = texel(t, y, tx + 2);
        let w = weights(t, ky);
        a0 = fma(vec4f(w.x), vec4f(u0.w, u1.xyz), a0);
        a0 = fma(vec4f(w.y), u1, a0);
        a0 = fma(vec4f(w.z), vec4f(u1.yzw, u2.x), a0);
        a1 = fma(vec4f(w.x), vec4f(u1.w, u2.xyz), a1);
        a1 = fma(vec4f(w.y), u2, a1);
        a1 = fma(vec4f(w.z), vec4f(u2.yzw, u3.x), a1);
    }
    finish(t, a0, a1);
}

@compute @workgroup_size(WG)
fn conv_dw3x3_s2_window(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let t = tile(wg.x + wg.y * nwg.x, li);
    let tx = i32(t.x0 / 2u);
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    for (var ky = 0u; ky < 3u; ky++) {
        let y = i32(2u * t.oy + ky);
        // Input columns 2·x0 .. 2·x0 + 19: output j reads 2(x0 + j) .. 2(x0 + j) + 2.
        let u0 = texel(t, y, tx);
        let u1 = texel(t, y, tx + 1);
        let u2 = texel(t, y, tx + 2);
        let u3 = texel(t, y, tx + 3);
        let u4 = texel(t, y, tx + 4);
        let w = weights(t, ky);
        a0 = fma(vec4f(w.x), vec4f(u0.x, u0.z, u1.x, u1.z), a0);
        a0 = fma(vec4f(w.y), vec4f(u0.y, u0.w, u1.y, u1.w), a0);
        a0 = fma(vec4f(w.z), vec4f(u0.z, u1.x, u1.z, u2.x), a0);
        a1 = fma(vec4f(w.x), vec4f(u2.x, u2.z, u3.x, u3.z), a1);
        a1 = fma(vec4f(w.y), vec4f(u2.y, u2.w, u3.y, u3.w), a1);
        a1 = fma(vec4f(w.z), vec4f(u2.z, u3.x, u3.z, u4.x), a1);
    }
    finish(t, a0, a1);
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

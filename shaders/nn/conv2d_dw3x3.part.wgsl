// stylos-nn: the 3x3 depthwise kernels of conv2d_dw3x3.wgsl and conv2d_dw3x3_texture.wgsl, which differ
// in where the padded input lives; each file declares the bindings and xload(plane, row, vec4 column).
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
    // The invocation's padded plane, its window's first padded row and its first vec4 in that row.
    plane: u32,
    row: u32,
    tx: u32,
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
    t.plane = wk.n * p.cin + t.co;
    t.row = t.oy * stride;
    t.tx = t.x0 * stride / 4u;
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
        let u0 = xload(t.plane, t.row + ky, t.tx + 0u);
        let u1 = xload(t.plane, t.row + ky, t.tx + 1u);
        let u2 = xload(t.plane, t.row + ky, t.tx + 2u);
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
        let u0 = xload(t.plane, t.row + ky, t.tx + 0u);
        let u1 = xload(t.plane, t.row + ky, t.tx + 1u);
        let u2 = xload(t.plane, t.row + ky, t.tx + 2u);
        let u3 = xload(t.plane, t.row + ky, t.tx + 3u);
        let u4 = xload(t.plane, t.row + ky, t.tx + 4u);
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

// stylos-nn: transposed convolution with kernel = stride = k and no padding (ConvTranspose2d as in DPT
// heads). Each kernel tap is an independent 1x1 convolution whose outputs land on a stride-k lattice;
// each invocation computes 16 output channels of one tap x 8 consecutive input pixels.
struct Params {
    cin: u32, cout: u32, w: u32, wr: u32,
    hw4: u32, items: u32, ncob: u32, nblk: u32,
    n_img: u32, n0: u32, k: u32, ho: u32,
    wo: u32, has_bias: u32, act: u32, plane: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// [n][cin][h][wr] as vec4s (wr = w, or w rounded up so that a plane is whole vec4s)
@group(0) @binding(1) var<storage, read> x: array<vec4f>;
// [k * k][ncob][cin][16]
@group(0) @binding(2) var<storage, read> wp: array<vec4f>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

// Stores 4 outputs of input pixels pix0..pix0+3 of a plane (pixels past the plane or the row's true
// width are padding and are skipped).
fn store4(base: u32, pix0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        let pix = pix0 + j;
        let y = pix / p.wr;
        let xx = pix % p.wr;
        if (pix < p.plane && xx < p.w) {
            out[base + y * p.k * p.wo + xx * p.k] = activate(v[j] + b, ACT);
        }
    }
}

@compute @workgroup_size(64)
fn conv_transpose(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.items, p.nblk, p.n_img);
    let tap = wk.blk / p.ncob;
    let cob = wk.blk % p.ncob;
    let q0 = wk.item * 2u;
    var a0_0 = vec4f(0.0);
    var a0_1 = vec4f(0.0);
    var a1_0 = vec4f(0.0);
    var a1_1 = vec4f(0.0);
    var a2_0 = vec4f(0.0);
    var a2_1 = vec4f(0.0);
    var a3_0 = vec4f(0.0);
    var a3_1 = vec4f(0.0);
    var a4_0 = vec4f(0.0);
    var a4_1 = vec4f(0.0);
    var a5_0 = vec4f(0.0);
    var a5_1 = vec4f(0.0);
    var a6_0 = vec4f(0.0);
    var a6_1 = vec4f(0.0);
    var a7_0 = vec4f(0.0);
    var a7_1 = vec4f(0.0);
    var a8_0 = vec4f(0.0);
    var a8_1 = vec4f(0.0);
    var a9_0 = vec4f(0.0);
    var a9_1 = vec4f(0.0);
    var a10_0 = vec4f(0.0);
    var a10_1 = vec4f(0.0);
    var a11_0 = vec4f(0.0);
    var a11_1 = vec4f(0.0);
    var a12_0 = vec4f(0.0);
    var a12_1 = vec4f(0.0);
    var a13_0 = vec4f(0.0);
    var a13_1 = vec4f(0.0);
    var a14_0 = vec4f(0.0);
    var a14_1 = vec4f(0.0);
    var a15_0 = vec4f(0.0);
    var a15_1 = vec4f(0.0);
    // The last item of a plane may reach past its end: clamp, the extra pixels are not stored.
    var xi = wk.n * p.cin * p.hw4;
    let o0 = min(q0 + 0u, p.hw4 - 1u);
    let o1 = min(q0 + 1u, p.hw4 - 1u);
    var wi = wk.blk * p.cin * 4u;
    for (var ci = 0u; ci < p.cin; ci++) {
        let v0 = x[xi + o0];
        let v1 = x[xi + o1];
        let w0 = wp[wi + 0u];
        let w1 = wp[wi + 1u];
        let w2 = wp[wi + 2u];
        let w3 = wp[wi + 3u];
        a0_0 = fma(vec4f(w0.x), v0, a0_0);
        a0_1 = fma(vec4f(w0.x), v1, a0_1);
        a1_0 = fma(vec4f(w0.y), v0, a1_0);
        a1_1 = fma(vec4f(w0.y), v1, a1_1);
        a2_0 = fma(vec4f(w0.z), v0, a2_0);
        a2_1 = fma(vec4f(w0.z), v1, a2_1);
        a3_0 = fma(vec4f(w0.w), v0, a3_0);
        a3_1 = fma(vec4f(w0.w), v1, a3_1);
        a4_0 = fma(vec4f(w1.x), v0, a4_0);
        a4_1 = fma(vec4f(w1.x), v1, a4_1);
        a5_0 = fma(vec4f(w1.y), v0, a5_0);
        a5_1 = fma(vec4f(w1.y), v1, a5_1);
        a6_0 = fma(vec4f(w1.z), v0, a6_0);
        a6_1 = fma(vec4f(w1.z), v1, a6_1);
        a7_0 = fma(vec4f(w1.w), v0, a7_0);
        a7_1 = fma(vec4f(w1.w), v1, a7_1);
        a8_0 = fma(vec4f(w2.x), v0, a8_0);
        a8_1 = fma(vec4f(w2.x), v1, a8_1);
        a9_0 = fma(vec4f(w2.y), v0, a9_0);
        a9_1 = fma(vec4f(w2.y), v1, a9_1);
        a10_0 = fma(vec4f(w2.z), v0, a10_0);
        a10_1 = fma(vec4f(w2.z), v1, a10_1);
        a11_0 = fma(vec4f(w2.w), v0, a11_0);
        a11_1 = fma(vec4f(w2.w), v1, a11_1);
        a12_0 = fma(vec4f(w3.x), v0, a12_0);
        a12_1 = fma(vec4f(w3.x), v1, a12_1);
        a13_0 = fma(vec4f(w3.y), v0, a13_0);
        a13_1 = fma(vec4f(w3.y), v1, a13_1);
        a14_0 = fma(vec4f(w3.z), v0, a14_0);
        a14_1 = fma(vec4f(w3.z), v1, a14_1);
        a15_0 = fma(vec4f(w3.w), v0, a15_0);
        a15_1 = fma(vec4f(w3.w), v1, a15_1);
        xi += p.hw4;
        wi += 4u;
    }
    if (!wk.valid) {
        return;
    }
    let pix0 = q0 * 4u;
    let ky = tap / p.k;
    let kx = tap % p.k;
    let plane_out = p.ho * p.wo;
    if (cob * 16u + 0u < p.cout) {
        let co = cob * 16u + 0u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a0_0, b);
        store4(base, pix0 + 4u, a0_1, b);
    }
    if (cob * 16u + 1u < p.cout) {
        let co = cob * 16u + 1u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a1_0, b);
        store4(base, pix0 + 4u, a1_1, b);
    }
    if (cob * 16u + 2u < p.cout) {
        let co = cob * 16u + 2u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a2_0, b);
        store4(base, pix0 + 4u, a2_1, b);
    }
    if (cob * 16u + 3u < p.cout) {
        let co = cob * 16u + 3u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a3_0, b);
        store4(base, pix0 + 4u, a3_1, b);
    }
    if (cob * 16u + 4u < p.cout) {
        let co = cob * 16u + 4u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a4_0, b);
        store4(base, pix0 + 4u, a4_1, b);
    }
    if (cob * 16u + 5u < p.cout) {
        let co = cob * 16u + 5u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a5_0, b);
        store4(base, pix0 + 4u, a5_1, b);
    }
    if (cob * 16u + 6u < p.cout) {
        let co = cob * 16u + 6u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a6_0, b);
        store4(base, pix0 + 4u, a6_1, b);
    }
    if (cob * 16u + 7u < p.cout) {
        let co = cob * 16u + 7u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a7_0, b);
        store4(base, pix0 + 4u, a7_1, b);
    }
    if (cob * 16u + 8u < p.cout) {
        let co = cob * 16u + 8u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a8_0, b);
        store4(base, pix0 + 4u, a8_1, b);
    }
    if (cob * 16u + 9u < p.cout) {
        let co = cob * 16u + 9u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a9_0, b);
        store4(base, pix0 + 4u, a9_1, b);
    }
    if (cob * 16u + 10u < p.cout) {
        let co = cob * 16u + 10u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a10_0, b);
        store4(base, pix0 + 4u, a10_1, b);
    }
    if (cob * 16u + 11u < p.cout) {
        let co = cob * 16u + 11u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a11_0, b);
        store4(base, pix0 + 4u, a11_1, b);
    }
    if (cob * 16u + 12u < p.cout) {
        let co = cob * 16u + 12u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a12_0, b);
        store4(base, pix0 + 4u, a12_1, b);
    }
    if (cob * 16u + 13u < p.cout) {
        let co = cob * 16u + 13u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a13_0, b);
        store4(base, pix0 + 4u, a13_1, b);
    }
    if (cob * 16u + 14u < p.cout) {
        let co = cob * 16u + 14u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a14_0, b);
        store4(base, pix0 + 4u, a14_1, b);
    }
    if (cob * 16u + 15u < p.cout) {
        let co = cob * 16u + 15u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + wk.n) * p.cout + co) * plane_out + ky * p.wo + kx;
        store4(base, pix0 + 0u, a15_0, b);
        store4(base, pix0 + 4u, a15_1, b);
    }
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

// stylos-nn: 1x1 stride-1 unpadded convolution for CPU adapters, reading the input in place (generated
// by tools/gen_conv1x1.py; edit that): each invocation computes 32 output channels of one group x 8
// consecutive pixels, and the 32 weights of an input channel, the same for every lane of a subgroup,
// are loaded once per subgroup (one vec4 per lane) and shared with subgroupBroadcast, since CPU
// drivers run lane-varying storage loads one lane at a time. Needs subgroups of at least 8 lanes
// that share one channel block. conv2d_1x1_texture.wgsl is the faster one where rows are whole texels.
struct Params {
    cin: u32, cin_g: u32, cout: u32, cout_g: u32,
    hw: u32, hw4: u32, items: u32, ncob: u32,
    nblk: u32, n_img: u32, has_bias: u32, act: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// [n][cin][h * w / 4]
@group(0) @binding(1) var<storage, read> x: array<vec4f>;
// [groups][ncob][cin_g][32]
@group(0) @binding(2) var<storage, read> wp: array<vec4f>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.hw) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}

// acc[2c + h] holds pixels 4h .. 4h + 3 of channel c.
fn store_channel(acc: ptr<function, array<vec4f, 64>>, c: u32, g: u32, cob: u32, n: u32, x0: u32) {
    if (cob * 32u + c < p.cout_g) {
        let co = g * p.cout_g + cob * 32u + c;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = (n * p.cout + co) * p.hw;
        store4(base, x0, (*acc)[2u * c], b);
        store4(base, x0 + 4u, (*acc)[2u * c + 1u], b);
    }
}

@compute @workgroup_size(64)
fn conv1x1_subgroup(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.items, p.nblk, p.n_img);
    let g = wk.blk / p.ncob;
    let cob = wk.blk % p.ncob;
    let q0 = wk.item * 2u;
    var acc: array<vec4f, 64>;
    // The last item of a plane may reach past its end: clamp, the extra pixels are not stored.
    var xi = (wk.n * p.cin + g * p.cin_g) * p.hw4;
    let o0 = min(q0, p.hw4 - 1u);
    let o1 = min(q0 + 1u, p.hw4 - 1u);
    var wi = wk.blk * p.cin_g * 8u;
    for (var ci = 0u; ci < p.cin_g; ci++) {
        let gw = wp[wi + lane % 8u];
        let v0 = x[xi + o0];
        let v1 = x[xi + o1];
        let gw_0 = subgroupBroadcast(gw, 0u);
        let gw_1 = subgroupBroadcast(gw, 1u);
        let gw_2 = subgroupBroadcast(gw, 2u);
        let gw_3 = subgroupBroadcast(gw, 3u);
        let gw_4 = subgroupBroadcast(gw, 4u);
        let gw_5 = subgroupBroadcast(gw, 5u);
        let gw_6 = subgroupBroadcast(gw, 6u);
        let gw_7 = subgroupBroadcast(gw, 7u);
        acc[0] = fma(vec4f(gw_0.x), v0, acc[0]);
        acc[1] = fma(vec4f(gw_0.x), v1, acc[1]);
        acc[2] = fma(vec4f(gw_0.y), v0, acc[2]);
        acc[3] = fma(vec4f(gw_0.y), v1, acc[3]);
        acc[4] = fma(vec4f(gw_0.z), v0, acc[4]);
        acc[5] = fma(vec4f(gw_0.z), v1, acc[5]);
        acc[6] = fma(vec4f(gw_0.w), v0, acc[6]);
        acc[7] = fma(vec4f(gw_0.w), v1, acc[7]);
        acc[8] = fma(vec4f(gw_1.x), v0, acc[8]);
        acc[9] = fma(vec4f(gw_1.x), v1, acc[9]);
        acc[10] = fma(vec4f(gw_1.y), v0, acc[10]);
        acc[11] = fma(vec4f(gw_1.y), v1, acc[11]);
        acc[12] = fma(vec4f(gw_1.z), v0, acc[12]);
        acc[13] = fma(vec4f(gw_1.z), v1, acc[13]);
        acc[14] = fma(vec4f(gw_1.w), v0, acc[14]);
        acc[15] = fma(vec4f(gw_1.w), v1, acc[15]);
        acc[16] = fma(vec4f(gw_2.x), v0, acc[16]);
        acc[17] = fma(vec4f(gw_2.x), v1, acc[17]);
        acc[18] = fma(vec4f(gw_2.y), v0, acc[18]);
        acc[19] = fma(vec4f(gw_2.y), v1, acc[19]);
        acc[20] = fma(vec4f(gw_2.z), v0, acc[20]);
        acc[21] = fma(vec4f(gw_2.z), v1, acc[21]);
        acc[22] = fma(vec4f(gw_2.w), v0, acc[22]);
        acc[23] = fma(vec4f(gw_2.w), v1, acc[23]);
        acc[24] = fma(vec4f(gw_3.x), v0, acc[24]);
        acc[25] = fma(vec4f(gw_3.x), v1, acc[25]);
        acc[26] = fma(vec4f(gw_3.y), v0, acc[26]);
        acc[27] = fma(vec4f(gw_3.y), v1, acc[27]);
        acc[28] = fma(vec4f(gw_3.z), v0, acc[28]);
        acc[29] = fma(vec4f(gw_3.z), v1, acc[29]);
        acc[30] = fma(vec4f(gw_3.w), v0, acc[30]);
        acc[31] = fma(vec4f(gw_3.w), v1, acc[31]);
        acc[32] = fma(vec4f(gw_4.x), v0, acc[32]);
        acc[33] = fma(vec4f(gw_4.x), v1, acc[33]);
        acc[34] = fma(vec4f(gw_4.y), v0, acc[34]);
        acc[35] = fma(vec4f(gw_4.y), v1, acc[35]);
        acc[36] = fma(vec4f(gw_4.z), v0, acc[36]);
        acc[37] = fma(vec4f(gw_4.z), v1, acc[37]);
        acc[38] = fma(vec4f(gw_4.w), v0, acc[38]);
        acc[39] = fma(vec4f(gw_4.w), v1, acc[39]);
        acc[40] = fma(vec4f(gw_5.x), v0, acc[40]);
        acc[41] = fma(vec4f(gw_5.x), v1, acc[41]);
        acc[42] = fma(vec4f(gw_5.y), v0, acc[42]);
        acc[43] = fma(vec4f(gw_5.y), v1, acc[43]);
        acc[44] = fma(vec4f(gw_5.z), v0, acc[44]);
        acc[45] = fma(vec4f(gw_5.z), v1, acc[45]);
        acc[46] = fma(vec4f(gw_5.w), v0, acc[46]);
        acc[47] = fma(vec4f(gw_5.w), v1, acc[47]);
        acc[48] = fma(vec4f(gw_6.x), v0, acc[48]);
        acc[49] = fma(vec4f(gw_6.x), v1, acc[49]);
        acc[50] = fma(vec4f(gw_6.y), v0, acc[50]);
        acc[51] = fma(vec4f(gw_6.y), v1, acc[51]);
        acc[52] = fma(vec4f(gw_6.z), v0, acc[52]);
        acc[53] = fma(vec4f(gw_6.z), v1, acc[53]);
        acc[54] = fma(vec4f(gw_6.w), v0, acc[54]);
        acc[55] = fma(vec4f(gw_6.w), v1, acc[55]);
        acc[56] = fma(vec4f(gw_7.x), v0, acc[56]);
        acc[57] = fma(vec4f(gw_7.x), v1, acc[57]);
        acc[58] = fma(vec4f(gw_7.y), v0, acc[58]);
        acc[59] = fma(vec4f(gw_7.y), v1, acc[59]);
        acc[60] = fma(vec4f(gw_7.z), v0, acc[60]);
        acc[61] = fma(vec4f(gw_7.z), v1, acc[61]);
        acc[62] = fma(vec4f(gw_7.w), v0, acc[62]);
        acc[63] = fma(vec4f(gw_7.w), v1, acc[63]);
        xi += p.hw4;
        wi += 8u;
    }
    if (!wk.valid) {
        return;
    }
    let x0 = q0 * 4u;
    store_channel(&acc, 0u, g, cob, wk.n, x0);
    store_channel(&acc, 1u, g, cob, wk.n, x0);
    store_channel(&acc, 2u, g, cob, wk.n, x0);
    store_channel(&acc, 3u, g, cob, wk.n, x0);
    store_channel(&acc, 4u, g, cob, wk.n, x0);
    store_channel(&acc, 5u, g, cob, wk.n, x0);
    store_channel(&acc, 6u, g, cob, wk.n, x0);
    store_channel(&acc, 7u, g, cob, wk.n, x0);
    store_channel(&acc, 8u, g, cob, wk.n, x0);
    store_channel(&acc, 9u, g, cob, wk.n, x0);
    store_channel(&acc, 10u, g, cob, wk.n, x0);
    store_channel(&acc, 11u, g, cob, wk.n, x0);
    store_channel(&acc, 12u, g, cob, wk.n, x0);
    store_channel(&acc, 13u, g, cob, wk.n, x0);
    store_channel(&acc, 14u, g, cob, wk.n, x0);
    store_channel(&acc, 15u, g, cob, wk.n, x0);
    store_channel(&acc, 16u, g, cob, wk.n, x0);
    store_channel(&acc, 17u, g, cob, wk.n, x0);
    store_channel(&acc, 18u, g, cob, wk.n, x0);
    store_channel(&acc, 19u, g, cob, wk.n, x0);
    store_channel(&acc, 20u, g, cob, wk.n, x0);
    store_channel(&acc, 21u, g, cob, wk.n, x0);
    store_channel(&acc, 22u, g, cob, wk.n, x0);
    store_channel(&acc, 23u, g, cob, wk.n, x0);
    store_channel(&acc, 24u, g, cob, wk.n, x0);
    store_channel(&acc, 25u, g, cob, wk.n, x0);
    store_channel(&acc, 26u, g, cob, wk.n, x0);
    store_channel(&acc, 27u, g, cob, wk.n, x0);
    store_channel(&acc, 28u, g, cob, wk.n, x0);
    store_channel(&acc, 29u, g, cob, wk.n, x0);
    store_channel(&acc, 30u, g, cob, wk.n, x0);
    store_channel(&acc, 31u, g, cob, wk.n, x0);
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

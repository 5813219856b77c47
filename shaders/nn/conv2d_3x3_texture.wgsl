// stylos-nn: 3x3 stride-1 convolution (groups 1) on a pre-padded input: each invocation computes 8 output
// channels x 2 rows x 8 pixels, so every lane-varying load feeds many multiply-adds.
// Subgroup variant (generated from conv2d_3x3.wgsl by tools/gen_conv3x3_subgroup.py; edit those):
// each input channel's 72 weights are loaded once per subgroup, one per lane, and shared with
// subgroupBroadcast. Needs subgroups of at least 8 lanes that share one channel block.
// Texture variant (generated from the subgroup kernel by tools/gen_conv_texture.py; edit those): the
// padded input comes from a 3-D rgba32float texture (texel (x4, y, plane) = padded columns 4·x4..4·x4+3,
// see conv2d_pad_texture.wgsl) and the packed weights from a 64 KiB uniform block, and the output goes
// to a feature-map texture (texel (x4, y, plane) = output columns 4·x4..4·x4+3), because CPU drivers
// gather texels and uniforms but load storage buffers one lane at a time.
struct Params {
    cin: u32, cout: u32, ho: u32, wo: u32,
    hp: u32, wp4: u32, ncob: u32, xb: u32,
    rows_b: u32, n_img: u32, n0: u32, has_bias: u32,
    act: u32, cob0: u32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// [n][cin][hp][wp4] vec4s, zero or reflect padding already applied.
@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;
// [cout/8][cin][9][8]: the 8 output channels of a tap side by side.
@group(0) @binding(2) var<uniform> wf: array<vec4f, 4096>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var out: texture_storage_3d<rgba32float, write>;

const M: u32 = 8u;
const R: u32 = 2u;
const WG: u32 = 64u;

// Columns x0 .. x0 + 3 of output row `at.x` of plane `at.y` (one texel; columns past wo hold whatever
// the kernel computed there).
fn store4(at: vec2i, x0: u32, v: vec4f, b: f32) {
    if (x0 < p.wo) {
        let y = v + vec4f(b);
        textureStore(out, vec3i(i32(x0 / 4u), at.x, at.y), vec4f(activate(y.x, ACT), activate(y.y, ACT), activate(y.z, ACT), activate(y.w, ACT)));
    }
}

@compute @workgroup_size(64)
fn conv3x3_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.rows_b * p.xb, p.ncob, p.n_img);
    let n = wk.n;
    let cob = wk.blk + p.cob0;
    let it = wk.item;
    let oy0 = (it / p.xb) * R;
    let xq = (it % p.xb) * 2u;
    var a0_0_0 = vec4f(0.0);
    var a0_0_1 = vec4f(0.0);
    var a0_1_0 = vec4f(0.0);
    var a0_1_1 = vec4f(0.0);
    var a1_0_0 = vec4f(0.0);
    var a1_0_1 = vec4f(0.0);
    var a1_1_0 = vec4f(0.0);
    var a1_1_1 = vec4f(0.0);
    var a2_0_0 = vec4f(0.0);
    var a2_0_1 = vec4f(0.0);
    var a2_1_0 = vec4f(0.0);
    var a2_1_1 = vec4f(0.0);
    var a3_0_0 = vec4f(0.0);
    var a3_0_1 = vec4f(0.0);
    var a3_1_0 = vec4f(0.0);
    var a3_1_1 = vec4f(0.0);
    var a4_0_0 = vec4f(0.0);
    var a4_0_1 = vec4f(0.0);
    var a4_1_0 = vec4f(0.0);
    var a4_1_1 = vec4f(0.0);
    var a5_0_0 = vec4f(0.0);
    var a5_0_1 = vec4f(0.0);
    var a5_1_0 = vec4f(0.0);
    var a5_1_1 = vec4f(0.0);
    var a6_0_0 = vec4f(0.0);
    var a6_0_1 = vec4f(0.0);
    var a6_1_0 = vec4f(0.0);
    var a6_1_1 = vec4f(0.0);
    var a7_0_0 = vec4f(0.0);
    var a7_0_1 = vec4f(0.0);
    var a7_1_0 = vec4f(0.0);
    var a7_1_1 = vec4f(0.0);
    var layer = i32(n * p.cin);
    let ty = i32(oy0);
    let tx = i32(xq);
    var wi = wk.blk * p.cin * 9u * 2u;
    for (var ci = 0u; ci < p.cin; ci++) {
        let r0_0 = textureLoad(xt, vec3i(tx + 0, ty + 0, layer));
        let r0_1 = textureLoad(xt, vec3i(tx + 1, ty + 0, layer));
        let r0_2 = textureLoad(xt, vec3i(tx + 2, ty + 0, layer));
        let r1_0 = textureLoad(xt, vec3i(tx + 0, ty + 1, layer));
        let r1_1 = textureLoad(xt, vec3i(tx + 1, ty + 1, layer));
        let r1_2 = textureLoad(xt, vec3i(tx + 2, ty + 1, layer));
        let r2_0 = textureLoad(xt, vec3i(tx + 0, ty + 2, layer));
        let r2_1 = textureLoad(xt, vec3i(tx + 1, ty + 2, layer));
        let r2_2 = textureLoad(xt, vec3i(tx + 2, ty + 2, layer));
        let r3_0 = textureLoad(xt, vec3i(tx + 0, ty + 3, layer));
        let r3_1 = textureLoad(xt, vec3i(tx + 1, ty + 3, layer));
        let r3_2 = textureLoad(xt, vec3i(tx + 2, ty + 3, layer));
        let g0 = wf[wi + 0u + lane % 8u];
        let g1 = wf[wi + 8u + lane % 8u];
        let g2 = wf[wi + 16u + lane % 8u];
        let w0_t0 = vec4f(subgroupBroadcast(g0.x, 0u), subgroupBroadcast(g0.y, 0u), subgroupBroadcast(g0.z, 0u), subgroupBroadcast(g0.w, 0u));
        let w1_t0 = vec4f(subgroupBroadcast(g0.x, 1u), subgroupBroadcast(g0.y, 1u), subgroupBroadcast(g0.z, 1u), subgroupBroadcast(g0.w, 1u));
        let v0_0_t0 = r0_0;
        let v0_1_t0 = r0_1;
        let v1_0_t0 = r1_0;
        let v1_1_t0 = r1_1;
        let w0_t1 = vec4f(subgroupBroadcast(g0.x, 2u), subgroupBroadcast(g0.y, 2u), subgroupBroadcast(g0.z, 2u), subgroupBroadcast(g0.w, 2u));
        let w1_t1 = vec4f(subgroupBroadcast(g0.x, 3u), subgroupBroadcast(g0.y, 3u), subgroupBroadcast(g0.z, 3u), subgroupBroadcast(g0.w, 3u));
        let v0_0_t1 = vec4f(r0_0.yzw, r0_1.x);
        let v0_1_t1 = vec4f(r0_1.yzw, r0_2.x);
        let v1_0_t1 = vec4f(r1_0.yzw, r1_1.x);
        let v1_1_t1 = vec4f(r1_1.yzw, r1_2.x);
        let w0_t2 = vec4f(subgroupBroadcast(g0.x, 4u), subgroupBroadcast(g0.y, 4u), subgroupBroadcast(g0.z, 4u), subgroupBroadcast(g0.w, 4u));
        let w1_t2 = vec4f(subgroupBroadcast(g0.x, 5u), subgroupBroadcast(g0.y, 5u), subgroupBroadcast(g0.z, 5u), subgroupBroadcast(g0.w, 5u));
        let v0_0_t2 = vec4f(r0_0.zw, r0_1.xy);
        let v0_1_t2 = vec4f(r0_1.zw, r0_2.xy);
        let v1_0_t2 = vec4f(r1_0.zw, r1_1.xy);
        let v1_1_t2 = vec4f(r1_1.zw, r1_2.xy);
        let w0_t3 = vec4f(subgroupBroadcast(g0.x, 6u), subgroupBroadcast(g0.y, 6u), subgroupBroadcast(g0.z, 6u), subgroupBroadcast(g0.w, 6u));
        let w1_t3 = vec4f(subgroupBroadcast(g0.x, 7u), subgroupBroadcast(g0.y, 7u), subgroupBroadcast(g0.z, 7u), subgroupBroadcast(g0.w, 7u));
        let v0_0_t3 = r1_0;
        let v0_1_t3 = r1_1;
        let v1_0_t3 = r2_0;
        let v1_1_t3 = r2_1;
        let w0_t4 = vec4f(subgroupBroadcast(g1.x, 0u), subgroupBroadcast(g1.y, 0u), subgroupBroadcast(g1.z, 0u), subgroupBroadcast(g1.w, 0u));
        let w1_t4 = vec4f(subgroupBroadcast(g1.x, 1u), subgroupBroadcast(g1.y, 1u), subgroupBroadcast(g1.z, 1u), subgroupBroadcast(g1.w, 1u));
        let v0_0_t4 = vec4f(r1_0.yzw, r1_1.x);
        let v0_1_t4 = vec4f(r1_1.yzw, r1_2.x);
        let v1_0_t4 = vec4f(r2_0.yzw, r2_1.x);
        let v1_1_t4 = vec4f(r2_1.yzw, r2_2.x);
        let w0_t5 = vec4f(subgroupBroadcast(g1.x, 2u), subgroupBroadcast(g1.y, 2u), subgroupBroadcast(g1.z, 2u), subgroupBroadcast(g1.w, 2u));
        let w1_t5 = vec4f(subgroupBroadcast(g1.x, 3u), subgroupBroadcast(g1.y, 3u), subgroupBroadcast(g1.z, 3u), subgroupBroadcast(g1.w, 3u));
        let v0_0_t5 = vec4f(r1_0.zw, r1_1.xy);
        let v0_1_t5 = vec4f(r1_1.zw, r1_2.xy);
        let v1_0_t5 = vec4f(r2_0.zw, r2_1.xy);
        let v1_1_t5 = vec4f(r2_1.zw, r2_2.xy);
        let w0_t6 = vec4f(subgroupBroadcast(g1.x, 4u), subgroupBroadcast(g1.y, 4u), subgroupBroadcast(g1.z, 4u), subgroupBroadcast(g1.w, 4u));
        let w1_t6 = vec4f(subgroupBroadcast(g1.x, 5u), subgroupBroadcast(g1.y, 5u), subgroupBroadcast(g1.z, 5u), subgroupBroadcast(g1.w, 5u));
        let v0_0_t6 = r2_0;
        let v0_1_t6 = r2_1;
        let v1_0_t6 = r3_0;
        let v1_1_t6 = r3_1;
        let w0_t7 = vec4f(subgroupBroadcast(g1.x, 6u), subgroupBroadcast(g1.y, 6u), subgroupBroadcast(g1.z, 6u), subgroupBroadcast(g1.w, 6u));
        let w1_t7 = vec4f(subgroupBroadcast(g1.x, 7u), subgroupBroadcast(g1.y, 7u), subgroupBroadcast(g1.z, 7u), subgroupBroadcast(g1.w, 7u));
        let v0_0_t7 = vec4f(r2_0.yzw, r2_1.x);
        let v0_1_t7 = vec4f(r2_1.yzw, r2_2.x);
        let v1_0_t7 = vec4f(r3_0.yzw, r3_1.x);
        let v1_1_t7 = vec4f(r3_1.yzw, r3_2.x);
        let w0_t8 = vec4f(subgroupBroadcast(g2.x, 0u), subgroupBroadcast(g2.y, 0u), subgroupBroadcast(g2.z, 0u), subgroupBroadcast(g2.w, 0u));
        let w1_t8 = vec4f(subgroupBroadcast(g2.x, 1u), subgroupBroadcast(g2.y, 1u), subgroupBroadcast(g2.z, 1u), subgroupBroadcast(g2.w, 1u));
        let v0_0_t8 = vec4f(r2_0.zw, r2_1.xy);
        let v0_1_t8 = vec4f(r2_1.zw, r2_2.xy);
        let v1_0_t8 = vec4f(r3_0.zw, r3_1.xy);
        let v1_1_t8 = vec4f(r3_1.zw, r3_2.xy);
        a0_0_0 = fma(vec4f(w0_t0.x), v0_0_t0, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t0.y), v0_0_t0, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t1.x), v0_0_t1, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t1.y), v0_0_t1, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t2.x), v0_0_t2, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t2.y), v0_0_t2, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t3.x), v0_0_t3, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t3.y), v0_0_t3, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t4.x), v0_0_t4, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t4.y), v0_0_t4, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t5.x), v0_0_t5, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t5.y), v0_0_t5, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t6.x), v0_0_t6, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t6.y), v0_0_t6, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t7.x), v0_0_t7, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t7.y), v0_0_t7, a1_0_0);
        a0_0_0 = fma(vec4f(w0_t8.x), v0_0_t8, a0_0_0);
        a1_0_0 = fma(vec4f(w0_t8.y), v0_0_t8, a1_0_0);
        a2_0_0 = fma(vec4f(w0_t0.z), v0_0_t0, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t0.w), v0_0_t0, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t1.z), v0_0_t1, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t1.w), v0_0_t1, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t2.z), v0_0_t2, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t2.w), v0_0_t2, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t3.z), v0_0_t3, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t3.w), v0_0_t3, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t4.z), v0_0_t4, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t4.w), v0_0_t4, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t5.z), v0_0_t5, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t5.w), v0_0_t5, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t6.z), v0_0_t6, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t6.w), v0_0_t6, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t7.z), v0_0_t7, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t7.w), v0_0_t7, a3_0_0);
        a2_0_0 = fma(vec4f(w0_t8.z), v0_0_t8, a2_0_0);
        a3_0_0 = fma(vec4f(w0_t8.w), v0_0_t8, a3_0_0);
        a4_0_0 = fma(vec4f(w1_t0.x), v0_0_t0, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t0.y), v0_0_t0, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t1.x), v0_0_t1, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t1.y), v0_0_t1, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t2.x), v0_0_t2, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t2.y), v0_0_t2, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t3.x), v0_0_t3, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t3.y), v0_0_t3, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t4.x), v0_0_t4, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t4.y), v0_0_t4, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t5.x), v0_0_t5, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t5.y), v0_0_t5, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t6.x), v0_0_t6, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t6.y), v0_0_t6, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t7.x), v0_0_t7, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t7.y), v0_0_t7, a5_0_0);
        a4_0_0 = fma(vec4f(w1_t8.x), v0_0_t8, a4_0_0);
        a5_0_0 = fma(vec4f(w1_t8.y), v0_0_t8, a5_0_0);
        a6_0_0 = fma(vec4f(w1_t0.z), v0_0_t0, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t0.w), v0_0_t0, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t1.z), v0_0_t1, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t1.w), v0_0_t1, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t2.z), v0_0_t2, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t2.w), v0_0_t2, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t3.z), v0_0_t3, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t3.w), v0_0_t3, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t4.z), v0_0_t4, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t4.w), v0_0_t4, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t5.z), v0_0_t5, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t5.w), v0_0_t5, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t6.z), v0_0_t6, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t6.w), v0_0_t6, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t7.z), v0_0_t7, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t7.w), v0_0_t7, a7_0_0);
        a6_0_0 = fma(vec4f(w1_t8.z), v0_0_t8, a6_0_0);
        a7_0_0 = fma(vec4f(w1_t8.w), v0_0_t8, a7_0_0);
        a0_0_1 = fma(vec4f(w0_t0.x), v0_1_t0, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t0.y), v0_1_t0, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t1.x), v0_1_t1, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t1.y), v0_1_t1, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t2.x), v0_1_t2, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t2.y), v0_1_t2, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t3.x), v0_1_t3, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t3.y), v0_1_t3, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t4.x), v0_1_t4, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t4.y), v0_1_t4, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t5.x), v0_1_t5, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t5.y), v0_1_t5, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t6.x), v0_1_t6, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t6.y), v0_1_t6, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t7.x), v0_1_t7, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t7.y), v0_1_t7, a1_0_1);
        a0_0_1 = fma(vec4f(w0_t8.x), v0_1_t8, a0_0_1);
        a1_0_1 = fma(vec4f(w0_t8.y), v0_1_t8, a1_0_1);
        a2_0_1 = fma(vec4f(w0_t0.z), v0_1_t0, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t0.w), v0_1_t0, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t1.z), v0_1_t1, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t1.w), v0_1_t1, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t2.z), v0_1_t2, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t2.w), v0_1_t2, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t3.z), v0_1_t3, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t3.w), v0_1_t3, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t4.z), v0_1_t4, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t4.w), v0_1_t4, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t5.z), v0_1_t5, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t5.w), v0_1_t5, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t6.z), v0_1_t6, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t6.w), v0_1_t6, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t7.z), v0_1_t7, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t7.w), v0_1_t7, a3_0_1);
        a2_0_1 = fma(vec4f(w0_t8.z), v0_1_t8, a2_0_1);
        a3_0_1 = fma(vec4f(w0_t8.w), v0_1_t8, a3_0_1);
        a4_0_1 = fma(vec4f(w1_t0.x), v0_1_t0, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t0.y), v0_1_t0, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t1.x), v0_1_t1, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t1.y), v0_1_t1, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t2.x), v0_1_t2, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t2.y), v0_1_t2, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t3.x), v0_1_t3, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t3.y), v0_1_t3, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t4.x), v0_1_t4, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t4.y), v0_1_t4, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t5.x), v0_1_t5, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t5.y), v0_1_t5, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t6.x), v0_1_t6, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t6.y), v0_1_t6, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t7.x), v0_1_t7, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t7.y), v0_1_t7, a5_0_1);
        a4_0_1 = fma(vec4f(w1_t8.x), v0_1_t8, a4_0_1);
        a5_0_1 = fma(vec4f(w1_t8.y), v0_1_t8, a5_0_1);
        a6_0_1 = fma(vec4f(w1_t0.z), v0_1_t0, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t0.w), v0_1_t0, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t1.z), v0_1_t1, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t1.w), v0_1_t1, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t2.z), v0_1_t2, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t2.w), v0_1_t2, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t3.z), v0_1_t3, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t3.w), v0_1_t3, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t4.z), v0_1_t4, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t4.w), v0_1_t4, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t5.z), v0_1_t5, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t5.w), v0_1_t5, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t6.z), v0_1_t6, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t6.w), v0_1_t6, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t7.z), v0_1_t7, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t7.w), v0_1_t7, a7_0_1);
        a6_0_1 = fma(vec4f(w1_t8.z), v0_1_t8, a6_0_1);
        a7_0_1 = fma(vec4f(w1_t8.w), v0_1_t8, a7_0_1);
        a0_1_0 = fma(vec4f(w0_t0.x), v1_0_t0, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t0.y), v1_0_t0, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t1.x), v1_0_t1, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t1.y), v1_0_t1, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t2.x), v1_0_t2, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t2.y), v1_0_t2, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t3.x), v1_0_t3, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t3.y), v1_0_t3, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t4.x), v1_0_t4, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t4.y), v1_0_t4, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t5.x), v1_0_t5, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t5.y), v1_0_t5, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t6.x), v1_0_t6, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t6.y), v1_0_t6, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t7.x), v1_0_t7, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t7.y), v1_0_t7, a1_1_0);
        a0_1_0 = fma(vec4f(w0_t8.x), v1_0_t8, a0_1_0);
        a1_1_0 = fma(vec4f(w0_t8.y), v1_0_t8, a1_1_0);
        a2_1_0 = fma(vec4f(w0_t0.z), v1_0_t0, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t0.w), v1_0_t0, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t1.z), v1_0_t1, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t1.w), v1_0_t1, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t2.z), v1_0_t2, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t2.w), v1_0_t2, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t3.z), v1_0_t3, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t3.w), v1_0_t3, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t4.z), v1_0_t4, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t4.w), v1_0_t4, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t5.z), v1_0_t5, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t5.w), v1_0_t5, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t6.z), v1_0_t6, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t6.w), v1_0_t6, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t7.z), v1_0_t7, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t7.w), v1_0_t7, a3_1_0);
        a2_1_0 = fma(vec4f(w0_t8.z), v1_0_t8, a2_1_0);
        a3_1_0 = fma(vec4f(w0_t8.w), v1_0_t8, a3_1_0);
        a4_1_0 = fma(vec4f(w1_t0.x), v1_0_t0, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t0.y), v1_0_t0, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t1.x), v1_0_t1, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t1.y), v1_0_t1, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t2.x), v1_0_t2, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t2.y), v1_0_t2, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t3.x), v1_0_t3, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t3.y), v1_0_t3, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t4.x), v1_0_t4, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t4.y), v1_0_t4, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t5.x), v1_0_t5, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t5.y), v1_0_t5, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t6.x), v1_0_t6, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t6.y), v1_0_t6, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t7.x), v1_0_t7, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t7.y), v1_0_t7, a5_1_0);
        a4_1_0 = fma(vec4f(w1_t8.x), v1_0_t8, a4_1_0);
        a5_1_0 = fma(vec4f(w1_t8.y), v1_0_t8, a5_1_0);
        a6_1_0 = fma(vec4f(w1_t0.z), v1_0_t0, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t0.w), v1_0_t0, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t1.z), v1_0_t1, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t1.w), v1_0_t1, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t2.z), v1_0_t2, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t2.w), v1_0_t2, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t3.z), v1_0_t3, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t3.w), v1_0_t3, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t4.z), v1_0_t4, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t4.w), v1_0_t4, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t5.z), v1_0_t5, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t5.w), v1_0_t5, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t6.z), v1_0_t6, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t6.w), v1_0_t6, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t7.z), v1_0_t7, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t7.w), v1_0_t7, a7_1_0);
        a6_1_0 = fma(vec4f(w1_t8.z), v1_0_t8, a6_1_0);
        a7_1_0 = fma(vec4f(w1_t8.w), v1_0_t8, a7_1_0);
        a0_1_1 = fma(vec4f(w0_t0.x), v1_1_t0, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t0.y), v1_1_t0, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t1.x), v1_1_t1, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t1.y), v1_1_t1, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t2.x), v1_1_t2, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t2.y), v1_1_t2, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t3.x), v1_1_t3, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t3.y), v1_1_t3, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t4.x), v1_1_t4, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t4.y), v1_1_t4, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t5.x), v1_1_t5, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t5.y), v1_1_t5, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t6.x), v1_1_t6, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t6.y), v1_1_t6, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t7.x), v1_1_t7, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t7.y), v1_1_t7, a1_1_1);
        a0_1_1 = fma(vec4f(w0_t8.x), v1_1_t8, a0_1_1);
        a1_1_1 = fma(vec4f(w0_t8.y), v1_1_t8, a1_1_1);
        a2_1_1 = fma(vec4f(w0_t0.z), v1_1_t0, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t0.w), v1_1_t0, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t1.z), v1_1_t1, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t1.w), v1_1_t1, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t2.z), v1_1_t2, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t2.w), v1_1_t2, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t3.z), v1_1_t3, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t3.w), v1_1_t3, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t4.z), v1_1_t4, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t4.w), v1_1_t4, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t5.z), v1_1_t5, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t5.w), v1_1_t5, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t6.z), v1_1_t6, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t6.w), v1_1_t6, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t7.z), v1_1_t7, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t7.w), v1_1_t7, a3_1_1);
        a2_1_1 = fma(vec4f(w0_t8.z), v1_1_t8, a2_1_1);
        a3_1_1 = fma(vec4f(w0_t8.w), v1_1_t8, a3_1_1);
        a4_1_1 = fma(vec4f(w1_t0.x), v1_1_t0, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t0.y), v1_1_t0, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t1.x), v1_1_t1, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t1.y), v1_1_t1, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t2.x), v1_1_t2, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t2.y), v1_1_t2, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t3.x), v1_1_t3, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t3.y), v1_1_t3, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t4.x), v1_1_t4, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t4.y), v1_1_t4, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t5.x), v1_1_t5, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t5.y), v1_1_t5, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t6.x), v1_1_t6, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t6.y), v1_1_t6, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t7.x), v1_1_t7, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t7.y), v1_1_t7, a5_1_1);
        a4_1_1 = fma(vec4f(w1_t8.x), v1_1_t8, a4_1_1);
        a5_1_1 = fma(vec4f(w1_t8.y), v1_1_t8, a5_1_1);
        a6_1_1 = fma(vec4f(w1_t0.z), v1_1_t0, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t0.w), v1_1_t0, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t1.z), v1_1_t1, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t1.w), v1_1_t1, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t2.z), v1_1_t2, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t2.w), v1_1_t2, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t3.z), v1_1_t3, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t3.w), v1_1_t3, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t4.z), v1_1_t4, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t4.w), v1_1_t4, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t5.z), v1_1_t5, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t5.w), v1_1_t5, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t6.z), v1_1_t6, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t6.w), v1_1_t6, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t7.z), v1_1_t7, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t7.w), v1_1_t7, a7_1_1);
        a6_1_1 = fma(vec4f(w1_t8.z), v1_1_t8, a6_1_1);
        a7_1_1 = fma(vec4f(w1_t8.w), v1_1_t8, a7_1_1);
        layer += 1;
        wi += 18u;
    }
    if (!wk.valid) {
        return;
    }
    let x0 = xq * 4u;
    if (cob * M + 0u < p.cout) {
        let co = cob * M + 0u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a0_0_0, b);
            store4(rb, x0 + 4u, a0_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a0_1_0, b);
            store4(rb, x0 + 4u, a0_1_1, b);
        }
    }
    if (cob * M + 1u < p.cout) {
        let co = cob * M + 1u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a1_0_0, b);
            store4(rb, x0 + 4u, a1_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a1_1_0, b);
            store4(rb, x0 + 4u, a1_1_1, b);
        }
    }
    if (cob * M + 2u < p.cout) {
        let co = cob * M + 2u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a2_0_0, b);
            store4(rb, x0 + 4u, a2_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a2_1_0, b);
            store4(rb, x0 + 4u, a2_1_1, b);
        }
    }
    if (cob * M + 3u < p.cout) {
        let co = cob * M + 3u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a3_0_0, b);
            store4(rb, x0 + 4u, a3_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a3_1_0, b);
            store4(rb, x0 + 4u, a3_1_1, b);
        }
    }
    if (cob * M + 4u < p.cout) {
        let co = cob * M + 4u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a4_0_0, b);
            store4(rb, x0 + 4u, a4_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a4_1_0, b);
            store4(rb, x0 + 4u, a4_1_1, b);
        }
    }
    if (cob * M + 5u < p.cout) {
        let co = cob * M + 5u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a5_0_0, b);
            store4(rb, x0 + 4u, a5_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a5_1_0, b);
            store4(rb, x0 + 4u, a5_1_1, b);
        }
    }
    if (cob * M + 6u < p.cout) {
        let co = cob * M + 6u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a6_0_0, b);
            store4(rb, x0 + 4u, a6_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a6_1_0, b);
            store4(rb, x0 + 4u, a6_1_1, b);
        }
    }
    if (cob * M + 7u < p.cout) {
        let co = cob * M + 7u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let plane = i32((p.n0 + n) * p.cout + co);
        if (oy0 + 0u < p.ho) {
            let rb = vec2i(i32(oy0 + 0u), plane);
            store4(rb, x0 + 0u, a7_0_0, b);
            store4(rb, x0 + 4u, a7_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = vec2i(i32(oy0 + 1u), plane);
            store4(rb, x0 + 0u, a7_1_0, b);
            store4(rb, x0 + 4u, a7_1_1, b);
        }
    }
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

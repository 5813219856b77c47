// stylos-nn: 3x3 stride-1 convolution (groups 1) on a pre-padded input: each invocation computes 8 output
// channels x 2 rows x 8 pixels, so every lane-varying load feeds many multiply-adds.
// Subgroup variant (generated from conv2d_3x3.wgsl by tools/gen_conv3x3_subgroup.py; edit those):
// each input channel's 72 weights are loaded once per subgroup, one per lane, and shared with
// subgroupBroadcast. Needs subgroups of at least 8 lanes that share one channel block.
struct Params {
    cin: u32, cout: u32, ho: u32, wo: u32,
    hp: u32, wp4: u32, ncob: u32, xb: u32,
    rows_b: u32, n_img: u32, n0: u32, has_bias: u32,
    act: u32, _p0: u32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// [n][cin][hp][wp4] vec4s, zero or reflect padding already applied.
@group(0) @binding(1) var<storage, read> xp: array<vec4f>;
// [cout/8][cin][9][8]: the 8 output channels of a tap side by side.
@group(0) @binding(2) var<storage, read> wf: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const M: u32 = 8u;
const R: u32 = 2u;
const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.wo) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}

@compute @workgroup_size(64)
fn conv3x3_subgroup(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.rows_b * p.xb, p.ncob, p.n_img);
    let n = wk.n;
    let cob = wk.blk;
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
    let plane = p.hp * p.wp4;
    var xi = (n * p.cin * p.hp + oy0) * p.wp4 + xq;
    var wi = cob * p.cin * 9u * 2u;
    for (var ci = 0u; ci < p.cin; ci++) {
        let r0_0 = xp[xi + 0u];
        let r0_1 = xp[xi + 1u];
        let r0_2 = xp[xi + 2u];
        let r1_0 = xp[xi + 1u * p.wp4 + 0u];
        let r1_1 = xp[xi + 1u * p.wp4 + 1u];
        let r1_2 = xp[xi + 1u * p.wp4 + 2u];
        let r2_0 = xp[xi + 2u * p.wp4 + 0u];
        let r2_1 = xp[xi + 2u * p.wp4 + 1u];
        let r2_2 = xp[xi + 2u * p.wp4 + 2u];
        let r3_0 = xp[xi + 3u * p.wp4 + 0u];
        let r3_1 = xp[xi + 3u * p.wp4 + 1u];
        let r3_2 = xp[xi + 3u * p.wp4 + 2u];
        let wl = wi * 4u + lane % 8u;
        let s0 = wf[wl + 0u];
        let s1 = wf[wl + 8u];
        let s2 = wf[wl + 16u];
        let s3 = wf[wl + 24u];
        let s4 = wf[wl + 32u];
        let s5 = wf[wl + 40u];
        let s6 = wf[wl + 48u];
        let s7 = wf[wl + 56u];
        let s8 = wf[wl + 64u];
        let w0_t0 = vec4f(subgroupBroadcast(s0, 0u), subgroupBroadcast(s0, 1u), subgroupBroadcast(s0, 2u), subgroupBroadcast(s0, 3u));
        let w1_t0 = vec4f(subgroupBroadcast(s0, 4u), subgroupBroadcast(s0, 5u), subgroupBroadcast(s0, 6u), subgroupBroadcast(s0, 7u));
        let v0_0_t0 = r0_0;
        let v0_1_t0 = r0_1;
        let v1_0_t0 = r1_0;
        let v1_1_t0 = r1_1;
        let w0_t1 = vec4f(subgroupBroadcast(s1, 0u), subgroupBroadcast(s1, 1u), subgroupBroadcast(s1, 2u), subgroupBroadcast(s1, 3u));
        let w1_t1 = vec4f(subgroupBroadcast(s1, 4u), subgroupBroadcast(s1, 5u), subgroupBroadcast(s1, 6u), subgroupBroadcast(s1, 7u));
        let v0_0_t1 = vec4f(r0_0.yzw, r0_1.x);
        let v0_1_t1 = vec4f(r0_1.yzw, r0_2.x);
        let v1_0_t1 = vec4f(r1_0.yzw, r1_1.x);
        let v1_1_t1 = vec4f(r1_1.yzw, r1_2.x);
        let w0_t2 = vec4f(subgroupBroadcast(s2, 0u), subgroupBroadcast(s2, 1u), subgroupBroadcast(s2, 2u), subgroupBroadcast(s2, 3u));
        let w1_t2 = vec4f(subgroupBroadcast(s2, 4u), subgroupBroadcast(s2, 5u), subgroupBroadcast(s2, 6u), subgroupBroadcast(s2, 7u));
        let v0_0_t2 = vec4f(r0_0.zw, r0_1.xy);
        let v0_1_t2 = vec4f(r0_1.zw, r0_2.xy);
        let v1_0_t2 = vec4f(r1_0.zw, r1_1.xy);
        let v1_1_t2 = vec4f(r1_1.zw, r1_2.xy);
        let w0_t3 = vec4f(subgroupBroadcast(s3, 0u), subgroupBroadcast(s3, 1u), subgroupBroadcast(s3, 2u), subgroupBroadcast(s3, 3u));
        let w1_t3 = vec4f(subgroupBroadcast(s3, 4u), subgroupBroadcast(s3, 5u), subgroupBroadcast(s3, 6u), subgroupBroadcast(s3, 7u));
        let v0_0_t3 = r1_0;
        let v0_1_t3 = r1_1;
        let v1_0_t3 = r2_0;
        let v1_1_t3 = r2_1;
        let w0_t4 = vec4f(subgroupBroadcast(s4, 0u), subgroupBroadcast(s4, 1u), subgroupBroadcast(s4, 2u), subgroupBroadcast(s4, 3u));
        let w1_t4 = vec4f(subgroupBroadcast(s4, 4u), subgroupBroadcast(s4, 5u), subgroupBroadcast(s4, 6u), subgroupBroadcast(s4, 7u));
        let v0_0_t4 = vec4f(r1_0.yzw, r1_1.x);
        let v0_1_t4 = vec4f(r1_1.yzw, r1_2.x);
        let v1_0_t4 = vec4f(r2_0.yzw, r2_1.x);
        let v1_1_t4 = vec4f(r2_1.yzw, r2_2.x);
        let w0_t5 = vec4f(subgroupBroadcast(s5, 0u), subgroupBroadcast(s5, 1u), subgroupBroadcast(s5, 2u), subgroupBroadcast(s5, 3u));
        let w1_t5 = vec4f(subgroupBroadcast(s5, 4u), subgroupBroadcast(s5, 5u), subgroupBroadcast(s5, 6u), subgroupBroadcast(s5, 7u));
        let v0_0_t5 = vec4f(r1_0.zw, r1_1.xy);
        let v0_1_t5 = vec4f(r1_1.zw, r1_2.xy);
        let v1_0_t5 = vec4f(r2_0.zw, r2_1.xy);
        let v1_1_t5 = vec4f(r2_1.zw, r2_2.xy);
        let w0_t6 = vec4f(subgroupBroadcast(s6, 0u), subgroupBroadcast(s6, 1u), subgroupBroadcast(s6, 2u), subgroupBroadcast(s6, 3u));
        let w1_t6 = vec4f(subgroupBroadcast(s6, 4u), subgroupBroadcast(s6, 5u), subgroupBroadcast(s6, 6u), subgroupBroadcast(s6, 7u));
        let v0_0_t6 = r2_0;
        let v0_1_t6 = r2_1;
        let v1_0_t6 = r3_0;
        let v1_1_t6 = r3_1;
        let w0_t7 = vec4f(subgroupBroadcast(s7, 0u), subgroupBroadcast(s7, 1u), subgroupBroadcast(s7, 2u), subgroupBroadcast(s7, 3u));
        let w1_t7 = vec4f(subgroupBroadcast(s7, 4u), subgroupBroadcast(s7, 5u), subgroupBroadcast(s7, 6u), subgroupBroadcast(s7, 7u));
        let v0_0_t7 = vec4f(r2_0.yzw, r2_1.x);
        let v0_1_t7 = vec4f(r2_1.yzw, r2_2.x);
        let v1_0_t7 = vec4f(r3_0.yzw, r3_1.x);
        let v1_1_t7 = vec4f(r3_1.yzw, r3_2.x);
        let w0_t8 = vec4f(subgroupBroadcast(s8, 0u), subgroupBroadcast(s8, 1u), subgroupBroadcast(s8, 2u), subgroupBroadcast(s8, 3u));
        let w1_t8 = vec4f(subgroupBroadcast(s8, 4u), subgroupBroadcast(s8, 5u), subgroupBroadcast(s8, 6u), subgroupBroadcast(s8, 7u));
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
        xi += plane;
        wi += 18u;
    }
    if (!wk.valid) {
        return;
    }
    let hw = p.ho * p.wo;
    let x0 = xq * 4u;
    if (cob * M + 0u < p.cout) {
        let co = cob * M + 0u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a0_0_0, b);
            store4(rb, x0 + 4u, a0_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a0_1_0, b);
            store4(rb, x0 + 4u, a0_1_1, b);
        }
    }
    if (cob * M + 1u < p.cout) {
        let co = cob * M + 1u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a1_0_0, b);
            store4(rb, x0 + 4u, a1_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a1_1_0, b);
            store4(rb, x0 + 4u, a1_1_1, b);
        }
    }
    if (cob * M + 2u < p.cout) {
        let co = cob * M + 2u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a2_0_0, b);
            store4(rb, x0 + 4u, a2_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a2_1_0, b);
            store4(rb, x0 + 4u, a2_1_1, b);
        }
    }
    if (cob * M + 3u < p.cout) {
        let co = cob * M + 3u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a3_0_0, b);
            store4(rb, x0 + 4u, a3_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a3_1_0, b);
            store4(rb, x0 + 4u, a3_1_1, b);
        }
    }
    if (cob * M + 4u < p.cout) {
        let co = cob * M + 4u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a4_0_0, b);
            store4(rb, x0 + 4u, a4_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a4_1_0, b);
            store4(rb, x0 + 4u, a4_1_1, b);
        }
    }
    if (cob * M + 5u < p.cout) {
        let co = cob * M + 5u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a5_0_0, b);
            store4(rb, x0 + 4u, a5_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a5_1_0, b);
            store4(rb, x0 + 4u, a5_1_1, b);
        }
    }
    if (cob * M + 6u < p.cout) {
        let co = cob * M + 6u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a6_0_0, b);
            store4(rb, x0 + 4u, a6_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a6_1_0, b);
            store4(rb, x0 + 4u, a6_1_1, b);
        }
    }
    if (cob * M + 7u < p.cout) {
        let co = cob * M + 7u;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = ((p.n0 + n) * p.cout + co) * hw;
        if (oy0 + 0u < p.ho) {
            let rb = base + (oy0 + 0u) * p.wo;
            store4(rb, x0 + 0u, a7_0_0, b);
            store4(rb, x0 + 4u, a7_0_1, b);
        }
        if (oy0 + 1u < p.ho) {
            let rb = base + (oy0 + 1u) * p.wo;
            store4(rb, x0 + 0u, a7_1_0, b);
            store4(rb, x0 + 4u, a7_1_1, b);
        }
    }
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

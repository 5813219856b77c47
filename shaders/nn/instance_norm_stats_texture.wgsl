// stylos-nn: instance_norm_stats4.wgsl on a feature-map texture (texel (x4, y, plane) = columns
// 4·x4 .. 4·x4 + 3 of row y; columns past w are ignored): texel fetches are vector gathers on CPU
// drivers, where each storage load runs one lane at a time. One workgroup per group: plane `group` of
// each image (segs = 1), or channel `group` of all `segs` images. Sums about a shift, as there. A
// workgroup is one subgroup of 8 lanes (feature-map textures exist only on adapters with them), reduced
// with subgroupAdd: on lavapipe a workgroup-memory tree with barriers cost more than the fetches.
struct StatsParams { c: u32, h: u32, w: u32, segs: u32, groups: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> sp: StatsParams;
@group(0) @binding(1) var sx: texture_storage_3d<rgba32float, read>;
@group(0) @binding(2) var<storage, read_write> mean_out: array<f32>;
@group(0) @binding(3) var<storage, read_write> var_out: array<f32>;

const LANES: u32 = 8u;

@compute @workgroup_size(8)
fn stats_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let gi = wg.x + wg.y * nwg.x;
    if (gi >= sp.groups) {
        return;
    }
    let w4 = (sp.w + 3u) / 4u;
    let texels = sp.h * w4;
    // The shift: the mean of the first elements of 8 rows spread over the first plane.
    var probe = 0.0;
    for (var k = 0u; k < 8u; k++) {
        probe += textureLoad(sx, vec3i(0, i32(k * sp.h / 8u), i32(gi))).x;
    }
    let shift = vec4f(probe / 8.0);
    var s1 = vec4f(0.0);
    var s2 = vec4f(0.0);
    // Texel i = y·w4 + x4 of lane li, stepping by LANES: (x4, y) advance by (step % w4, step / w4)
    // with one wrap, so the loop divides nothing (lavapipe divides integers one lane at a time).
    let start = divmod(li, w4);
    let step = divmod(LANES, w4);
    for (var s = 0u; s < sp.segs; s++) {
        let plane = i32(gi + s * sp.c);
        var x4 = start.y;
        var y = start.x;
        for (var i = li; i < texels; i += LANES) {
            // Columns past w hold nothing.
            let keep = vec4u(4u * x4) + vec4u(0u, 1u, 2u, 3u) < vec4u(sp.w);
            let d = select(vec4f(0.0), textureLoad(sx, vec3i(i32(x4), i32(y), plane)) - shift, keep);
            s1 += d;
            s2 = fma(d, d, s2);
            x4 += step.y;
            y += step.x;
            let wrap = x4 >= w4;
            x4 = select(x4, x4 - w4, wrap);
            y += select(0u, 1u, wrap);
        }
    }
    let t1 = subgroupAdd(s1.x + s1.y + s1.z + s1.w);
    let t2 = subgroupAdd(s2.x + s2.y + s2.z + s2.w);
    if (li == 0u) {
        let count = f32(sp.segs) * f32(sp.h) * f32(sp.w);
        let m = t1 / count;
        mean_out[gi] = shift.x + m;
        var_out[gi] = max(t2 / count - m * m, 0.0);
    }
}

//!include nn/common/divmod.wgsl

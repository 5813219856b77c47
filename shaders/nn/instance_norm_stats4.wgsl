// stylos-nn: instance-norm statistics (as instance_norm.wgsl's `stats`) for planes of a multiple of 4
// elements, in one pass over vec4s (lavapipe loads lane by lane, so whole vec4s and a single pass halve
// and quarter the loads). Sums are taken about a shift x0, the mean of 32 elements spread over the first
// plane, so that a large common offset costs no accuracy: mean = x0 + Σd / n, var = Σd² / n − (Σd / n)²
// with d = x − x0 (x0 is within a few standard deviations of the mean, even for an outlying element).
struct StatsParams { c: u32, hw4: u32, segs: u32, groups: u32 }
@group(0) @binding(0) var<uniform> sp: StatsParams;
@group(0) @binding(1) var<storage, read> sx: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> mean_out: array<f32>;
@group(0) @binding(3) var<storage, read_write> var_out: array<f32>;

var<workgroup> red: array<vec2f, 256>;

@compute @workgroup_size(256)
fn stats4(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let gi = wg.x + wg.y * nwg.x;
    if (gi >= sp.groups) {
        return;
    }
    let base = gi * sp.hw4;
    let stride = sp.c * sp.hw4;
    var probe = vec4f(0.0);
    for (var k = 0u; k < 8u; k++) {
        probe += sx[base + k * sp.hw4 / 8u];
    }
    let shift = vec4f((probe.x + probe.y + probe.z + probe.w) / 32.0);
    var s1 = vec4f(0.0);
    var s2 = vec4f(0.0);
    for (var s = 0u; s < sp.segs; s++) {
        let o = base + s * stride;
        for (var i = li; i < sp.hw4; i += 256u) {
            let d = sx[o + i] - shift;
            s1 += d;
            s2 = fma(d, d, s2);
        }
    }
    red[li] = vec2f(s1.x + s1.y + s1.z + s1.w, s2.x + s2.y + s2.z + s2.w);
    workgroupBarrier();
    for (var k = 128u; k > 0u; k = k >> 1u) {
        if (li < k) {
            red[li] += red[li + k];
        }
        workgroupBarrier();
    }
    if (li == 0u) {
        let count = f32(sp.segs) * f32(sp.hw4) * 4.0;
        let m = red[0].x / count;
        mean_out[gi] = shift.x + m;
        var_out[gi] = max(red[0].y / count - m * m, 0.0);
    }
}

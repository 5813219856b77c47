// stylos-nn: instance-norm statistics (mean and biased variance per image-channel, or per channel over all
// images) by two passes with a workgroup reduction, and the per-channel normalise / scale-and-shift.
struct StatsParams { c: u32, hw: u32, segs: u32, groups: u32 }
@group(0) @binding(0) var<uniform> sp: StatsParams;
@group(0) @binding(1) var<storage, read> sx: array<f32>;
@group(0) @binding(2) var<storage, read_write> mean_out: array<f32>;
@group(0) @binding(3) var<storage, read_write> var_out: array<f32>;

var<workgroup> red: array<f32, 256>;
var<workgroup> red2: array<f32, 256>;

// Sums `v` and `v2` over the workgroup; every invocation gets the totals.
fn reduce2(li: u32, v: f32, v2: f32) -> vec2f {
    red[li] = v;
    red2[li] = v2;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s = s >> 1u) {
        if (li < s) {
            red[li] += red[li + s];
            red2[li] += red2[li + s];
        }
        workgroupBarrier();
    }
    let r = vec2f(red[0], red2[0]);
    workgroupBarrier();
    return r;
}

// One workgroup per statistic: the plane (n, c), or jointly (segs = N) the channel c over all n.
@compute @workgroup_size(256)
fn stats(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let gi = wg.x + wg.y * nwg.x;
    if (gi >= sp.groups) {
        return;
    }
    // Segment s (image s when joint, else the only one) of statistic gi starts at base + s * stride.
    let base = gi * sp.hw;
    let stride = sp.c * sp.hw;
    let count = f32(sp.segs) * f32(sp.hw);
    var sum = 0.0;
    for (var s = 0u; s < sp.segs; s++) {
        let o = base + s * stride;
        for (var i = li; i < sp.hw; i += 256u) {
            sum += sx[o + i];
        }
    }
    let mean = reduce2(li, sum, 0.0).x / count;
    // Second pass about the mean; the first-order term corrects the mean's own rounding.
    var d1 = 0.0;
    var d2 = 0.0;
    for (var s = 0u; s < sp.segs; s++) {
        let o = base + s * stride;
        for (var i = li; i < sp.hw; i += 256u) {
            let d = sx[o + i] - mean;
            d1 += d;
            d2 += d * d;
        }
    }
    let t = reduce2(li, d1, d2);
    if (li == 0u) {
        mean_out[gi] = mean + t.x / count;
        var_out[gi] = max(t.y - t.x * t.x / count, 0.0) / count;
    }
}

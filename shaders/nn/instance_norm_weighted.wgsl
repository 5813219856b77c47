// stylos-nn: per-channel mean and biased variance over all images with a weight per pixel:
// mean = Σ w·x / Σ w, var = Σ w·(x − mean)² / Σ w; two passes with a workgroup reduction, the second
// about the mean with the first-order correction. One workgroup per channel.
// `first`: the view of `weights` that image 0 of `x` is (chunked batches share one weight tensor).
struct Params { n: u32, c: u32, hw: u32, first: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
// [M ≥ first + N, HW]: the weight of each pixel, shared by every channel.
@group(0) @binding(2) var<storage, read> weights: array<f32>;
@group(0) @binding(3) var<storage, read_write> mean_out: array<f32>;
@group(0) @binding(4) var<storage, read_write> var_out: array<f32>;

var<workgroup> red: array<vec3f, 256>;

// Sums `v` over the workgroup; every invocation gets the totals.
fn reduce(li: u32, v: vec3f) -> vec3f {
    red[li] = v;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s = s >> 1u) {
        if (li < s) {
            red[li] += red[li + s];
        }
        workgroupBarrier();
    }
    let r = red[0];
    workgroupBarrier();
    return r;
}

@compute @workgroup_size(256)
fn weighted_stats(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let c = wg.x + wg.y * nwg.x;
    if (c >= p.c) {
        return;
    }
    // (Σ w·x, Σ w)
    var s = vec3f(0.0);
    for (var n = 0u; n < p.n; n++) {
        let o = (n * p.c + c) * p.hw;
        for (var i = li; i < p.hw; i += 256u) {
            let w = weights[(p.first + n) * p.hw + i];
            s += vec3f(w * x[o + i], w, 0.0);
        }
    }
    let t = reduce(li, s);
    let total = t.y;
    let mean = t.x / total;
    // (Σ w·d, Σ w·d²) about the first mean.
    var d = vec3f(0.0);
    for (var n = 0u; n < p.n; n++) {
        let o = (n * p.c + c) * p.hw;
        for (var i = li; i < p.hw; i += 256u) {
            let w = weights[(p.first + n) * p.hw + i];
            let e = x[o + i] - mean;
            d += vec3f(w * e, w * e * e, 0.0);
        }
    }
    let u = reduce(li, d);
    if (li == 0u) {
        mean_out[c] = mean + u.x / total;
        var_out[c] = max(u.y - u.x * u.x / total, 0.0) / total;
    }
}

// stylos-nn: LayerNorm over the last dimension, one row per invocation (two passes: the mean, then the
// biased variance of the centred values, which stays accurate for rows with a large mean).
struct Params { rows: u32, c: u32, eps: f32, affine: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> weight: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn layer_norm(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let row = (wg.x + wg.y * nwg.x) * 64u + li;
    if (row >= p.rows) {
        return;
    }
    let base = row * p.c;
    // Sum relative to the first value, so a large common offset does not eat the sum's precision.
    let shift = x[base];
    var sum = 0.0;
    for (var i = 0u; i < p.c; i++) {
        sum += x[base + i] - shift;
    }
    let mean = shift + sum / f32(p.c);
    var sq = 0.0;
    for (var i = 0u; i < p.c; i++) {
        let d = x[base + i] - mean;
        sq = fma(d, d, sq);
    }
    let inv = inverseSqrt(sq / f32(p.c) + p.eps);
    for (var i = 0u; i < p.c; i++) {
        var v = (x[base + i] - mean) * inv;
        if (p.affine != 0u) {
            v = fma(v, weight[i], bias[i]);
        }
        out[base + i] = v;
    }
}

// stylos-nn: numerically stable softmax over the last dimension, one row per invocation.
struct Params { rows: u32, c: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn softmax(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let row = (wg.x + wg.y * nwg.x) * 64u + li;
    if (row >= p.rows) {
        return;
    }
    let base = row * p.c;
    var m = x[base];
    for (var i = 1u; i < p.c; i++) {
        m = max(m, x[base + i]);
    }
    var sum = 0.0;
    for (var i = 0u; i < p.c; i++) {
        let e = exp(x[base + i] - m);
        out[base + i] = e;
        sum += e;
    }
    let inv = 1.0 / sum;
    for (var i = 0u; i < p.c; i++) {
        out[base + i] *= inv;
    }
}

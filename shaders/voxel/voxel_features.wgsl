// stylos-splat: per voxel, the weighted sum Σ w_t·F_t of one group of raw point features [N, F],
// in pixel order. Groups keep each binding under the adapter's limit.
struct Params { channels: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> sorted_point: array<u32>;
// Weights in sorted-point order (read contiguously).
@group(0) @binding(4) var<storage, read> sorted_weights: array<f32>;
@group(0) @binding(5) var<storage, read> features: array<f32>;
@group(0) @binding(6) var<storage, read_write> fused: array<f32>;

@compute @workgroup_size(64)
fn voxel_features(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let v = (wg.x + wg.y * nwg.x) * 64u + li;
    if (v >= count[0]) {
        return;
    }
    let s = start[v];
    let e = start[v + 1u];
    // Four channels per sweep over the voxel's points, so each point's index and weight are read
    // once per four channels.
    for (var c0 = 0u; c0 < p.channels; c0 += 4u) {
        let live = min(4u, p.channels - c0);
        var acc = vec4f(0.0);
        for (var q = s; q < e; q++) {
            let t = sorted_point[q];
            let w = sorted_weights[q];
            let base = t * p.channels + c0;
            var f = vec4f(0.0);
            for (var j = 0u; j < live; j++) {
                f[j] = features[base + j];
            }
            acc += w * f;
        }
        for (var j = 0u; j < live; j++) {
            fused[v * p.channels + c0 + j] = acc[j];
        }
    }
}

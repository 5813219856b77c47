// stylos-splat: per voxel, the confidence softmax w_t = exp(c_t − max c) / (Σ exp(c_j − max c) + 1e-6)
// over its points, the weighted mean position Σ w_t·p_t and the point count. Sums run in pixel order.
// Two sweeps over the points: the maximum and the sum together (the sum rescaled whenever the
// maximum grows), then the weights and the mean; each point's data is gathered as few times as that.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> sorted_point: array<u32>;
@group(0) @binding(4) var<storage, read> confidence: array<f32>;
@group(0) @binding(5) var<storage, read> positions: array<f32>;
// The weights in sorted-point order, so feature sums read them contiguously, and in point order.
@group(0) @binding(6) var<storage, read_write> sorted_weights: array<f32>;
@group(0) @binding(7) var<storage, read_write> weights: array<f32>;
@group(0) @binding(8) var<storage, read_write> means: array<f32>;
@group(0) @binding(9) var<storage, read_write> counts: array<u32>;

@compute @workgroup_size(64)
fn voxel_weights(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    _ = p._p0;
    let v = (wg.x + wg.y * nwg.x) * 64u + li;
    if (v >= count[0]) {
        return;
    }
    let s = start[v];
    let e = start[v + 1u];
    var m = confidence[sorted_point[s]];
    var sum = 0.0;
    for (var q = s; q < e; q++) {
        let c = confidence[sorted_point[q]];
        let top = max(m, c);
        sum = sum * exp(m - top) + exp(c - top);
        m = top;
    }
    let denom = sum + 1e-6;
    var mean = vec3f(0.0);
    for (var q = s; q < e; q++) {
        let t = sorted_point[q];
        let w = exp(confidence[t] - m) / denom;
        sorted_weights[q] = w;
        weights[t] = w;
        mean += w * vec3f(positions[3u * t], positions[3u * t + 1u], positions[3u * t + 2u]);
    }
    means[3u * v] = mean.x;
    means[3u * v + 1u] = mean.y;
    means[3u * v + 2u] = mean.z;
    counts[v] = e - s;
}

// stylos-splat: per voxel, the weighted sum Σ w_t·F_t over its points of WIDTH channels (starting at
// `first`) of one group of raw point features [N, CHANNELS], in pixel order. Both counts are
// pipeline constants, so every channel is a fixed register and unused ones compile away; groups keep
// each binding under the adapter's limit, and sweeps of at most 16 channels keep registers few.
struct Params { first: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> start: array<u32>;
@group(0) @binding(3) var<storage, read> sorted_point: array<u32>;
// Weights in sorted-point order (read contiguously).
@group(0) @binding(4) var<storage, read> sorted_weights: array<f32>;
@group(0) @binding(5) var<storage, read> features: array<f32>;
@group(0) @binding(6) var<storage, read_write> fused: array<f32>;

override CHANNELS: u32 = 1u;
override WIDTH: u32 = 1u;

// Channel k (a constant at every call) of the row at `base`, or 0 past the sweep's width.
fn channel(base: u32, k: u32) -> f32 {
    if (k < WIDTH) {
        return features[base + k];
    }
    return 0.0;
}

fn row(base: u32, j: u32) -> vec4f {
    return vec4f(channel(base, j), channel(base, j + 1u), channel(base, j + 2u), channel(base, j + 3u));
}

fn store(v: u32, k: u32, value: f32) {
    if (k < WIDTH) {
        fused[v * CHANNELS + p.first + k] = value;
    }
}

fn store4(v: u32, j: u32, value: vec4f) {
    store(v, j, value.x);
    store(v, j + 1u, value.y);
    store(v, j + 2u, value.z);
    store(v, j + 3u, value.w);
}

@compute @workgroup_size(64)
fn voxel_features(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let v = (wg.x + wg.y * nwg.x) * 64u + li;
    if (v >= count[0]) {
        return;
    }
    let s = start[v];
    let e = start[v + 1u];
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    var a2 = vec4f(0.0);
    var a3 = vec4f(0.0);
    for (var q = s; q < e; q++) {
        let w = sorted_weights[q];
        let base = sorted_point[q] * CHANNELS + p.first;
        a0 += w * row(base, 0u);
        if (WIDTH > 4u) {
            a1 += w * row(base, 4u);
        }
        if (WIDTH > 8u) {
            a2 += w * row(base, 8u);
        }
        if (WIDTH > 12u) {
            a3 += w * row(base, 12u);
        }
    }
    store4(v, 0u, a0);
    store4(v, 4u, a1);
    store4(v, 8u, a2);
    store4(v, 12u, a3);
}

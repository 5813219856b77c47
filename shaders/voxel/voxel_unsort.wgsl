// stylos-splat: the per-point fusion weights back in point order.
struct Params { n: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> sorted_point: array<u32>;
@group(0) @binding(2) var<storage, read> sorted_weights: array<f32>;
@group(0) @binding(3) var<storage, read_write> weights: array<f32>;

@compute @workgroup_size(256)
fn voxel_unsort(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let q = (wg.x + wg.y * nwg.x) * 256u + li;
    if (q >= p.n) {
        return;
    }
    weights[sorted_point[q]] = sorted_weights[q];
}

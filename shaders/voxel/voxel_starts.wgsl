// stylos-splat: with points sorted by voxel (stably, so pixel order is kept inside a voxel), where
// each voxel's run of points starts; start[V] = N closes the last run.
struct Params { n: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> sorted_voxel: array<u32>;
@group(0) @binding(2) var<storage, read_write> start: array<u32>;

@compute @workgroup_size(256)
fn voxel_starts(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let q = (wg.x + wg.y * nwg.x) * 256u + li;
    if (q >= p.n) {
        return;
    }
    let v = sorted_voxel[q];
    if (q == 0u || sorted_voxel[q - 1u] != v) {
        start[v] = q;
    }
    if (q == p.n - 1u) {
        start[v + 1u] = p.n;
    }
}

// stylos-splat: the voxel index of every point (torch.unique's `inverse`), and the point index as the
// payload for sorting points by voxel.
struct Params { n: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> slot_of_point: array<u32>;
@group(0) @binding(2) var<storage, read> voxel_of_slot: array<u32>;
@group(0) @binding(3) var<storage, read_write> inverse: array<u32>;
@group(0) @binding(4) var<storage, read_write> point_index: array<u32>;

@compute @workgroup_size(256)
fn voxel_inverse(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.n) {
        return;
    }
    inverse[i] = voxel_of_slot[slot_of_point[i]];
    point_index[i] = i;
}

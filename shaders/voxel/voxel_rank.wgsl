// stylos-splat: after sorting the unique keys: the voxel index of each hash slot, and the keys
// (read back through the slot's owner point in their full layout) unpacked to (kx, ky, kz) as i32.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> sorted_slot: array<u32>;
@group(0) @binding(3) var<storage, read> owner: array<u32>;
@group(0) @binding(4) var<storage, read> point_lo: array<u32>;
@group(0) @binding(5) var<storage, read> point_hi: array<u32>;
@group(0) @binding(6) var<storage, read_write> voxel_of_slot: array<u32>;
@group(0) @binding(7) var<storage, read_write> keys: array<i32>;

@compute @workgroup_size(256)
fn voxel_rank(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    _ = p._p0;
    let v = (wg.x + wg.y * nwg.x) * 256u + li;
    if (v >= count[0]) {
        return;
    }
    let slot = sorted_slot[v];
    voxel_of_slot[slot] = v;
    let o = owner[slot] - 1u;
    let lo = point_lo[o];
    let hi = point_hi[o];
    let mask = 0x1fffffu;
    let z = lo & mask;
    let y = ((lo >> 21u) | (hi << 11u)) & mask;
    let x = (hi >> 10u) & mask;
    keys[3u * v] = i32(x) - 1048576;
    keys[3u * v + 1u] = i32(y) - 1048576;
    keys[3u * v + 2u] = i32(z) - 1048576;
}

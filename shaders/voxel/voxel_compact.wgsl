// stylos-splat: gathers the occupied hash slots into a dense list of unique keys (in slot order; the
// sort that follows makes the order lexicographic and deterministic).
struct Params { slots: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> owner: array<u32>;
@group(0) @binding(2) var<storage, read> key_lo: array<u32>;
@group(0) @binding(3) var<storage, read> key_hi: array<u32>;
@group(0) @binding(4) var<storage, read_write> count: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> unique_lo: array<u32>;
@group(0) @binding(6) var<storage, read_write> unique_hi: array<u32>;
@group(0) @binding(7) var<storage, read_write> unique_slot: array<u32>;

@compute @workgroup_size(256)
fn voxel_compact(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let s = (wg.x + wg.y * nwg.x) * 256u + li;
    if (s >= p.slots) {
        return;
    }
    let o = owner[s];
    if (o == 0u) {
        return;
    }
    let v = atomicAdd(&count[0], 1u);
    unique_lo[v] = key_lo[o - 1u];
    unique_hi[v] = key_hi[o - 1u];
    unique_slot[v] = s;
}

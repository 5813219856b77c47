// stylos-splat: per-axis minimum and maximum of the unique voxel keys (status[2..5] and [5..8]),
// 64 keys per invocation so that only a few global atomics are needed.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> key_lo: array<u32>;
@group(0) @binding(3) var<storage, read> key_hi: array<u32>;
@group(0) @binding(4) var<storage, read_write> status: array<atomic<u32>>;

@compute @workgroup_size(64)
fn voxel_bounds(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    _ = p._p0;
    let first = ((wg.x + wg.y * nwg.x) * 64u + li) * 64u;
    let end = min(first + 64u, count[0]);
    if (first >= end) {
        return;
    }
    var lo_b = vec3u(0xffffffffu);
    var hi_b = vec3u(0u);
    let mask = 0x1fffffu;
    for (var v = first; v < end; v++) {
        let lo = key_lo[v];
        let hi = key_hi[v];
        let k = vec3u((hi >> 10u) & mask, ((lo >> 21u) | (hi << 11u)) & mask, lo & mask);
        lo_b = min(lo_b, k);
        hi_b = max(hi_b, k);
    }
    for (var a = 0u; a < 3u; a++) {
        atomicMin(&status[2u + a], lo_b[a]);
        atomicMax(&status[5u + a], hi_b[a]);
    }
}

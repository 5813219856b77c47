// stylos-splat: repacks the unique voxel keys relative to the scene's key bounds, with only as many
// bits per axis as its extent needs (x highest, then y, then z: integer order stays lexicographic),
// and plans the radix sort's pass count from the total, so compact scenes sort in fewer passes.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
// voxel_keys' status: counts of bad points (0, 1), then per-axis minimum (2..5) and maximum (5..8)
// of the offset keys of all points.
@group(0) @binding(2) var<storage, read> bounds: array<u32>;
@group(0) @binding(3) var<storage, read_write> key_lo: array<u32>;
@group(0) @binding(4) var<storage, read_write> key_hi: array<u32>;
@group(0) @binding(5) var<storage, read_write> plan: array<u32>;

fn bits_for(range: u32) -> u32 {
    return 32u - countLeadingZeros(range);
}

@compute @workgroup_size(256)
fn voxel_repack(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    _ = p._p0;
    let v = (wg.x + wg.y * nwg.x) * 256u + li;
    let lo_b = vec3u(bounds[2], bounds[3], bounds[4]);
    let hi_b = vec3u(bounds[5], bounds[6], bounds[7]);
    let bits = vec3u(bits_for(hi_b.x - lo_b.x), bits_for(hi_b.y - lo_b.y), bits_for(hi_b.z - lo_b.z));
    if (v == 0u) {
        plan[0] = max(1u, (bits.x + bits.y + bits.z + 3u) / 4u);
    }
    if (v >= count[0]) {
        return;
    }
    let lo = key_lo[v];
    let hi = key_hi[v];
    let mask = 0x1fffffu;
    let k = vec3u((hi >> 10u) & mask, ((lo >> 21u) | (hi << 11u)) & mask, lo & mask) - lo_b;
    // value = x << (by + bz) | y << bz | z, as a 64-bit (hi, lo) pair; every field is < 2^21.
    let sy = bits.z;
    let sx = bits.y + bits.z;
    var out_lo = k.z | (k.y << sy);
    var out_hi = select(0u, k.y >> (32u - sy), sy > 0u && sy < 32u);
    if (sx < 32u) {
        out_lo |= k.x << sx;
        out_hi |= select(0u, k.x >> (32u - sx), sx > 0u);
    } else {
        out_hi |= k.x << (sx - 32u);
    }
    key_lo[v] = out_lo;
    key_hi[v] = out_hi;
}

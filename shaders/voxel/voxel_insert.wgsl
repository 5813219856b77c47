// stylos-splat: inserts every point's voxel key into an open-addressing hash table (linear probing).
// A slot is claimed with a compare-exchange on `owner` (point index + 1); a point whose key equals the
// owner's key shares that slot. The table has at least twice as many slots as points.
struct Params { n: u32, mask: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> key_lo: array<u32>;
@group(0) @binding(2) var<storage, read> key_hi: array<u32>;
@group(0) @binding(3) var<storage, read_write> owner: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> slot_of_point: array<u32>;

fn mix(lo: u32, hi: u32) -> u32 {
    var h = (lo * 0x9e3779b1u) ^ ((hi + 0x7f4a7c15u) * 0x85ebca77u);
    h ^= h >> 15u;
    h *= 0x2c1b3c6du;
    h ^= h >> 12u;
    return h;
}

@compute @workgroup_size(256)
fn voxel_insert(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.n) {
        return;
    }
    let lo = key_lo[i];
    let hi = key_hi[i];
    var slot = mix(lo, hi) & p.mask;
    for (var probe = 0u; probe <= p.mask; probe++) {
        let r = atomicCompareExchangeWeak(&owner[slot], 0u, i + 1u);
        if (r.exchanged) {
            break;
        }
        if (r.old_value == 0u) {
            // A spurious failure of the weak exchange: try the same slot again.
            probe--;
            continue;
        }
        let o = r.old_value - 1u;
        if (key_lo[o] == lo && key_hi[o] == hi) {
            break;
        }
        slot = (slot + 1u) & p.mask;
    }
    slot_of_point[i] = slot;
}

// stylos-splat: for depth-sorted intersections grouped by tile, each tile's [start, end) range.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> sizes: array<u32>;
@group(0) @binding(2) var<storage, read> tiles: array<u32>;
@group(0) @binding(3) var<storage, read_write> ranges: array<u32>;

@compute @workgroup_size(256)
fn tile_ranges(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    _ = p._p0;
    let q = (wg.x + wg.y * nwg.x) * 256u + li;
    let n = sizes[0];
    if (q >= n) {
        return;
    }
    let t = tiles[q];
    if (q == 0u || tiles[q - 1u] != t) {
        ranges[2u * t] = q;
    }
    if (q == n - 1u || tiles[q + 1u] != t) {
        ranges[2u * t + 1u] = q + 1u;
    }
}

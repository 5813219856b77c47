// stylos-splat: one entry per tile a Gaussian covers, written in depth order (Gaussian order[k] at
// offsets[k]): key = tile index, value = the Gaussian's index. A stable sort by tile then leaves each
// tile's list in depth order. Entries past the capacity are dropped (the frame reports its true
// total so the caller can grow the buffers).
struct Params { n: u32, capacity: u32, tiles_x: u32, _p0: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> projected: array<Projected>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read> offsets: array<u32>;
@group(0) @binding(4) var<storage, read_write> tiles: array<u32>;
@group(0) @binding(5) var<storage, read_write> values: array<u32>;

@compute @workgroup_size(256)
fn emit(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let k = (wg.x + wg.y * nwg.x) * 256u + li;
    if (k >= p.n) {
        return;
    }
    let g = order[k];
    let pr = projected[g];
    var o = offsets[k];
    for (var ty = pr.rect.y; ty < pr.rect.w; ty++) {
        for (var tx = pr.rect.x; tx < pr.rect.z; tx++) {
            if (o < p.capacity) {
                tiles[o] = ty * p.tiles_x + tx;
                values[o] = g;
            }
            o++;
        }
    }
}

//!include splat/common.part.wgsl

// stylos-splat: one (tile, depth) key per tile a Gaussian covers; value = the Gaussian's index.
// Positive depths order like their float bits. Entries past the capacity are dropped (the frame
// reports its true total so the caller can grow the buffers).
struct Params { n: u32, capacity: u32, tiles_x: u32, _p0: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> projected: array<Projected>;
@group(0) @binding(2) var<storage, read> offsets: array<u32>;
@group(0) @binding(3) var<storage, read_write> key_lo: array<u32>;
@group(0) @binding(4) var<storage, read_write> key_hi: array<u32>;
@group(0) @binding(5) var<storage, read_write> values: array<u32>;

@compute @workgroup_size(256)
fn emit(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let g = (wg.x + wg.y * nwg.x) * 256u + li;
    if (g >= p.n) {
        return;
    }
    let pr = projected[g];
    let depth_bits = bitcast<u32>(pr.depth);
    var o = offsets[g];
    for (var ty = pr.rect.y; ty < pr.rect.w; ty++) {
        for (var tx = pr.rect.x; tx < pr.rect.z; tx++) {
            if (o < p.capacity) {
                key_lo[o] = depth_bits;
                key_hi[o] = ty * p.tiles_x + tx;
                values[o] = g;
            }
            o++;
        }
    }
}

//!include splat/common.part.wgsl

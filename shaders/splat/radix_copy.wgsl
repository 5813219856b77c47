// stylos-splat: copies the first count[0] keys and values of a radix sort between scratch sets.
struct Params { wide: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> lo_in: array<u32>;
@group(0) @binding(3) var<storage, read> hi_in: array<u32>;
@group(0) @binding(4) var<storage, read> val_in: array<u32>;
@group(0) @binding(5) var<storage, read_write> lo_out: array<u32>;
@group(0) @binding(6) var<storage, read_write> hi_out: array<u32>;
@group(0) @binding(7) var<storage, read_write> val_out: array<u32>;

@compute @workgroup_size(256)
fn radix_copy(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= count[0]) {
        return;
    }
    lo_out[i] = lo_in[i];
    if (p.wide != 0u) {
        hi_out[i] = hi_in[i];
    }
    val_out[i] = val_in[i];
}

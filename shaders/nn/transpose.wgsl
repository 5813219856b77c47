// stylos-nn: swaps the last two axes of a [B, R, C] tensor of 32-bit elements (tokens [B, h·w, C] to
// feature maps [B, C, h·w] and back), through 16×16 tiles in workgroup memory so that both the loads
// and the stores run along rows.
struct Params { b: u32, r: u32, c: u32, tiles_r: u32, tiles_c: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> src: array<u32>;
@group(0) @binding(2) var<storage, read_write> dst: array<u32>;

var<workgroup> tile: array<u32, 272>;

@compute @workgroup_size(16, 16)
fn transpose(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_id) lid: vec3u) {
    let wid = wg.x + wg.y * nwg.x;
    let per = p.tiles_r * p.tiles_c;
    let batch = wid / per;
    let t = wid % per;
    let r0 = (t / p.tiles_c) * 16u;
    let c0 = (t % p.tiles_c) * 16u;
    let ok = batch < p.b;
    // Row r0 + lid.y, column c0 + lid.x of the source.
    let r = r0 + lid.y;
    let c = c0 + lid.x;
    var v = 0u;
    if (ok && r < p.r && c < p.c) {
        v = src[(batch * p.r + r) * p.c + c];
    }
    // Padded rows (17 words) keep the transposed reads off one memory bank.
    tile[lid.y * 17u + lid.x] = v;
    workgroupBarrier();
    // Destination row c0 + lid.y (a source column), column r0 + lid.x (a source row).
    let dr = c0 + lid.y;
    let dc = r0 + lid.x;
    if (ok && dr < p.c && dc < p.r) {
        dst[(batch * p.c + dr) * p.r + dc] = tile[lid.x * 17u + lid.y];
    }
}

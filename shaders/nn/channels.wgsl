// stylos-nn: copies a block of channels between [N, C, ...] tensors of 32-bit elements (concatenation
// and slicing along the channel axis). Per image the block is contiguous in both tensors.
struct Params { blk: u32, chunks: u32, n: u32, src_c: u32, src_c0: u32, dst_c: u32, dst_c0: u32, hw: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> src: array<u32>;
@group(0) @binding(2) var<storage, read_write> dst: array<u32>;

// Each workgroup copies 1024 words of one image's block, 4 per invocation.
@compute @workgroup_size(256)
fn copy_channels(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    let img = wid / p.chunks;
    if (img >= p.n) {
        return;
    }
    let chunk = wid % p.chunks;
    let s = (img * p.src_c + p.src_c0) * p.hw;
    let d = (img * p.dst_c + p.dst_c0) * p.hw;
    for (var k = 0u; k < 4u; k++) {
        let i = chunk * 1024u + k * 256u + li;
        if (i < p.blk) {
            dst[d + i] = src[s + i];
        }
    }
}

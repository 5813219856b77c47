// stylos-splat: radix sort pass 1 of 3: per-block counts of one 4-bit digit.
// Blocks of 1024 keys, 32 per invocation; the key count lives on the GPU (count[0]) and the dispatch
// is indirect. `keys` is whichever half (low or high word) holds the digit. Counts are kept two
// digits per u32 (16 bits each; a block holds at most 1024) so that each invocation adds 8 words.
struct Params { shift: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> keys: array<u32>;
@group(0) @binding(3) var<storage, read_write> hist: array<u32>;

var<workgroup> bins: array<atomic<u32>, 8>;
var<workgroup> shared_n: u32;

@compute @workgroup_size(32)
fn radix_histogram(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    if (li == 0u) {
        shared_n = count[0];
    }
    if (li < 8u) {
        atomicStore(&bins[li], 0u);
    }
    let n = workgroupUniformLoad(&shared_n);
    let block = wg.x + wg.y * nwg.x;
    let blocks = (n + 1023u) / 1024u;
    if (block >= blocks) {
        return;
    }
    let base = block * 1024u + li * 32u;
    let shift = p.shift & 31u;
    // Vector compares against constant word numbers instead of indexing by digit: CPU drivers turn
    // data-dependent register indexing into slow per-lane memory traffic.
    var packed0 = vec4u(0u);
    var packed1 = vec4u(0u);
    for (var i = 0u; i < 32u; i++) {
        // Past the end: digit 16, which matches no word.
        var d = 16u;
        if (base + i < n) {
            d = (keys[base + i] >> shift) & 15u;
        }
        let one = vec4u(1u << ((d & 1u) * 16u));
        let w = vec4u(d >> 1u);
        packed0 += select(vec4u(0u), one, w == vec4u(0u, 1u, 2u, 3u));
        packed1 += select(vec4u(0u), one, w == vec4u(4u, 5u, 6u, 7u));
    }
    for (var w = 0u; w < 4u; w++) {
        atomicAdd(&bins[w], packed0[w]);
        atomicAdd(&bins[w + 4u], packed1[w]);
    }
    workgroupBarrier();
    if (li < 16u) {
        hist[li * blocks + block] = (atomicLoad(&bins[li >> 1u]) >> ((li & 1u) * 16u)) & 0xffffu;
    }
}

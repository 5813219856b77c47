// stylos-splat: radix sort pass 1 of 3: per-block counts of one 4-bit digit.
// Blocks of 1024 keys; the key count lives on the GPU (count[0]) and the dispatch is indirect.
struct Params { shift: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> lo: array<u32>;
@group(0) @binding(3) var<storage, read> hi: array<u32>;
@group(0) @binding(4) var<storage, read_write> hist: array<u32>;

var<workgroup> bins: array<atomic<u32>, 16>;
var<workgroup> shared_n: u32;

fn digit(i: u32) -> u32 {
    if (p.shift >= 32u) {
        return (hi[i] >> (p.shift - 32u)) & 15u;
    }
    return (lo[i] >> p.shift) & 15u;
}

@compute @workgroup_size(128)
fn radix_histogram(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    if (li == 0u) {
        shared_n = count[0];
    }
    if (li < 16u) {
        atomicStore(&bins[li], 0u);
    }
    let n = workgroupUniformLoad(&shared_n);
    let block = wg.x + wg.y * nwg.x;
    let blocks = (n + 1023u) / 1024u;
    if (block >= blocks) {
        return;
    }
    for (var i = 0u; i < 8u; i++) {
        let idx = block * 1024u + i * 128u + li;
        if (idx < n) {
            atomicAdd(&bins[digit(idx)], 1u);
        }
    }
    workgroupBarrier();
    if (li < 16u) {
        hist[li * blocks + block] = atomicLoad(&bins[li]);
    }
}

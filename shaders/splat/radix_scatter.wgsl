// stylos-splat: radix sort pass 3 of 3: stable scatter of keys and values by one 4-bit digit.
// Each invocation owns 8 consecutive keys of its block, so ranks follow input order (stability).
struct Params { shift: u32, wide: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> hist: array<u32>;
@group(0) @binding(3) var<storage, read> lo_in: array<u32>;
@group(0) @binding(4) var<storage, read> hi_in: array<u32>;
@group(0) @binding(5) var<storage, read> val_in: array<u32>;
@group(0) @binding(6) var<storage, read_write> lo_out: array<u32>;
@group(0) @binding(7) var<storage, read_write> hi_out: array<u32>;
@group(0) @binding(8) var<storage, read_write> val_out: array<u32>;

// counts[d * 128 + thread]: how many of a thread's keys have digit d, then their exclusive prefix.
var<workgroup> counts: array<u32, 2048>;
var<workgroup> shared_n: u32;

fn digit(i: u32) -> u32 {
    if (p.shift >= 32u) {
        return (hi_in[i] >> (p.shift - 32u)) & 15u;
    }
    return (lo_in[i] >> p.shift) & 15u;
}

@compute @workgroup_size(128)
fn radix_scatter(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    if (li == 0u) {
        shared_n = count[0];
    }
    let n = workgroupUniformLoad(&shared_n);
    let block = wg.x + wg.y * nwg.x;
    let blocks = (n + 1023u) / 1024u;
    if (block >= blocks) {
        return;
    }
    let base = block * 1024u + li * 8u;
    var digits: array<u32, 8>;
    var mine: array<u32, 16>;
    for (var i = 0u; i < 8u; i++) {
        if (base + i < n) {
            let d = digit(base + i);
            digits[i] = d;
            mine[d] += 1u;
        }
    }
    for (var d = 0u; d < 16u; d++) {
        counts[d * 128u + li] = mine[d];
    }
    workgroupBarrier();
    if (li < 16u) {
        var run = 0u;
        for (var t = 0u; t < 128u; t++) {
            let v = counts[li * 128u + t];
            counts[li * 128u + t] = run;
            run += v;
        }
    }
    workgroupBarrier();
    for (var d = 0u; d < 16u; d++) {
        mine[d] = hist[d * blocks + block] + counts[d * 128u + li];
    }
    for (var i = 0u; i < 8u; i++) {
        let src = base + i;
        if (src < n) {
            let d = digits[i];
            let dst = mine[d];
            mine[d] = dst + 1u;
            lo_out[dst] = lo_in[src];
            if (p.wide != 0u) {
                hi_out[dst] = hi_in[src];
            }
            val_out[dst] = val_in[src];
        }
    }
}

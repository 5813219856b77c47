// stylos-splat: radix sort pass 3 of 3: stable scatter of keys and values by one 4-bit digit.
// Each invocation owns 32 consecutive keys of its 1024-key block, so ranks follow input order
// (stability). Arrays are indexed only by loop counters, and a digit's counter is picked by vector
// compares against constant digit numbers: CPU drivers turn data-dependent register indexing into
// slow per-lane memory traffic.
struct Params { shift: u32, _p0: u32, _p1: u32, _p2: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> hist: array<u32>;
@group(0) @binding(3) var<storage, read> lo_in: array<u32>;
@group(0) @binding(4) var<storage, read> hi_in: array<u32>;
@group(0) @binding(5) var<storage, read> val_in: array<u32>;
@group(0) @binding(6) var<storage, read_write> lo_out: array<u32>;
@group(0) @binding(7) var<storage, read_write> hi_out: array<u32>;
@group(0) @binding(8) var<storage, read_write> val_out: array<u32>;

// 64-bit keys (hi:lo); otherwise hi is neither read nor written.
override WIDE: bool = false;

// Per-thread digit counts, two digits per word: counts[w * 32 + thread], then their exclusive
// prefix over the threads.
var<workgroup> counts: array<u32, 256>;
var<workgroup> shared_n: u32;

fn digit(lo: u32, hi: u32) -> u32 {
    let s = p.shift;
    return (select(lo, hi, s >= 32u) >> (s & 31u)) & 15u;
}

@compute @workgroup_size(32)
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
    let base = block * 1024u + li * 32u;
    var lo: array<u32, 32>;
    var hi: array<u32, 32>;
    var packed0 = vec4u(0u);
    var packed1 = vec4u(0u);
    for (var i = 0u; i < 32u; i++) {
        var d = 16u;
        if (base + i < n) {
            lo[i] = lo_in[base + i];
            if (WIDE) {
                hi[i] = hi_in[base + i];
            }
            d = digit(lo[i], hi[i]);
        }
        let one = vec4u(1u << ((d & 1u) * 16u));
        let w = vec4u(d >> 1u);
        packed0 += select(vec4u(0u), one, w == vec4u(0u, 1u, 2u, 3u));
        packed1 += select(vec4u(0u), one, w == vec4u(4u, 5u, 6u, 7u));
    }
    for (var w = 0u; w < 4u; w++) {
        counts[w * 32u + li] = packed0[w];
        counts[(w + 4u) * 32u + li] = packed1[w];
    }
    workgroupBarrier();
    if (li < 8u) {
        var run = 0u;
        for (var t = 0u; t < 32u; t++) {
            let v = counts[li * 32u + t];
            counts[li * 32u + t] = run;
            run += v;
        }
    }
    workgroupBarrier();
    // Where this thread's keys of each digit go: the block's start for the digit plus the keys of
    // that digit in earlier threads.
    var next: array<vec4u, 4>;
    for (var d = 0u; d < 16u; d++) {
        let before = (counts[(d >> 1u) * 32u + li] >> ((d & 1u) * 16u)) & 0xffffu;
        next[d / 4u][d % 4u] = hist[d * blocks + block] + before;
    }
    var next0 = next[0];
    var next1 = next[1];
    var next2 = next[2];
    var next3 = next[3];
    for (var i = 0u; i < 32u; i++) {
        let src = base + i;
        if (src < n) {
            let d = digit(lo[i], hi[i]);
            let dv = vec4u(d);
            let h0 = dv == vec4u(0u, 1u, 2u, 3u);
            let h1 = dv == vec4u(4u, 5u, 6u, 7u);
            let h2 = dv == vec4u(8u, 9u, 10u, 11u);
            let h3 = dv == vec4u(12u, 13u, 14u, 15u);
            let z = vec4u(0u);
            let picked = select(z, next0, h0) + select(z, next1, h1) + select(z, next2, h2) + select(z, next3, h3);
            let dst = picked.x + picked.y + picked.z + picked.w;
            next0 += select(z, vec4u(1u), h0);
            next1 += select(z, vec4u(1u), h1);
            next2 += select(z, vec4u(1u), h2);
            next3 += select(z, vec4u(1u), h3);
            lo_out[dst] = lo[i];
            if (WIDE) {
                hi_out[dst] = hi[i];
            }
            val_out[dst] = val_in[src];
        }
    }
}

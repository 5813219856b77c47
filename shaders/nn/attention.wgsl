// stylos-nn: fused flash attention: online softmax, one key at a time, no score matrix in memory.
//
// Every invocation owns ROWS query rows of one (batch, head) and keeps them and their output
// accumulators in registers. On lavapipe every load runs lane by lane, whatever its address (the same
// key row in every lane still costs 8 scalar loads per component), so the speed follows how many
// multiply-adds each loaded key or value vec4 feeds: ROWS of them. Per key: one score per row, the
// running max and sum, and acc = acc·alpha + e·v in one pass. Measured on lavapipe (2 cores, D 64):
// 8 rows per invocation about 22-25 GFLOP/s, 6 rows 21, 4 rows 15; scoring 2 keys per step 20-22
// (larger code), staging K/V tiles in workgroup memory 17-19 (barriers; and shaders with barriers are
// never taken from Mesa's shader cache, so they compile in every process).
//
// Register arrays must only ever be indexed by constants once the driver has unrolled the code, or
// they move to memory. A loop indexing them with its counter is not unrolled when its body is large
// (the bounds clamp on the index hides the counter from the unroller), so the loops over the head dim
// and over rows with large bodies are written out as calls with constant arguments, and the remaining
// loops have small bodies.
//
// Tensors are read through (offset, batch stride, head stride, token stride) in vec4 units, so head-major
// [B, H, L, D], token-major [B, L, H, D] and fused [B, L, n, H, D] projections are read in place.
// Several passes over key chunks can accumulate into one output: without FINAL a pass writes the
// unnormalised accumulator to `out` and (max, sum) to `stats`; with LOAD it continues from them.

override D4: u32 = 16u;     // head_dim / 4, at most MAX_D4
override ROWS: u32 = 8u;    // query rows per invocation, at most MAX_ROWS
override WG: u32 = 16u;     // invocations per workgroup
const MAX_D4: u32 = 32u;
const MAX_ROWS: u32 = 8u;
const NEG: f32 = -3.0e38;
const LOAD: u32 = 1u;
const FINAL: u32 = 2u;

struct Params {
    lq: u32,
    lk: u32,
    heads: u32,
    qblocks: u32,
    q: vec4<u32>,  // offset, batch, head, token strides (vec4 units)
    k: vec4<u32>,
    v: vec4<u32>,
    o: vec4<u32>,
    // scale · log2(e): scores are kept in base 2 so that exp2 does the softmax
    scale2: f32,
    flags: u32,
    groups: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> qs: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> ks: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vs: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> stats: array<f32>;

alias Block = array<array<vec4<f32>, MAX_D4>, MAX_ROWS>;
alias Rows = array<f32, MAX_ROWS>;
alias Rows4 = array<vec4<f32>, MAX_ROWS>;

// d[r] += q[r][i] · k[i] for the key row at `o` (vec4 units).
fn qk1(q: ptr<function, Block>, d: ptr<function, Rows4>, o: u32, i: u32) {
    if (i < D4) {
        let kv = ks[o + i];
        for (var r = 0u; r < MAX_ROWS; r++) {
            if (r < ROWS) {
                (*d)[r] = fma((*q)[r][i], kv, (*d)[r]);
            }
        }
    }
}

fn qk4(q: ptr<function, Block>, d: ptr<function, Rows4>, o: u32, i: u32) {
    qk1(q, d, o, i);
    qk1(q, d, o, i + 1u);
    qk1(q, d, o, i + 2u);
    qk1(q, d, o, i + 3u);
}

// Scores (base 2) of the key row at `o` for every row.
fn qk(q: ptr<function, Block>, o: u32) -> Rows {
    var d: Rows4;
    qk4(q, &d, o, 0u);
    qk4(q, &d, o, 4u);
    qk4(q, &d, o, 8u);
    qk4(q, &d, o, 12u);
    qk4(q, &d, o, 16u);
    qk4(q, &d, o, 20u);
    qk4(q, &d, o, 24u);
    qk4(q, &d, o, 28u);
    var s: Rows;
    for (var r = 0u; r < MAX_ROWS; r++) {
        s[r] = (d[r].x + d[r].y) + (d[r].z + d[r].w);
    }
    return s;
}

// acc[r][i] = acc[r][i] · alpha[r] + e[r] · v[i] for the value row at `o`.
fn pv1(acc: ptr<function, Block>, o: u32, i: u32, e: Rows, alpha: Rows) {
    if (i < D4) {
        let vv = vs[o + i];
        for (var r = 0u; r < MAX_ROWS; r++) {
            if (r < ROWS) {
                (*acc)[r][i] = fma(vec4<f32>(e[r]), vv, (*acc)[r][i] * alpha[r]);
            }
        }
    }
}

fn pv4(acc: ptr<function, Block>, o: u32, i: u32, e: Rows, alpha: Rows) {
    pv1(acc, o, i, e, alpha);
    pv1(acc, o, i + 1u, e, alpha);
    pv1(acc, o, i + 2u, e, alpha);
    pv1(acc, o, i + 3u, e, alpha);
}

fn pv(acc: ptr<function, Block>, o: u32, e: Rows, alpha: Rows) {
    pv4(acc, o, 0u, e, alpha);
    pv4(acc, o, 4u, e, alpha);
    pv4(acc, o, 8u, e, alpha);
    pv4(acc, o, 12u, e, alpha);
    pv4(acc, o, 16u, e, alpha);
    pv4(acc, o, 20u, e, alpha);
    pv4(acc, o, 24u, e, alpha);
    pv4(acc, o, 28u, e, alpha);
}

// Loads row r of this invocation (rows past the end read the last row and are never stored).
fn start_row(q: ptr<function, Block>, acc: ptr<function, Block>, m: ptr<function, Rows>,
             l: ptr<function, Rows>, r: u32, row0: u32, qb: u32, ob: u32, sb: u32) {
    if (r >= ROWS) {
        return;
    }
    let row = min(row0 + r * WG, p.lq - 1u);
    let qr = qb + row * p.q.w;
    for (var i = 0u; i < MAX_D4; i++) {
        if (i < D4) {
            (*q)[r][i] = qs[qr + i] * p.scale2;
        }
    }
    if ((p.flags & LOAD) != 0u) {
        let orow = ob + row * p.o.w;
        (*m)[r] = stats[2u * (sb + row)];
        (*l)[r] = stats[2u * (sb + row) + 1u];
        for (var i = 0u; i < MAX_D4; i++) {
            if (i < D4) {
                (*acc)[r][i] = out[orow + i];
            }
        }
    } else {
        (*m)[r] = NEG;
    }
}

// Stores row r: normalised (FINAL) or as running state for the next pass.
fn end_row(acc: ptr<function, Block>, m: ptr<function, Rows>, l: ptr<function, Rows>, r: u32,
           row0: u32, ob: u32, sb: u32) {
    let row = row0 + r * WG;
    if (r >= ROWS || row >= p.lq) {
        return;
    }
    let orow = ob + row * p.o.w;
    var scale = 1.0;
    if ((p.flags & FINAL) != 0u) {
        scale = 1.0 / (*l)[r];
    } else {
        stats[2u * (sb + row)] = (*m)[r];
        stats[2u * (sb + row) + 1u] = (*l)[r];
    }
    for (var i = 0u; i < MAX_D4; i++) {
        if (i < D4) {
            out[orow + i] = (*acc)[r][i] * scale;
        }
    }
}

@compute @workgroup_size(WG)
fn attend(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let g = wg.x + wg.y * nwg.x;
    if (g >= p.groups) {
        return;
    }
    let bh = g / p.qblocks;
    let b = bh / p.heads;
    let h = bh % p.heads;
    let row0 = (g % p.qblocks) * (WG * ROWS) + li;
    let kbase = p.k.x + b * p.k.y + h * p.k.z;
    let vbase = p.v.x + b * p.v.y + h * p.v.z;
    let ob = p.o.x + b * p.o.y + h * p.o.z;
    let qb = p.q.x + b * p.q.y + h * p.q.z;
    let sb = bh * p.lq;

    var q: Block;
    var acc: Block;
    var m: Rows;
    var l: Rows;
    start_row(&q, &acc, &m, &l, 0u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 1u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 2u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 3u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 4u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 5u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 6u, row0, qb, ob, sb);
    start_row(&q, &acc, &m, &l, 7u, row0, qb, ob, sb);

    for (var j = 0u; j < p.lk; j++) {
        let s = qk(&q, kbase + j * p.k.w);
        var alpha: Rows;
        var e: Rows;
        for (var r = 0u; r < MAX_ROWS; r++) {
            if (r < ROWS) {
                let mn = max(m[r], s[r]);
                alpha[r] = exp2(m[r] - mn);
                e[r] = exp2(s[r] - mn);
                l[r] = l[r] * alpha[r] + e[r];
                m[r] = mn;
            }
        }
        pv(&acc, vbase + j * p.v.w, e, alpha);
    }

    end_row(&acc, &m, &l, 0u, row0, ob, sb);
    end_row(&acc, &m, &l, 1u, row0, ob, sb);
    end_row(&acc, &m, &l, 2u, row0, ob, sb);
    end_row(&acc, &m, &l, 3u, row0, ob, sb);
    end_row(&acc, &m, &l, 4u, row0, ob, sb);
    end_row(&acc, &m, &l, 5u, row0, ob, sb);
    end_row(&acc, &m, &l, 6u, row0, ob, sb);
    end_row(&acc, &m, &l, 7u, row0, ob, sb);
}

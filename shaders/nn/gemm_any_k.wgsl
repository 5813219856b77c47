// stylos-nn: general GEMM for any k (no vector alignment): one output per invocation.
// W is read as raw words: WDTYPE 0 = f32, 1 = f16 pairs, 2 = bf16 pairs.
override WDTYPE: u32 = 0u;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> w: array<u32>;

fn load_w(i: u32) -> f32 {
    if (WDTYPE == 0u) {
        return bitcast<f32>(w[i]);
    }
    let word = w[i / 2u];
    let h = select(word & 0xffffu, word >> 16u, (i & 1u) == 1u);
    if (WDTYPE == 1u) {
        return unpack2x16float(h).x;
    }
    return bitcast<f32>(h << 16u);
}

@compute @workgroup_size(64)
fn gemm_any_k(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 64u + li;
    let batch = wg.z;
    if (i >= p.m * p.n) {
        return;
    }
    let row = i / p.n;
    let col = i % p.n;
    let xo = (batch * p.m + row) * p.k;
    let wo = batch * p.w_batch_stride + col * p.k;
    var acc = 0.0;
    for (var kk = 0u; kk < p.k; kk++) {
        acc = fma(x[xo + kk], load_w(wo + kk), acc);
    }
    epilogue(batch, row, col, acc);
}

//!include nn/gemm/epilogue.part.wgsl
//!include nn/common/activation.wgsl

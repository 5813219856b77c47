// stylos-nn: portable GEMM kernel: each invocation keeps an 8×8 block of outputs in registers and
// streams x and W four k at a time. No workgroup memory, no barriers, no subgroups. Every index into
// the accumulators is a constant, so they stay in registers.

@compute @workgroup_size(8, 8)
fn gemm_tiled(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u) {
    let row0 = (wg.y * 8u + lid.y) * 8u;
    let col0 = (wg.x * 8u + lid.x) * 8u;
    let batch = wg.z;
    if (row0 >= p.m || col0 >= p.n) {
        return;
    }
    let xa0 = x_row4(batch, row0 + 0u);
    let xa1 = x_row4(batch, row0 + 1u);
    let xa2 = x_row4(batch, row0 + 2u);
    let xa3 = x_row4(batch, row0 + 3u);
    let xa4 = x_row4(batch, row0 + 4u);
    let xa5 = x_row4(batch, row0 + 5u);
    let xa6 = x_row4(batch, row0 + 6u);
    let xa7 = x_row4(batch, row0 + 7u);
    let wa0 = w_row4(batch, col0 + 0u);
    let wa1 = w_row4(batch, col0 + 1u);
    let wa2 = w_row4(batch, col0 + 2u);
    let wa3 = w_row4(batch, col0 + 3u);
    let wa4 = w_row4(batch, col0 + 4u);
    let wa5 = w_row4(batch, col0 + 5u);
    let wa6 = w_row4(batch, col0 + 6u);
    let wa7 = w_row4(batch, col0 + 7u);
    var acc: array<vec4f, 16>; // acc[2i + h] = columns col0 + 4h .. 4h+3 of row row0 + i
    let k4 = p.k / 4u;
    for (var kk = 0u; kk < k4; kk++) {
        let c0 = load_w_vec4(wa0 + kk);
        let c1 = load_w_vec4(wa1 + kk);
        let c2 = load_w_vec4(wa2 + kk);
        let c3 = load_w_vec4(wa3 + kk);
        let c4 = load_w_vec4(wa4 + kk);
        let c5 = load_w_vec4(wa5 + kk);
        let c6 = load_w_vec4(wa6 + kk);
        let c7 = load_w_vec4(wa7 + kk);
        // Columns of the 4×8 W block, one vec4 per k and column half.
        let w0a = vec4f(c0.x, c1.x, c2.x, c3.x);
        let w0b = vec4f(c4.x, c5.x, c6.x, c7.x);
        let w1a = vec4f(c0.y, c1.y, c2.y, c3.y);
        let w1b = vec4f(c4.y, c5.y, c6.y, c7.y);
        let w2a = vec4f(c0.z, c1.z, c2.z, c3.z);
        let w2b = vec4f(c4.z, c5.z, c6.z, c7.z);
        let w3a = vec4f(c0.w, c1.w, c2.w, c3.w);
        let w3b = vec4f(c4.w, c5.w, c6.w, c7.w);
        let a0 = x[xa0 + kk];
        acc[0] = fma(vec4f(a0.w), w3a, fma(vec4f(a0.z), w2a, fma(vec4f(a0.y), w1a, fma(vec4f(a0.x), w0a, acc[0]))));
        acc[1] = fma(vec4f(a0.w), w3b, fma(vec4f(a0.z), w2b, fma(vec4f(a0.y), w1b, fma(vec4f(a0.x), w0b, acc[1]))));
        let a1 = x[xa1 + kk];
        acc[2] = fma(vec4f(a1.w), w3a, fma(vec4f(a1.z), w2a, fma(vec4f(a1.y), w1a, fma(vec4f(a1.x), w0a, acc[2]))));
        acc[3] = fma(vec4f(a1.w), w3b, fma(vec4f(a1.z), w2b, fma(vec4f(a1.y), w1b, fma(vec4f(a1.x), w0b, acc[3]))));
        let a2 = x[xa2 + kk];
        acc[4] = fma(vec4f(a2.w), w3a, fma(vec4f(a2.z), w2a, fma(vec4f(a2.y), w1a, fma(vec4f(a2.x), w0a, acc[4]))));
        acc[5] = fma(vec4f(a2.w), w3b, fma(vec4f(a2.z), w2b, fma(vec4f(a2.y), w1b, fma(vec4f(a2.x), w0b, acc[5]))));
        let a3 = x[xa3 + kk];
        acc[6] = fma(vec4f(a3.w), w3a, fma(vec4f(a3.z), w2a, fma(vec4f(a3.y), w1a, fma(vec4f(a3.x), w0a, acc[6]))));
        acc[7] = fma(vec4f(a3.w), w3b, fma(vec4f(a3.z), w2b, fma(vec4f(a3.y), w1b, fma(vec4f(a3.x), w0b, acc[7]))));
        let a4 = x[xa4 + kk];
        acc[8] = fma(vec4f(a4.w), w3a, fma(vec4f(a4.z), w2a, fma(vec4f(a4.y), w1a, fma(vec4f(a4.x), w0a, acc[8]))));
        acc[9] = fma(vec4f(a4.w), w3b, fma(vec4f(a4.z), w2b, fma(vec4f(a4.y), w1b, fma(vec4f(a4.x), w0b, acc[9]))));
        let a5 = x[xa5 + kk];
        acc[10] = fma(vec4f(a5.w), w3a, fma(vec4f(a5.z), w2a, fma(vec4f(a5.y), w1a, fma(vec4f(a5.x), w0a, acc[10]))));
        acc[11] = fma(vec4f(a5.w), w3b, fma(vec4f(a5.z), w2b, fma(vec4f(a5.y), w1b, fma(vec4f(a5.x), w0b, acc[11]))));
        let a6 = x[xa6 + kk];
        acc[12] = fma(vec4f(a6.w), w3a, fma(vec4f(a6.z), w2a, fma(vec4f(a6.y), w1a, fma(vec4f(a6.x), w0a, acc[12]))));
        acc[13] = fma(vec4f(a6.w), w3b, fma(vec4f(a6.z), w2b, fma(vec4f(a6.y), w1b, fma(vec4f(a6.x), w0b, acc[13]))));
        let a7 = x[xa7 + kk];
        acc[14] = fma(vec4f(a7.w), w3a, fma(vec4f(a7.z), w2a, fma(vec4f(a7.y), w1a, fma(vec4f(a7.x), w0a, acc[14]))));
        acc[15] = fma(vec4f(a7.w), w3b, fma(vec4f(a7.z), w2b, fma(vec4f(a7.y), w1b, fma(vec4f(a7.x), w0b, acc[15]))));
    }
    store4(batch, row0 + 0u, col0, acc[0]);
    store4(batch, row0 + 0u, col0 + 4u, acc[1]);
    store4(batch, row0 + 1u, col0, acc[2]);
    store4(batch, row0 + 1u, col0 + 4u, acc[3]);
    store4(batch, row0 + 2u, col0, acc[4]);
    store4(batch, row0 + 2u, col0 + 4u, acc[5]);
    store4(batch, row0 + 3u, col0, acc[6]);
    store4(batch, row0 + 3u, col0 + 4u, acc[7]);
    store4(batch, row0 + 4u, col0, acc[8]);
    store4(batch, row0 + 4u, col0 + 4u, acc[9]);
    store4(batch, row0 + 5u, col0, acc[10]);
    store4(batch, row0 + 5u, col0 + 4u, acc[11]);
    store4(batch, row0 + 6u, col0, acc[12]);
    store4(batch, row0 + 6u, col0 + 4u, acc[13]);
    store4(batch, row0 + 7u, col0, acc[14]);
    store4(batch, row0 + 7u, col0 + 4u, acc[15]);
}

// stylos-nn: GEMM vector loads of x and W (k a multiple of 4).
// x is [batch, m, k], read four k at a time (k is a multiple of 4 on the vector paths).
@group(0) @binding(1) var<storage, read> x: array<vec4f>;
// Four consecutive k of row `row` of x (row clamped so tails never read out of bounds).
fn load_x4(batch: u32, row: u32, kk: u32) -> vec4f {
    let r = min(row, p.m - 1u);
    return x[((batch * p.m + r) * p.k) / 4u + kk];
}

// Four consecutive k of row `col` of W.
fn load_w4(batch: u32, col: u32, kk: u32) -> vec4f {
    let c = min(col, p.n - 1u);
    return load_w_vec4((batch * p.w_batch_stride + c * p.k) / 4u + kk);
}

// Vector offset of (clamped) row `row` of x.
fn x_row4(batch: u32, row: u32) -> u32 {
    return ((batch * p.m + min(row, p.m - 1u)) * p.k) / 4u;
}

// Vector offset of (clamped) row `col` of W.
fn w_row4(batch: u32, col: u32) -> u32 {
    return (batch * p.w_batch_stride + min(col, p.n - 1u) * p.k) / 4u;
}

// Writes four adjacent outputs of one row through the epilogue, skipping those past the edges.
fn store4(batch: u32, row: u32, col0: u32, v: vec4f) {
    if (row >= p.m) {
        return;
    }
    for (var j = 0u; j < 4u; j++) {
        if (col0 + j < p.n) {
            epilogue(batch, row, col0 + j, v[j]);
        }
    }
}

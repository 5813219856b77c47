// stylos-nn: GEMM parameters, bias/residual/output bindings and epilogue: out = act(x·Wᵀ + bias) + res.
struct Params {
    m: u32,
    n: u32,
    k: u32,
    act: u32,
    has_bias: u32,
    has_res: u32,
    // Elements between consecutive batches of W (0: one W shared by all batches).
    w_batch_stride: u32,
    _pad: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read> res: array<f32>;
@group(0) @binding(5) var<storage, read_write> out: array<f32>;

// Bias, activation and residual for one output element.
fn epilogue(batch: u32, row: u32, col: u32, acc: f32) {
    var v = acc;
    if (p.has_bias != 0u) {
        v += bias[col];
    }
    v = activate(v, p.act);
    let o = (batch * p.m + row) * p.n + col;
    if (p.has_res != 0u) {
        v += res[o];
    }
    out[o] = v;
}


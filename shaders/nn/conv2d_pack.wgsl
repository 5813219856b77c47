// stylos-nn: repacks conv weights into blocks of m output channels side by side,
// [groups][ncob][cin_g][taps][m], zero-filling channels past each group's end. The source layout is
// given by strides, so that ConvTranspose2d weights [cin][cout][k][k] pack too (as k*k "groups").
// total: invocations, one per m outputs.
struct Params {
    cout_g: u32, cin_g: u32, taps: u32, m: u32,
    ncob: u32, total: u32, g_stride: u32, co_stride: u32,
    ci_stride: u32, _p0: u32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> w: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

// Each invocation writes the m consecutive outputs of one (block, input channel, tap).
@compute @workgroup_size(256)
fn pack(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let tap = i % p.taps;
    let t = i / p.taps;
    let ci = t % p.cin_g;
    let blk = t / p.cin_g;
    let col0 = (blk % p.ncob) * p.m;
    let src = (blk / p.ncob) * p.g_stride + ci * p.ci_stride + tap;
    for (var mi = 0u; mi < p.m; mi++) {
        let col = col0 + mi;
        var v = 0.0;
        if (col < p.cout_g) {
            v = w[src + col * p.co_stride];
        }
        out[i * p.m + mi] = v;
    }
}

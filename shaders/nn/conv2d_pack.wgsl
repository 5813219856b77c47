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

// 3×3 weights [cout][cin][3][3] folded for an input upsampled ×2 (nearest), [cout][cin][16]: tap
// ((py·2 + dy)·2 + px)·2 + dx is the sum of the taps (ky, kx) that read the same low-resolution pixel,
// row i + py − 1 + dy and column c + px − 1 + dx, for the output of parity (py, px) at low-resolution
// pixel (i, c). Along one axis, parity 0 reads the previous pixel with tap 0 and its own with taps
// 1 and 2; parity 1 its own with taps 0 and 1 and the next with tap 2. Of the parameters only
// total (cout·cin·16) is read.

// The first and last 3×3 tap (along one axis) of folded tap d at parity q.
fn up2_span(q: u32, d: u32) -> vec2u {
    let lo = d * (1u + q);
    return vec2u(lo, lo + (q ^ d));
}

@compute @workgroup_size(256)
fn up2_taps(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let t = i % 16u;
    let rows = up2_span(t >> 3u, (t >> 2u) & 1u);
    let cols = up2_span((t >> 1u) & 1u, t & 1u);
    let src = (i / 16u) * 9u;
    var v = 0.0;
    for (var ky = rows.x; ky <= rows.y; ky++) {
        for (var kx = cols.x; kx <= cols.y; kx++) {
            v += w[src + ky * 3u + kx];
        }
    }
    out[i] = v;
}

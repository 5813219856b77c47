// stylos-nn: y = act((x - mean) * rsqrt(var + eps) * scale + shift) per channel of an [N, C, ...] tensor,
// or without the normalisation act(x * scale + shift). Each of mean, var, scale, shift is per channel
// ([C]) or per image-channel ([N, C]).
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(6) var<storage, read_write> out: array<f32>;
// Added after the activation when the flags say so (a placeholder otherwise).
@group(0) @binding(7) var<storage, read> residual: array<f32>;

// Each workgroup covers 1024 elements of one plane (4 per invocation), so the per-plane factors are
// computed once per 4 elements.
@compute @workgroup_size(256)
fn affine(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    let plane = wid / p.chunks;
    if (plane >= p.planes) {
        return;
    }
    let chunk = wid % p.chunks;
    let f = factors(plane);
    let base = plane * p.hw;
    for (var k = 0u; k < 4u; k++) {
        let i = chunk * 1024u + k * 256u + li;
        if (i < p.hw) {
            var v = activate(fma(x[base + i] - f.x, f.y, f.z), ACT);
            if ((p.flags & HAS_RESIDUAL) != 0u) {
                v += residual[base + i];
            }
            out[base + i] = v;
        }
    }
}

//!include nn/channel_affine/params.part.wgsl
//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/activation.wgsl

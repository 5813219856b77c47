// stylos-nn: channel_affine.wgsl for planes of a multiple of 4 elements, 4 at a time (lavapipe loads and
// stores lane by lane, so whole vec4s cost fewer of those); hw counts vec4s here.
@group(0) @binding(1) var<storage, read> x: array<vec4f>;
@group(0) @binding(6) var<storage, read_write> out: array<vec4f>;
// Added after the activation when the flags say so (a placeholder otherwise).
@group(0) @binding(7) var<storage, read> residual: array<vec4f>;

// Each workgroup covers 1024 vec4s of one plane (4 per invocation).
@compute @workgroup_size(256)
fn affine4(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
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
            let v = fma(x[base + i] - vec4f(f.x), vec4f(f.y), vec4f(f.z));
            var y = vec4f(activate(v.x, ACT), activate(v.y, ACT), activate(v.z, ACT), activate(v.w, ACT));
            if ((p.flags & HAS_RESIDUAL) != 0u) {
                y += residual[base + i];
            }
            out[base + i] = y;
        }
    }
}

//!include nn/channel_affine/params.part.wgsl
//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/activation.wgsl

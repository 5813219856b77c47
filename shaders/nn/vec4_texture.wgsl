// stylos-nn: a buffer of vec4s written into a 3-D rgba32float texture, texel (x, y, z) = src[(z·h + y)·w + x],
// for layouts whose rows are too short for a buffer-to-texture copy (which takes rows of 256 bytes).
struct Params {
    w: u32, h: u32, d: u32, _p0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> src: array<vec4f>;
@group(0) @binding(2) var dst: texture_storage_3d<rgba32float, write>;

@compute @workgroup_size(256)
fn vec4s_to_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.w * p.h * p.d) {
        return;
    }
    let x = i % p.w;
    let y = (i / p.w) % p.h;
    let z = i / (p.w * p.h);
    textureStore(dst, vec3i(i32(x), i32(y), i32(z)), src[i]);
}

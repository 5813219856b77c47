// stylos-nn: channel_affine4.wgsl on a feature-map texture (texel (x4, y, plane) = columns 4·x4 .. 4·x4 + 3
// of row y), into another such texture or into a buffer `[planes][h][w]` from plane `plane0` on: texel
// fetches are vector gathers on CPU drivers, where each storage load runs one lane at a time. Flags 0
// and no activation make it a plain copy out of the texture.
struct Params {
    c: u32, h: u32, w: u32, chunks: u32,
    planes: u32, flags: u32, eps: f32, plane0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// Pipeline constants: on lavapipe a branch on a uniform value runs both sides.
override ACT: u32 = 0u;
override RESIDUAL: bool = false;
@group(0) @binding(1) var x: texture_storage_3d<rgba32float, read>;
// Added after the activation when RESIDUAL (a feature-map texture of the same shape).
@group(0) @binding(7) var residual: texture_storage_3d<rgba32float, read>;

// The texel `k` of this workgroup's plane, transformed; `valid` false past the plane.
struct Texel {
    valid: bool,
    plane: u32,
    x4: u32,
    y: u32,
    v: vec4f,
}

// The plane of workgroup `wid` and its factors, found once per invocation (four storage loads that
// lavapipe runs lane by lane).
fn plane_of(wid: u32) -> vec4f {
    let plane = wid / p.chunks;
    return vec4f(plane_factors(min(plane, p.planes - 1u), p.c, p.flags, p.eps), f32(plane));
}

// Each workgroup covers 1024 texels of one plane (4 per invocation, `k` = 0 .. 3); `pf` from plane_of.
fn texel(wid: u32, li: u32, k: u32, pf: vec4f) -> Texel {
    var t: Texel;
    t.plane = wid / p.chunks;
    let w4 = (p.w + 3u) / 4u;
    let i = (wid % p.chunks) * 1024u + k * 256u + li;
    t.valid = t.plane < p.planes && i < p.h * w4;
    if (!t.valid) {
        return t;
    }
    let yx = divmod(i, w4);
    t.x4 = yx.y;
    t.y = yx.x;
    let f = pf.xyz;
    let at = vec3i(i32(t.x4), i32(t.y), i32(t.plane));
    let v = fma(textureLoad(x, at) - vec4f(f.x), vec4f(f.y), vec4f(f.z));
    t.v = vec4f(activate(v.x, ACT), activate(v.y, ACT), activate(v.z, ACT), activate(v.w, ACT));
    if (RESIDUAL) {
        t.v += textureLoad(residual, at);
    }
    return t;
}

@group(0) @binding(6) var out_texture: texture_storage_3d<rgba32float, write>;
@group(0) @binding(8) var<storage, read_write> out4: array<vec4f>;
@group(0) @binding(9) var<storage, read_write> out1: array<f32>;
// The _tf entry points take each plane's (m, a, b) from this block (conv_input_factors.wgsl) instead
// of computing them from four storage loads, which lavapipe runs lane by lane, per invocation.
@group(0) @binding(10) var<uniform> tf: array<vec4f, 1024>;

fn plane_of_block(wid: u32) -> vec4f {
    let plane = wid / p.chunks;
    return vec4f(tf[min(plane, p.planes - 1u)].xyz, f32(plane));
}

fn to_texture(wid: u32, li: u32, pf: vec4f) {
    for (var k = 0u; k < 4u; k++) {
        let t = texel(wid, li, k, pf);
        if (t.valid) {
            textureStore(out_texture, vec3i(i32(t.x4), i32(t.y), i32(t.plane)), t.v);
        }
    }
}

// Rows of whole texels (w a multiple of 4): one vec4 store per texel.
fn to_buffer4(wid: u32, li: u32, pf: vec4f) {
    for (var k = 0u; k < 4u; k++) {
        let t = texel(wid, li, k, pf);
        if (t.valid) {
            out4[((p.plane0 + t.plane) * p.h + t.y) * (p.w / 4u) + t.x4] = t.v;
        }
    }
}

fn to_buffer(wid: u32, li: u32, pf: vec4f) {
    for (var k = 0u; k < 4u; k++) {
        let t = texel(wid, li, k, pf);
        if (t.valid) {
            let base = ((p.plane0 + t.plane) * p.h + t.y) * p.w;
            for (var j = 0u; j < 4u; j++) {
                if (4u * t.x4 + j < p.w) {
                    out1[base + 4u * t.x4 + j] = t.v[j];
                }
            }
        }
    }
}

@compute @workgroup_size(256)
fn affine_to_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_texture(wid, li, plane_of(wid));
}

@compute @workgroup_size(256)
fn affine_to_buffer4(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_buffer4(wid, li, plane_of(wid));
}

@compute @workgroup_size(256)
fn affine_to_buffer(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_buffer(wid, li, plane_of(wid));
}

@compute @workgroup_size(256)
fn affine_to_texture_tf(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_texture(wid, li, plane_of_block(wid));
}

@compute @workgroup_size(256)
fn affine_to_buffer4_tf(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_buffer4(wid, li, plane_of_block(wid));
}

@compute @workgroup_size(256)
fn affine_to_buffer_tf(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wid = wg.x + wg.y * nwg.x;
    to_buffer(wid, li, plane_of_block(wid));
}

//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/divmod.wgsl
//!include nn/common/activation.wgsl

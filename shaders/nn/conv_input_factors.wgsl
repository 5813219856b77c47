// stylos-nn: (m, a, b, 0) per input plane, for the fused texture conv kernels (nn/common/conv_window.part.wgsl),
// which read their input as act((x − m)·a + b) from a 16 KiB uniform block: one tiny pass instead of
// four storage loads per input channel in every invocation.
struct Params { c: u32, planes: u32, flags: u32, eps: f32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;

@compute @workgroup_size(64)
fn input_factors(@builtin(global_invocation_id) gid: vec3u) {
    if (gid.x < p.planes) {
        out[gid.x] = vec4f(plane_factors(gid.x, p.c, p.flags, p.eps), 0.0);
    }
}

//!include nn/channel_affine/factors.part.wgsl

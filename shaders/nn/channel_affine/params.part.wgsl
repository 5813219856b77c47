// stylos-nn: the parameters of channel_affine.wgsl and channel_affine4.wgsl.
struct Params {
    c: u32, hw: u32, chunks: u32, planes: u32,
    flags: u32, act: u32, eps: f32, _p0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;

fn factors(plane: u32) -> vec3f {
    return plane_factors(plane, p.c, p.flags, p.eps);
}

// stylos-nn: 3x3 depthwise convolution, stride 1 or 2, as conv2d_dw3x3.wgsl but from a padded-input
// texture: CPU drivers gather texels but run lane-varying storage loads one lane at a time.
struct Params {
    cin: u32, cin_g: u32, cout: u32, cout_g: u32,
    ho: u32, wo: u32, hp: u32, wp: u32,
    kh: u32, kw: u32, sy: u32, sx: u32,
    xb: u32, n_img: u32, n0: u32, has_bias: u32,
    act: u32, _p0: u32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
// Texel (x4, y, plane): padded columns 4·x4 .. 4·x4 + 3 of row y, padding already applied (rows reach
// every window).
@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;
// [c][3][3]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

fn xload(plane: u32, row: u32, tx: u32) -> vec4f {
    return textureLoad(xt, vec3i(i32(tx), i32(row), i32(plane)));
}

//!include nn/conv2d_dw3x3.part.wgsl
//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

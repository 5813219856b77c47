// stylos-nn: 3x3 depthwise convolution (one input channel per output channel), stride 1 or 2, on a
// pre-padded input whose rows are whole vec4s: each invocation computes 8 pixels of a row of one
// channel from three (stride 1) or five (stride 2) vec4 loads per kernel row, each reused for every
// kernel column, where the general kernel (conv2d_dw.wgsl) makes one scalar load per tap and pixel,
// which CPU drivers run lane by lane. The nine weights are loaded once.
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
// [n][c][hp][wp / 4], padding already applied (wp a multiple of 4, reaching every window).
@group(0) @binding(1) var<storage, read> xp: array<vec4f>;
// [c][3][3]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

fn xload(plane: u32, row: u32, tx: u32) -> vec4f {
    return xp[(plane * p.hp + row) * (p.wp / 4u) + tx];
}

//!include nn/conv2d_dw3x3.part.wgsl
//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

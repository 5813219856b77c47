// stylos-nn: 2-D convolution with one input channel per output channel (depthwise, or groups of one) on a
// pre-padded input, any kernel and stride: each invocation computes 8 pixels of a row of one channel.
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
// [n][cin][hp][wp], padding already applied.
@group(0) @binding(1) var<storage, read> xp: array<f32>;
// [cout][cin_g][kh][kw]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.wo) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}

@compute @workgroup_size(WG)
fn conv_dw(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.ho * p.xb, p.cout, p.n_img);
    let n = wk.n;
    let co = wk.blk;
    let it = wk.item;
    let oy = it / p.xb;
    let x0 = (it % p.xb) * 8u;
    let sx = p.sx;
    let ci0 = (co / p.cout_g) * p.cin_g;
    var a0 = vec4f(0.0);
    var a1 = vec4f(0.0);
    var wi = co * p.cin_g * p.kh * p.kw;
    for (var ci = 0u; ci < p.cin_g; ci++) {
        let plane = (n * p.cin + ci0 + ci) * p.hp;
        for (var ky = 0u; ky < p.kh; ky++) {
            var xi = (plane + oy * p.sy + ky) * p.wp + x0 * sx;
            for (var kx = 0u; kx < p.kw; kx++) {
                let wv = vec4f(wt[wi]);
                a0 = fma(wv, vec4f(xp[xi], xp[xi + sx], xp[xi + 2u * sx], xp[xi + 3u * sx]), a0);
                a1 = fma(wv, vec4f(xp[xi + 4u * sx], xp[xi + 5u * sx], xp[xi + 6u * sx], xp[xi + 7u * sx]), a1);
                xi += 1u;
                wi += 1u;
            }
        }
    }
    if (!wk.valid) {
        return;
    }
    let b = select(0.0, bias[co], p.has_bias != 0u);
    let base = ((p.n0 + n) * p.cout + co) * p.ho * p.wo + oy * p.wo;
    store4(base, x0, a0, b);
    store4(base, x0 + 4u, a1, b);
}

//!include nn/common/activation.wgsl
//!include nn/common/conv_work.wgsl

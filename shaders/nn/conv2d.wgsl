// stylos-nn: direct 2-D convolution, any kernel, stride, padding (zero or reflect) and groups; one output
// element per invocation. The general path behind the blocked 3x3 kernel.
struct Params {
    cin: u32, h: u32, w: u32, cout: u32,
    ho: u32, wo: u32, kh: u32, kw: u32,
    sy: u32, sx: u32, pt: u32, pl: u32,
    cin_g: u32, cout_g: u32, reflect: u32, has_bias: u32,
    act: u32, total: u32, _p0: u32, _p1: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
@group(0) @binding(1) var<storage, read> x: array<f32>;
// [cout][cin / groups][kh][kw]
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

// Source index along one axis, or -1 for a zero (PyTorch's ReflectionPad2d: edge not repeated).
fn source(i: i32, n: i32, reflect: bool) -> i32 {
    if (i >= 0 && i < n) {
        return i;
    }
    if (!reflect) {
        return -1;
    }
    if (i < 0) {
        return -i;
    }
    return 2 * n - 2 - i;
}

@compute @workgroup_size(256)
fn conv2d(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let ox = i % p.wo;
    var t = i / p.wo;
    let oy = t % p.ho;
    t = t / p.ho;
    let co = t % p.cout;
    let n = t / p.cout;
    let ci0 = (co / p.cout_g) * p.cin_g;
    let refl = p.reflect != 0u;
    let taps = p.kh * p.kw;
    var acc = 0.0;
    for (var ky = 0u; ky < p.kh; ky++) {
        let sy = source(i32(oy * p.sy + ky) - i32(p.pt), i32(p.h), refl);
        if (sy < 0) {
            continue;
        }
        for (var kx = 0u; kx < p.kw; kx++) {
            let sx = source(i32(ox * p.sx + kx) - i32(p.pl), i32(p.w), refl);
            if (sx < 0) {
                continue;
            }
            var xi = (n * p.cin + ci0) * p.h * p.w + u32(sy) * p.w + u32(sx);
            var wi = co * p.cin_g * taps + ky * p.kw + kx;
            for (var c = 0u; c < p.cin_g; c++) {
                acc = fma(x[xi], wt[wi], acc);
                xi += p.h * p.w;
                wi += taps;
            }
        }
    }
    if (p.has_bias != 0u) {
        acc += bias[co];
    }
    out[i] = activate(acc, ACT);
}

//!include nn/common/activation.wgsl

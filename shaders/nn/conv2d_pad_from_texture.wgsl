// stylos-nn: conv2d_pad_texture.wgsl reading its input from a feature-map texture (texel (x4, y, plane)
// = columns 4·x4 .. 4·x4 + 3 of row y, unpadded, as the texture conv kernels write it) instead of a
// buffer. Texel fetches are vector gathers on CPU drivers, where each storage load runs one lane at a
// time. Writes T(x) = up(act((x − m)·a + b)) (no residual) into the padded texture.
struct Params {
    c: u32, h: u32, w: u32, hp: u32,
    wp: u32, pt: u32, pl: u32, hl: u32,
    wl: u32, reflect: u32, n0: u32, total: u32,
    up_log2: u32, flags: u32, act: u32, eps: f32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: a switch on a uniform runs every case on lavapipe.
override ACT: u32 = 0u;
@group(0) @binding(1) var x: texture_storage_3d<rgba32float, read>;
@group(0) @binding(6) var out: texture_storage_3d<rgba32float, write>;

// Texture column of padded column xx (upsampled coordinates in, source out), or -1 for a zero.
fn column(xx: u32) -> i32 {
    let sx = source(i32(xx) - i32(p.pl), i32(p.w), p.reflect != 0u);
    if (xx >= p.wl || sx < 0) {
        return -1;
    }
    return sx >> p.up_log2;
}

// Element k (0 .. 19) of the five texels t0 .. t4, by selects: lavapipe would spill a dynamically
// indexed array to memory lane by lane.
fn pick(t0: vec4f, t1: vec4f, t2: vec4f, t3: vec4f, t4: vec4f, k: i32) -> f32 {
    let t = select(select(select(select(t0, t1, k >= 4), t2, k >= 8), t3, k >= 12), t4, k >= 16);
    let c = k & 3;
    return select(select(t.x, t.y, c == 1), select(t.z, t.w, c == 3), c >= 2);
}

// Each invocation writes four texels (16 padded columns) of a padded row. Their source columns lie
// within 20 consecutive ones (reflection maps a run of columns onto a run no longer, upsampling halves
// it), so five texel fetches hold all of them.
@compute @workgroup_size(256)
fn pad_from_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let segs = (p.wp + 15u) / 16u;
    let x0 = (i % segs) * 16u;
    let row = i / segs;
    let yy = row % p.hp;
    let plane = row / p.hp;
    let sy = source(i32(yy) - i32(p.pt), i32(p.h), p.reflect != 0u);
    let g = p.n0 * p.c + plane;
    let row_ok = yy < p.hl && sy >= 0;
    let ty = max(sy, 0) >> p.up_log2;
    let f = plane_factors(g, p.c, p.flags, p.eps);
    var cols: array<i32, 16>;
    var first = 1 << 30u;
    for (var j = 0u; j < 16u; j++) {
        cols[j] = column(x0 + j);
        if (cols[j] >= 0) {
            first = min(first, cols[j] >> 2u);
        }
    }
    let last = i32(((p.w >> p.up_log2) + 3u) / 4u) - 1;
    let t0 = textureLoad(x, vec3i(min(first, last), ty, i32(g)));
    let t1 = textureLoad(x, vec3i(min(first + 1, last), ty, i32(g)));
    let t2 = textureLoad(x, vec3i(min(first + 2, last), ty, i32(g)));
    let t3 = textureLoad(x, vec3i(min(first + 3, last), ty, i32(g)));
    let t4 = textureLoad(x, vec3i(min(first + 4, last), ty, i32(g)));
    for (var t = 0u; t < 4u; t++) {
        let xx = x0 + 4u * t;
        if (xx < p.wp) {
            var v = vec4f(0.0);
            for (var j = 0u; j < 4u; j++) {
                let col = cols[4u * t + j];
                let y = activate(fma(pick(t0, t1, t2, t3, t4, col - 4 * first) - f.x, f.y, f.z), ACT);
                v[j] = select(0.0, y, row_ok && col >= 0);
            }
            textureStore(out, vec3i(i32(xx / 4u), i32(yy), i32(plane)), v);
        }
    }
}

//!include nn/channel_affine/factors.part.wgsl
//!include nn/common/activation.wgsl
//!include nn/common/pad_source.wgsl

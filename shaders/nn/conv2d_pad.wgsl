// stylos-nn: copies images of an NCHW tensor into a zero- or reflect-padded buffer whose rows are vec4 aligned.
// hl, wl: the logical padded extent; total: invocations, rows * ceil(wp / 8).
struct Params {
    c: u32, h: u32, w: u32, hp: u32,
    wp: u32, pt: u32, pl: u32, hl: u32,
    wl: u32, reflect: u32, n0: u32, total: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

// Each invocation writes 8 consecutive elements of a padded row, so the row's source is found once.
@compute @workgroup_size(256)
fn pad(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.total) {
        return;
    }
    let segs = (p.wp + 7u) / 8u;
    let x0 = (i % segs) * 8u;
    let row = i / segs;
    let yy = row % p.hp;
    let plane = row / p.hp;
    let refl = p.reflect != 0u;
    // Rows and columns past the logical padded extent only feed outputs that are never stored.
    let sy = source(i32(yy) - i32(p.pt), i32(p.h), refl);
    let row_ok = yy < p.hl && sy >= 0;
    let src = ((p.n0 * p.c + plane) * p.h + u32(max(sy, 0))) * p.w;
    let dst = row * p.wp;
    for (var j = 0u; j < 8u; j++) {
        let xx = x0 + j;
        if (xx < p.wp) {
            var v = 0.0;
            let sx = source(i32(xx) - i32(p.pl), i32(p.w), refl);
            if (row_ok && xx < p.wl && sx >= 0) {
                v = x[src + u32(sx)];
            }
            out[dst + xx] = v;
        }
    }
}

//!include nn/common/pad_source.wgsl

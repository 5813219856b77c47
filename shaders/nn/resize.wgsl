// stylos-nn: bilinear resize (PyTorch's align_corners true and false, no antialias) and nearest
// upsampling by an integer factor, of the last two axes. Each invocation writes 4 outputs of a row.
struct Params {
    h: u32, w: u32, ho: u32, wo: u32,
    items: u32, align: u32, factor: u32, _p0: u32,
    scale_y: f32, scale_x: f32, _p1: u32, _p2: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

// Source coordinate of output index `d`, as PyTorch's area_pixel_compute_source_index.
fn source(d: u32, scale: f32) -> f32 {
    if (p.align != 0u) {
        return scale * f32(d);
    }
    return max(scale * (f32(d) + 0.5) - 0.5, 0.0);
}

@compute @workgroup_size(256)
fn bilinear(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.items) {
        return;
    }
    let wq = (p.wo + 3u) / 4u;
    let ox0 = (i % wq) * 4u;
    let row = i / wq;
    let oy = row % p.ho;
    let plane = row / p.ho;
    let sy = source(oy, p.scale_y);
    let y0 = min(u32(sy), p.h - 1u);
    let y1 = select(y0, y0 + 1u, y0 + 1u < p.h);
    let ly1 = sy - f32(y0);
    let ly0 = 1.0 - ly1;
    let r0 = (plane * p.h + y0) * p.w;
    let r1 = (plane * p.h + y1) * p.w;
    let o = row * p.wo;
    for (var j = 0u; j < 4u; j++) {
        let ox = ox0 + j;
        if (ox < p.wo) {
            let sx = source(ox, p.scale_x);
            let x0 = min(u32(sx), p.w - 1u);
            let x1 = select(x0, x0 + 1u, x0 + 1u < p.w);
            let lx1 = sx - f32(x0);
            let lx0 = 1.0 - lx1;
            out[o + ox] = ly0 * (lx0 * x[r0 + x0] + lx1 * x[r0 + x1]) + ly1 * (lx0 * x[r1 + x0] + lx1 * x[r1 + x1]);
        }
    }
}

@compute @workgroup_size(256)
fn nearest(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.items) {
        return;
    }
    let wq = (p.wo + 3u) / 4u;
    let ox0 = (i % wq) * 4u;
    let row = i / wq;
    let oy = row % p.ho;
    let plane = row / p.ho;
    let r = (plane * p.h + oy / p.factor) * p.w;
    let o = row * p.wo;
    for (var j = 0u; j < 4u; j++) {
        let ox = ox0 + j;
        if (ox < p.wo) {
            out[o + ox] = x[r + ox / p.factor];
        }
    }
}

// stylos-model: the Stylos network's per-pixel outputs of one view from its three heads' raw maps
// (STYLOS-MODEL.md §4.1-4.2): depth = exp(depth channel 0); the world point from integer pixel
// coordinates, X_cam = ((x − cx)·d/fx, (y − cy)·d/fy, d), X = Rᵀ(X_cam − t); the geometry head's
// channels 0..8 and the colour head's 0..3 as raw features; the geometry channel 8 as the fusion
// logit. Every output is written at pixel `first + y·W + x` of buffers holding all views.
struct Params {
    w: u32, h: u32, first: u32, _p0: u32,
    fx: f32, fy: f32, cx: f32, cy: f32,
    // Rows of the world-to-camera rotation, and the translation, as vec4s (w unused).
    r0: vec4f, r1: vec4f, r2: vec4f, t: vec4f,
}
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> depth_raw: array<f32>;
@group(0) @binding(2) var<storage, read> geo_raw: array<f32>;
@group(0) @binding(3) var<storage, read> colour_raw: array<f32>;
@group(0) @binding(4) var<storage, read_write> depth: array<f32>;
@group(0) @binding(5) var<storage, read_write> points: array<f32>;
@group(0) @binding(6) var<storage, read_write> conf: array<f32>;
// [T, 8] geometry features and [T, 3] colour features (two fusion groups).
@group(0) @binding(7) var<storage, read_write> geo_feats: array<f32>;
@group(0) @binding(8) var<storage, read_write> colour_feats: array<f32>;

@compute @workgroup_size(256)
fn pixels(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    let plane = p.w * p.h;
    if (i >= plane) {
        return;
    }
    let x = f32(i % p.w);
    let y = f32(i / p.w);
    let d = exp(depth_raw[i]);
    let xc = vec3f((x - p.cx) * d / p.fx, (y - p.cy) * d / p.fy, d);
    let rel = xc - p.t.xyz;
    let world = p.r0.xyz * rel.x + p.r1.xyz * rel.y + p.r2.xyz * rel.z;
    let o = p.first + i;
    depth[o] = d;
    points[3u * o] = world.x;
    points[3u * o + 1u] = world.y;
    points[3u * o + 2u] = world.z;
    for (var c = 0u; c < 8u; c++) {
        geo_feats[8u * o + c] = geo_raw[c * plane + i];
    }
    conf[o] = geo_raw[8u * plane + i];
    for (var c = 0u; c < 3u; c++) {
        colour_feats[3u * o + c] = colour_raw[c * plane + i];
    }
}

// stylos-splat: the tile rasterizer without workgroup memory or barriers: each invocation walks its
// tile's depth-sorted list itself. All invocations of a tile read the same entries, which CPU
// drivers (lavapipe) serve from cache; same compositing rules as rasterize.wgsl.
struct Params { width: u32, height: u32, tiles_x: u32, _p0: u32, background: vec4f }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> ranges: array<u32>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read> projected: array<Projected>;
@group(0) @binding(4) var<storage, read_write> rgba: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> depth_out: array<f32>;

@compute @workgroup_size(16, 16)
fn rasterize_direct(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u) {
    let tile = wg.x + wg.y * p.tiles_x;
    let px = wg.x * 16u + lid.x;
    let py = wg.y * 16u + lid.y;
    if (px >= p.width || py >= p.height) {
        return;
    }
    let pixel = vec2f(f32(px) + 0.5, f32(py) + 0.5);
    let start = ranges[2u * tile];
    let end = max(ranges[2u * tile + 1u], start);
    var transmittance = 1.0;
    var color = vec3f(0.0);
    var depth = 0.0;
    for (var q = start; q < end; q++) {
        // Load members only as far as they are needed: most pairs stop at the σ or α test.
        let i = order[q];
        let d = projected[i].xy - pixel;
        let conic = projected[i].conic;
        let sigma = 0.5 * (conic.x * d.x * d.x + conic.z * d.y * d.y) + conic.y * d.x * d.y;
        // σ < 0, or α certainly under 1/255 (a margin keeps the exact test below authoritative).
        if (sigma < 0.0 || sigma > conic.w + 1e-3) {
            continue;
        }
        let alpha = min(0.999, projected[i].opacity * exp(-sigma));
        if (alpha < 1.0 / 255.0) {
            continue;
        }
        let next = transmittance * (1.0 - alpha);
        if (next <= 1e-4) {
            break;
        }
        let vis = alpha * transmittance;
        color += projected[i].color.xyz * vis;
        depth += projected[i].depth * vis;
        transmittance = next;
    }
    let o = py * p.width + px;
    rgba[o] = vec4f(color + transmittance * p.background.xyz, 1.0 - transmittance);
    depth_out[o] = depth;
}

//!include splat/common.part.wgsl

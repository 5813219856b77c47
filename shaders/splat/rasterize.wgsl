// stylos-splat: one 16×16 workgroup per tile, one invocation per pixel. The tile's Gaussians are
// loaded 256 at a time into workgroup memory and composited front to back with gsplat's rules:
// skip σ < 0 and α < 1/255, α capped at 0.999, stop before transmittance would reach 1e-4.
struct Params { width: u32, height: u32, tiles_x: u32, _p0: u32, background: vec4f }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> ranges: array<u32>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read> projected: array<Projected>;
@group(0) @binding(4) var<storage, read_write> rgba: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> depth_out: array<f32>;

var<workgroup> xy_opacity: array<vec4f, 256>;
var<workgroup> conics: array<vec4f, 256>;
var<workgroup> colors: array<vec4f, 256>;
var<workgroup> done_count: atomic<u32>;
var<workgroup> tile_range: vec2u;

@compute @workgroup_size(16, 16)
fn rasterize(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u, @builtin(local_invocation_index) li: u32) {
    let tile = wg.x + wg.y * p.tiles_x;
    let px = wg.x * 16u + lid.x;
    let py = wg.y * 16u + lid.y;
    let inside = px < p.width && py < p.height;
    let pixel = vec2f(f32(px) + 0.5, f32(py) + 0.5);
    if (li == 0u) {
        tile_range = vec2u(ranges[2u * tile], max(ranges[2u * tile + 1u], ranges[2u * tile]));
    }
    // The same for the whole workgroup, so the barriers in the loop stay in uniform control flow.
    let range = workgroupUniformLoad(&tile_range);
    let start = range.x;
    let end = range.y;
    var transmittance = 1.0;
    var color = vec3f(0.0);
    var depth = 0.0;
    var done = !inside;
    if (li == 0u) {
        atomicStore(&done_count, 0u);
    }
    workgroupBarrier();
    if (done) {
        atomicAdd(&done_count, 1u);
    }
    for (var batch = start; batch < end; batch += 256u) {
        // Stop loading once every pixel of the tile is finished.
        if (workgroupUniformLoad(&done_count) == 256u) {
            break;
        }
        let q = batch + li;
        if (q < end) {
            let pr = projected[order[q]];
            xy_opacity[li] = vec4f(pr.xy, pr.opacity, pr.depth);
            conics[li] = pr.conic;
            colors[li] = pr.color;
        }
        workgroupBarrier();
        let count = min(256u, end - batch);
        for (var j = 0u; j < count && !done; j++) {
            let g = xy_opacity[j];
            let d = g.xy - pixel;
            let co = conics[j];
            let sigma = 0.5 * (co.x * d.x * d.x + co.z * d.y * d.y) + co.y * d.x * d.y;
            // σ < 0, or α certainly under 1/255 (a margin keeps the exact test below authoritative).
            if (sigma < 0.0 || sigma > co.w + 1e-3) {
                continue;
            }
            let alpha = min(0.999, g.z * exp(-sigma));
            if (alpha < 1.0 / 255.0) {
                continue;
            }
            let next = transmittance * (1.0 - alpha);
            if (next <= 1e-4) {
                done = true;
                atomicAdd(&done_count, 1u);
                break;
            }
            let vis = alpha * transmittance;
            color += colors[j].xyz * vis;
            depth += g.w * vis;
            transmittance = next;
        }
        workgroupBarrier();
    }
    if (inside) {
        let o = py * p.width + px;
        rgba[o] = vec4f(color + transmittance * p.background.xyz, 1.0 - transmittance);
        depth_out[o] = depth;
    }
}

//!include splat/common.part.wgsl

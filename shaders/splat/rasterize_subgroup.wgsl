// stylos-splat: the tile rasterizer for CPU drivers with subgroups of at least 8 lanes (lavapipe).
// There a load whose address differs per lane runs lane by lane, so loads are made to carry distinct
// data: each lane loads a different one of the next 8 entries of its tile's depth-sorted list and
// the subgroup shares them with subgroupBroadcast. Each lane composites a 2×2 pixel block, so one
// 16×16 tile is 64 invocations; a subgroup stops when all its pixels are finished. Same compositing
// rules as rasterize.wgsl: skip σ < 0 and α < 1/255, α capped at 0.999, stop before transmittance
// would reach 1e-4.
struct Params { width: u32, height: u32, tiles_x: u32, _p0: u32, background: vec4f }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> ranges: array<u32>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read> projected: array<Projected>;
@group(0) @binding(4) var<storage, read_write> rgba: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> depth_out: array<f32>;

// Four pixels, one per component. `t` is the transmittance, negated once the pixel has stopped.
struct Block { px: vec4f, py: vec4f, t: vec4f, r: vec4f, g: vec4f, b: vec4f, d: vec4f }

// g0 = (x, y, depth, opacity), g1 = conic (a, b, c, ln(255·opacity)), g2 = colour.
fn blend(s: ptr<function, Block>, g0: vec4f, g1: vec4f, g2: vec4f) {
    let dx = g0.x - (*s).px;
    let dy = g0.y - (*s).py;
    let sigma = 0.5 * (g1.x * dx * dx + g1.z * dy * dy) + g1.y * dx * dy;
    let alpha = min(vec4f(0.999), g0.w * exp(-sigma));
    let t = (*s).t;
    // σ > w + margin means α is certainly under 1/255; the exact α test stays authoritative.
    let take = (t > vec4f(0.0)) & (sigma >= vec4f(0.0)) & (sigma <= vec4f(g1.w + 1e-3))
        & (alpha >= vec4f(1.0 / 255.0));
    let next = t * (1.0 - alpha);
    let stop = take & (next <= vec4f(1e-4));
    let add = take & !stop;
    let vis = select(vec4f(0.0), alpha * t, add);
    (*s).r += g2.x * vis;
    (*s).g += g2.y * vis;
    (*s).b += g2.z * vis;
    (*s).d += g0.z * vis;
    (*s).t = select(select(t, next, add), -t, stop);
}

fn finish(s: ptr<function, Block>, k: u32, x: u32, y: u32) {
    if (x < p.width && y < p.height) {
        let t = abs((*s).t[k]);
        let o = y * p.width + x;
        rgba[o] = vec4f(vec3f((*s).r[k], (*s).g[k], (*s).b[k]) + t * p.background.xyz, 1.0 - t);
        depth_out[o] = (*s).d[k];
    }
}

@compute @workgroup_size(64)
fn rasterize_subgroup(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {
    let tile = wg.x + wg.y * p.tiles_x;
    // Lane li covers the 2×2 block at (2·(li % 8), 2·(li / 8)) of the tile.
    let x0 = wg.x * 16u + 2u * (li % 8u);
    let y0 = wg.y * 16u + 2u * (li / 8u);
    var s: Block;
    s.px = vec4f(f32(x0), f32(x0 + 1u), f32(x0), f32(x0 + 1u)) + 0.5;
    s.py = vec4f(f32(y0), f32(y0), f32(y0 + 1u), f32(y0 + 1u)) + 0.5;
    let inside = vec4<bool>(x0 < p.width, x0 + 1u < p.width, x0 < p.width, x0 + 1u < p.width)
        & vec4<bool>(y0 < p.height, y0 < p.height, y0 + 1u < p.height, y0 + 1u < p.height);
    s.t = select(vec4f(-1.0), vec4f(1.0), inside);
    let start = ranges[2u * tile];
    let end = max(ranges[2u * tile + 1u], start);
    for (var batch = start; batch < end; batch += 8u) {
        let q = batch + lane % 8u;
        let i = order[min(q, end - 1u)];
        var g0 = vec4f(projected[i].xy, projected[i].depth, projected[i].opacity);
        // Past the end of the list: zero opacity, so nothing is taken.
        g0.w = select(0.0, g0.w, q < end);
        let g1 = projected[i].conic;
        let g2 = projected[i].color;
        blend(&s, subgroupBroadcast(g0, 0u), subgroupBroadcast(g1, 0u), subgroupBroadcast(g2, 0u));
        blend(&s, subgroupBroadcast(g0, 1u), subgroupBroadcast(g1, 1u), subgroupBroadcast(g2, 1u));
        blend(&s, subgroupBroadcast(g0, 2u), subgroupBroadcast(g1, 2u), subgroupBroadcast(g2, 2u));
        blend(&s, subgroupBroadcast(g0, 3u), subgroupBroadcast(g1, 3u), subgroupBroadcast(g2, 3u));
        blend(&s, subgroupBroadcast(g0, 4u), subgroupBroadcast(g1, 4u), subgroupBroadcast(g2, 4u));
        blend(&s, subgroupBroadcast(g0, 5u), subgroupBroadcast(g1, 5u), subgroupBroadcast(g2, 5u));
        blend(&s, subgroupBroadcast(g0, 6u), subgroupBroadcast(g1, 6u), subgroupBroadcast(g2, 6u));
        blend(&s, subgroupBroadcast(g0, 7u), subgroupBroadcast(g1, 7u), subgroupBroadcast(g2, 7u));
        if (subgroupAll(all(s.t <= vec4f(0.0)))) {
            break;
        }
    }
    finish(&s, 0u, x0, y0);
    finish(&s, 1u, x0 + 1u, y0);
    finish(&s, 2u, x0, y0 + 1u);
    finish(&s, 3u, x0 + 1u, y0 + 1u);
}

//!include splat/common.part.wgsl

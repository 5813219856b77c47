// stylos-nn: nearest 2x upsampling of planes of even width: each invocation reads two neighbouring inputs
// and writes the 2x4 block they become as two vec4s (lavapipe stores lane by lane, so whole vec4s cost
// fewer of those).
struct Params { items: u32, half_w: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> x: array<vec2f>;
@group(0) @binding(2) var<storage, read_write> out: array<vec4f>;

@compute @workgroup_size(256)
fn nearest2(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.items) {
        return;
    }
    // Input row r (over all planes) becomes output rows 2r and 2r + 1, each of half_w vec4s.
    let q = i % p.half_w;
    let r = i / p.half_w;
    let v = x[i];
    let o = vec4f(v.x, v.x, v.y, v.y);
    out[2u * r * p.half_w + q] = o;
    out[(2u * r + 1u) * p.half_w + q] = o;
}

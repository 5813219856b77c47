// stylos-viewer: a rendered frame (RGB composited over the background, f32 [H, W, 4]) → RGBA8 words
// in rows of `row_words` (a multiple of 64, as buffer-to-texture copies need), alpha opaque.
struct Params { width: u32, height: u32, row_words: u32, _p: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> frame: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> out: array<u32>;

@compute @workgroup_size(8, 8)
fn pack_rgba8(@builtin(global_invocation_id) id: vec3u) {
    if (id.x >= p.width || id.y >= p.height) {
        return;
    }
    let c = frame[id.y * p.width + id.x];
    out[id.y * p.row_words + id.x] = pack4x8unorm(vec4f(clamp(c.rgb, vec3f(0.0), vec3f(1.0)), 1.0));
}

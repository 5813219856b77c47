// stylos-nn: GEMM weights stored as 16-bit halves, two per u32 (HALF_KIND 1 = f16, 2 = bf16).
override HALF_KIND: u32 = 2u;
@group(0) @binding(2) var<storage, read> w: array<vec2u>;

fn widen(word: u32) -> vec2f {
    if (HALF_KIND == 1u) {
        return unpack2x16float(word);
    }
    // bf16 is the upper half of an f32.
    return vec2f(bitcast<f32>(word << 16u), bitcast<f32>(word & 0xffff0000u));
}

fn load_w_vec4(i: u32) -> vec4f {
    let q = w[i];
    return vec4f(widen(q.x), widen(q.y));
}

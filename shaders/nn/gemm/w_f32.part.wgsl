// stylos-nn: GEMM weights stored as f32.
@group(0) @binding(2) var<storage, read> w: array<vec4f>;

fn load_w_vec4(i: u32) -> vec4f {
    return w[i];
}

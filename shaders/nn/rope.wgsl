// stylos-nn: 2D rotary position embedding (VGGT, base 100): first half of head_dim turned by y, second by x.
//
// One invocation per rotated pair (i, i + d/2) of a half of size d = D/2. Angles are position ·
// inverse frequency in f32 (the table comes from the CPU, computed as the original does).

struct Params {
    pairs: u32,    // rows · D/2
    heads: u32,
    tokens: u32,
    quarter: u32,  // D/4: pairs per half, also the number of frequencies
    x: vec4<u32>,  // input offset and batch, head, token strides (elements)
    o: vec4<u32>,  // output strides
    pos_f32: u32,  // positions stored as f32 (1) or i32 (0)
    _p0: u32,
    _p1: u32,
    _p2: u32,
    inv_freq: array<vec4<f32>, 16>,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> xs: array<f32>;
@group(0) @binding(2) var<storage, read> pos: array<u32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn rope2d(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let w = (wg.x + wg.y * nwg.x) * 256u + li;
    if (w >= p.pairs) {
        return;
    }
    let per_row = 2u * p.quarter;
    let row = w / per_row;
    let j = w % per_row;
    let half = j / p.quarter;
    let i = j % p.quarter;
    let l = row % p.tokens;
    let bh = row / p.tokens;
    let h = bh % p.heads;
    let b = bh / p.heads;

    let raw = pos[(b * p.tokens + l) * 2u + half];
    let t = select(f32(bitcast<i32>(raw)), bitcast<f32>(raw), p.pos_f32 != 0u);
    let angle = t * p.inv_freq[i / 4u][i % 4u];
    let c = cos(angle);
    let s = sin(angle);

    let e1 = half * per_row + i;
    let e2 = e1 + p.quarter;
    let xb = p.x.x + b * p.x.y + h * p.x.z + l * p.x.w;
    let ob = p.o.x + b * p.o.y + h * p.o.z + l * p.o.w;
    let x1 = xs[xb + e1];
    let x2 = xs[xb + e2];
    out[ob + e1] = x1 * c - x2 * s;
    out[ob + e2] = x2 * c + x1 * s;
}

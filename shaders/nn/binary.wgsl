// stylos-nn: out = a (op) b, where b repeats along the leading dimensions of a (b.len divides a.len).
struct Params { n: u32, op: u32, nb: u32, _pad: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> a: array<f32>;
@group(0) @binding(2) var<storage, read> b: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn binary(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i >= p.n) {
        return;
    }
    let x = a[i];
    let y = b[i % p.nb];
    switch p.op {
        case 1u: { out[i] = x * y; }
        default: { out[i] = x + y; }
    }
}

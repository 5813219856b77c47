// stylos-nn: pointwise activation of a tensor, and add / multiply with a broadcast trailing operand.
struct Params { n: u32, op: u32, nb: u32, _pad: u32 }
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
@group(0) @binding(1) var<storage, read> a: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

fn index(wg: vec3u, nwg: vec3u, li: u32) -> u32 {
    return (wg.x + wg.y * nwg.x) * 256u + li;
}

@compute @workgroup_size(256)
fn unary(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = index(wg, nwg, li);
    if (i < p.n) {
        out[i] = activate(a[i], ACT);
    }
}

//!include nn/common/activation.wgsl

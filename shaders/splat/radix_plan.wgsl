// stylos-splat: indirect dispatch sizes for a radix sort whose pass count is decided on the GPU
// (plan[0] passes of at most `max_passes`): passes past the plan get zero workgroups, and one of two
// copies moves the result into the buffer the full number of passes would have ended in.
struct Params { max_passes: u32, max_per_dim: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read> plan: array<u32>;
@group(0) @binding(3) var<storage, read_write> args: array<u32>;

fn folded(at: u32, groups: u32) {
    let y = max(1u, (groups + p.max_per_dim - 1u) / p.max_per_dim);
    args[at] = (groups + y - 1u) / y;
    args[at + 1u] = y;
    args[at + 2u] = 1u;
    args[at + 3u] = 0u;
}

@compute @workgroup_size(1)
fn radix_plan() {
    let n = count[0];
    let passes = clamp(plan[0], 1u, p.max_passes);
    let blocks = (n + 1023u) / 1024u;
    for (var i = 0u; i < p.max_passes; i++) {
        let on = i < passes;
        folded(8u * i, select(0u, blocks, on));
        folded(8u * i + 4u, select(0u, 1u, on));
    }
    // After k passes the data is in scratch set 1 (k odd) or 2 (k even); move it to where
    // max_passes passes would have put it.
    let differ = (passes % 2u) != (p.max_passes % 2u);
    let copies = (n + 255u) / 256u;
    folded(8u * p.max_passes, select(0u, copies, differ && passes % 2u == 1u));
    folded(8u * p.max_passes + 4u, select(0u, copies, differ && passes % 2u == 0u));
}

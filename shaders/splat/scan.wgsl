// stylos-splat: exclusive prefix sum of per-Gaussian tile counts taken in depth order
// (offsets[k] for the Gaussian order[k]; one workgroup, chunked), and the total:
// sizes[0] = min(total, capacity) (what later passes process), sizes[1] = the true total.
struct Params { n: u32, capacity: u32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> counts: array<u32>;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read_write> offsets: array<u32>;
@group(0) @binding(4) var<storage, read_write> sizes: array<u32>;

var<workgroup> partial: array<u32, 256>;

@compute @workgroup_size(256)
fn scan(@builtin(local_invocation_index) li: u32) {
    let chunk = (p.n + 255u) / 256u;
    let start = min(li * chunk, p.n);
    let end = min(start + chunk, p.n);
    var sum = 0u;
    for (var j = start; j < end; j++) {
        sum += counts[order[j]];
    }
    partial[li] = sum;
    workgroupBarrier();
    if (li == 0u) {
        var run = 0u;
        for (var t = 0u; t < 256u; t++) {
            let v = partial[t];
            partial[t] = run;
            run += v;
        }
        sizes[0] = min(run, p.capacity);
        sizes[1] = run;
    }
    workgroupBarrier();
    var run = partial[li];
    for (var j = start; j < end; j++) {
        offsets[j] = run;
        run += counts[order[j]];
    }
}

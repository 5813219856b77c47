// stylos-splat: radix sort pass 2 of 3: exclusive prefix sum of the digit-major block counts, so that
// hist[d * blocks + b] becomes where block b's keys with digit d start. One workgroup.
struct Params { _p0: u32, _p1: u32, _p2: u32, _p3: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read_write> hist: array<u32>;

var<workgroup> partial: array<u32, 256>;
var<workgroup> shared_n: u32;

@compute @workgroup_size(256)
fn radix_scan(@builtin(local_invocation_index) li: u32) {
    // Every kernel binds its parameter block (binding 0), used or not.
    _ = p._p0;
    if (li == 0u) {
        shared_n = count[0];
    }
    let n = workgroupUniformLoad(&shared_n);
    let total = 16u * ((n + 1023u) / 1024u);
    let chunk = (total + 255u) / 256u;
    let start = min(li * chunk, total);
    let end = min(start + chunk, total);
    var sum = 0u;
    for (var j = start; j < end; j++) {
        sum += hist[j];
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
    }
    workgroupBarrier();
    var run = partial[li];
    for (var j = start; j < end; j++) {
        let v = hist[j];
        hist[j] = run;
        run += v;
    }
}

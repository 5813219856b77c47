// stylos-nn: merges two sets of per-channel statistics (mean, biased variance) taken over disjoint
// parts of the same data, with weight fractions fa + fb = 1 (Chan et al.'s pairwise update):
// mean = fa·ma + fb·mb, var = fa·(va + (ma − mean)²) + fb·(vb + (mb − mean)²).
struct Params { c: u32, fa: f32, fb: f32, _p0: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> mean_a: array<f32>;
@group(0) @binding(2) var<storage, read> var_a: array<f32>;
@group(0) @binding(3) var<storage, read> mean_b: array<f32>;
@group(0) @binding(4) var<storage, read> var_b: array<f32>;
@group(0) @binding(5) var<storage, read_write> mean_out: array<f32>;
@group(0) @binding(6) var<storage, read_write> var_out: array<f32>;

@compute @workgroup_size(64)
fn combine(@builtin(global_invocation_id) gid: vec3u) {
    let c = gid.x;
    if (c >= p.c) {
        return;
    }
    let ma = mean_a[c];
    let mb = mean_b[c];
    let m = p.fa * ma + p.fb * mb;
    let da = ma - m;
    let db = mb - m;
    mean_out[c] = m;
    var_out[c] = p.fa * (var_a[c] + da * da) + p.fb * (var_b[c] + db * db);
}

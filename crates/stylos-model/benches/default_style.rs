//! Default style networks on the current adapter: `cargo bench -p stylos-model --bench default_style
//! [-- --json] [-- --runs=N]`. Median wall time of N runs after one warm-up, each one submission and
//! one readback of the result. `STYLOS_PROFILE=1` prints the GPU time per kernel of one run,
//! `STYLOS_BENCH_RUNS=1` the time of every run.
//! `bench/ort_default_style.py --with-wgpu` runs this next to onnxruntime.
use std::collections::BTreeMap;
use std::time::Instant;

use stylos_gpu::{Batch, GpuContext, GpuOptions, Tensor};
use stylos_model::default_style::{MultiStyle26, NormMode, StylePredictor, StyleTransformer};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn image(n: usize, side: usize) -> Vec<f32> {
    (0..n * 3 * side * side)
        .map(|i| 0.5 + 0.4 * ((i as f32) * 0.013).sin())
        .collect()
}

/// Median ms of `run` (which records into a batch and returns the tensor to read back).
fn time(ctx: &GpuContext, runs: usize, label: &str, run: &dyn Fn(&mut Batch) -> Tensor) -> f64 {
    let mut times = Vec::new();
    for i in 0..=runs {
        let t = Instant::now();
        let mut b = Batch::new(ctx);
        let out = run(&mut b);
        b.submit().unwrap();
        out.to_f32_vec(ctx).unwrap();
        if i > 0 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        // STYLOS_BENCH_RUNS=1: every run's time, to tell drift within a process from drift across.
        if i > 0 && std::env::var_os("STYLOS_BENCH_RUNS").is_some() {
            eprintln!("{label}: run {i}: {:.1} ms", times[times.len() - 1]);
        }
        if i == 0 && std::env::var_os("STYLOS_PROFILE").is_some() {
            ctx.take_timings();
            let mut b = Batch::new(ctx);
            let out = run(&mut b);
            b.submit().unwrap();
            out.to_f32_vec(ctx).unwrap();
            let mut per: BTreeMap<String, (f64, usize)> = BTreeMap::new();
            let timings = ctx.take_timings();
            // STYLOS_PROFILE=order: every dispatch in order, not only the sums per kernel.
            if std::env::var("STYLOS_PROFILE").is_ok_and(|v| v == "order") {
                for k in &timings {
                    eprintln!("{label}: {:<60} {:>8.3} ms", k.label, k.nanos / 1e6);
                }
            }
            for k in timings {
                let e = per.entry(k.label).or_default();
                e.0 += k.nanos / 1e6;
                e.1 += 1;
            }
            let mut rows: Vec<_> = per.into_iter().collect();
            rows.sort_by(|a, b| b.1.0.total_cmp(&a.1.0));
            for (k, (ms, c)) in rows {
                eprintln!("{label}: {k:<60} {ms:>8.2} ms over {c}");
            }
        }
    }
    median(times)
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let json = args.iter().any(|a| a == "--json");
    let runs = args
        .iter()
        .find_map(|a| a.strip_prefix("--runs="))
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    // --only=transform: run only the rows whose network name and size (predict256, transform384, ms26384)
    // start with this (for profiling).
    let only = args
        .iter()
        .find_map(|a| a.strip_prefix("--only="))
        .unwrap_or("");
    let ctx = GpuContext::new(&GpuOptions {
        profile: std::env::var_os("STYLOS_PROFILE").is_some(),
        ..Default::default()
    })
    .unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let predictor = StylePredictor::embedded(&ctx).unwrap();
    let transformer = StyleTransformer::embedded(&ctx).unwrap();
    let ms26 = MultiStyle26::embedded(&ctx).unwrap();
    let v: Vec<f32> = (0..100).map(|i| 0.5 * ((i as f32) * 0.7).sin()).collect();
    let v = Tensor::from_f32(&ctx, &[1, 100], &v).unwrap();
    let mut mix = vec![0.0f32; 26];
    mix[3] = 1.0;
    let mix = Tensor::from_f32(&ctx, &[1, 26], &mix).unwrap();
    let mut rows: Vec<(&str, usize, f64)> = Vec::new();

    let x = Tensor::from_f32(&ctx, &[1, 3, 256, 256], &image(1, 256)).unwrap();
    let wanted = |net: &str| net.starts_with(only);
    if wanted("predict256") {
        rows.push((
            "predict",
            256,
            time(&ctx, runs, "predict 256", &|b| {
                predictor.record(b, &x, None).unwrap()
            }),
        ));
    }
    for side in [256, 384, 512] {
        if !wanted(&format!("transform{side}")) {
            continue;
        }
        let x = Tensor::from_f32(&ctx, &[1, 3, side, side], &image(1, side)).unwrap();
        let label = format!("transform {side}");
        rows.push((
            "transform",
            side,
            time(&ctx, runs, &label, &|b| {
                let p = transformer.record_params(b, &v).unwrap();
                transformer
                    .record(b, &x, &p, &NormMode::Image, None)
                    .unwrap()
            }),
        ));
    }
    let x = Tensor::from_f32(&ctx, &[1, 3, 384, 384], &image(1, 384)).unwrap();
    if wanted("ms26384") {
        rows.push((
            "ms26",
            384,
            time(&ctx, runs, "ms26 384", &|b| {
                let p = ms26.record_params(b, &mix).unwrap();
                ms26.record(b, &x, &p, &NormMode::Image).unwrap()
            }),
        ));
    }

    if json {
        let r: Vec<String> = rows
            .iter()
            .map(|(net, size, ms)| format!("{{\"net\":\"{net}\",\"size\":{size},\"ms\":{ms}}}"))
            .collect();
        println!(
            "{{\"adapter\":{:?},\"rows\":[{}]}}",
            ctx.describe(),
            r.join(",")
        );
        return;
    }
    println!("adapter: {}", ctx.describe());
    println!("{:>10} {:>6} {:>10}", "network", "size", "ms");
    for (net, size, ms) in rows {
        println!("{net:>10} {:>6} {ms:>10.1}", format!("{size}²"));
    }
}

//! Kernel throughput on the current adapter: `cargo bench --bench kernels [-- --json] [-- filter]`.
//! Each row: warm-up once, then the median of several timed runs (submit + wait).
use std::time::Instant;

use stylos_nn::{
    Batch, DType, GpuContext, Tensor,
    attention::{AttentionOptions, Heads, attention},
    conv2d::{Conv2dOptions, conv2d},
    linear::{GemmKernel, LinearOptions, linear},
    testing::{random_vec, rng},
};

struct Row {
    /// Stable id shared with bench/compare_torch.py.
    key: String,
    name: String,
    gflop: f64,
    median_ms: f64,
}

fn median_ms(ctx: &GpuContext, runs: usize, mut record: impl FnMut(&mut Batch)) -> f64 {
    let mut times = Vec::new();
    for i in 0..=runs {
        let mut batch = Batch::new(ctx);
        record(&mut batch);
        let t = Instant::now();
        batch.submit().expect("submit");
        ctx.wait_idle().expect("wait");
        if i > 0 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn gemm_row(ctx: &GpuContext, runs: usize, dtype: DType, kernel: GemmKernel, n: usize) -> Row {
    let mut r = rng(7);
    let x = Tensor::from_f32(ctx, &[n, n], &random_vec(&mut r, n * n, 1.0)).unwrap();
    let w = Tensor::from_f32_as(ctx, &[n, n], &random_vec(&mut r, n * n, 1.0), dtype).unwrap();
    let opts = LinearOptions {
        kernel,
        ..Default::default()
    };
    let ms = median_ms(ctx, runs, |b| {
        linear(b, &x, &w, opts).unwrap();
    });
    let gflop = 2.0 * (n as f64).powi(3) / 1e9;
    let key = if kernel == GemmKernel::Auto {
        format!("gemm_{dtype:?}").to_lowercase()
    } else {
        format!("gemm_{dtype:?}_{kernel:?}").to_lowercase()
    };
    Row {
        key,
        name: format!("gemm {n}^3 {dtype:?} weights ({kernel:?} kernel)").to_lowercase(),
        gflop,
        median_ms: ms,
    }
}

fn conv_row(ctx: &GpuContext, runs: usize) -> Row {
    let mut r = rng(8);
    let (c, hw) = (256usize, 128usize);
    let x = Tensor::from_f32(ctx, &[1, c, hw, hw], &random_vec(&mut r, c * hw * hw, 1.0)).unwrap();
    let w = Tensor::from_f32(ctx, &[c, c, 3, 3], &random_vec(&mut r, c * c * 9, 0.05)).unwrap();
    let o = Conv2dOptions::new(1, 1);
    let ms = median_ms(ctx, runs, |b| {
        conv2d(b, &x, &w, None, &o).unwrap();
    });
    let gflop = 2.0 * (c * c * 9 * hw * hw) as f64 / 1e9;
    Row {
        key: "conv3x3_256".into(),
        name: "conv2d 3x3 256->256 at 128x128".into(),
        gflop,
        median_ms: ms,
    }
}

fn attention_row(ctx: &GpuContext, runs: usize, tokens: usize) -> Row {
    let mut r = rng(9);
    let (heads, d) = (16usize, 64usize);
    let n = heads * tokens * d;
    let mut make =
        || Tensor::from_f32(ctx, &[1, heads, tokens, d], &random_vec(&mut r, n, 1.0)).unwrap();
    let (q, k, v) = (make(), make(), make());
    let opts = AttentionOptions::default();
    let ms = median_ms(ctx, runs, |b| {
        attention(b, Heads::new(&q), Heads::new(&k), Heads::new(&v), &opts).unwrap();
    });
    let gflop = 4.0 * (heads * tokens * tokens * d) as f64 / 1e9;
    Row {
        key: format!("attention_{tokens}"),
        name: format!("attention 16 heads x {tokens} tokens x 64"),
        gflop,
        median_ms: ms,
    }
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
    let filter: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let ctx = GpuContext::new(&Default::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let wanted = |name: &str| filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str()));
    let mut rows = Vec::new();
    let eight_wide =
        ctx.caps.subgroups && ctx.caps.subgroup_min_size == 8 && ctx.caps.subgroup_max_size == 8;
    if wanted("gemm") {
        for dtype in [DType::F32, DType::BF16] {
            rows.push(gemm_row(&ctx, runs, dtype, GemmKernel::Auto, 1024));
            if eight_wide {
                rows.push(gemm_row(&ctx, runs, dtype, GemmKernel::Tiled, 1024));
            }
        }
    }
    if wanted("attention") {
        rows.push(attention_row(&ctx, runs, 4116));
        rows.push(attention_row(&ctx, runs, 1029));
    }
    if wanted("conv") {
        rows.push(conv_row(&ctx, runs));
    }
    if json {
        let items: Vec<String> = rows
            .iter()
            .map(|r| {
                format!(
                    "{{\"key\":{:?},\"name\":{:?},\"gflop\":{},\"median_ms\":{}}}",
                    r.key, r.name, r.gflop, r.median_ms
                )
            })
            .collect();
        println!(
            "{{\"adapter\":{:?},\"rows\":[{}]}}",
            ctx.describe(),
            items.join(",")
        );
    } else {
        println!("adapter: {}", ctx.describe());
        println!("{:<52} {:>10} {:>10}", "kernel", "ms", "GFLOP/s");
        for r in &rows {
            println!(
                "{:<52} {:>10.2} {:>10.2}",
                r.name,
                r.median_ms,
                r.gflop / (r.median_ms / 1e3)
            );
        }
    }
}

//! Speed of the fused attention kernel on the model's shapes: 16 heads × D 64, global attention over
//! 4 views (4,116 tokens) and frame attention (1,029 tokens), B = 1.
//!
//! `cargo run --release --example attention_speed -- [tokens ...] [--rows R] [--wg W]`
//! Warm-up once (which includes building the pipeline), then the median of 5 runs, each timed from
//! recording through submit to `wait_idle`. FLOPs are 4·B·H·Lq·Lk·D.
use std::time::Instant;

use stylos_nn::{
    Batch, Tensor,
    attention::{AttentionOptions, AttentionTuning, Heads, attention},
    testing::{random_vec, rng, test_ctx},
};

/// CPU seconds used by this process so far (Linux; lavapipe's worker threads are part of it), so that
/// variants can be compared while other work shares the cores.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let ctx = test_ctx();
    println!("{}", ctx.describe());
    let (heads, d) = (16usize, 64usize);
    let mut tuning = AttentionTuning::for_adapter(&ctx, d);
    let mut shapes = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .and_then(|v| v.parse::<usize>().ok())
                .expect("a number after the flag")
        };
        match a.as_str() {
            "--rows" => tuning.rows = value(),
            "--wg" => tuning.workgroup = value(),
            _ => shapes.push(a.parse::<usize>().expect("a token count")),
        }
    }
    if shapes.is_empty() {
        shapes = vec![4116, 1029];
    }
    println!("{tuning:?}");
    let mut r = rng(7);
    for l in shapes {
        let n = heads * l * d;
        let mut make =
            || Tensor::from_f32(&ctx, &[1, heads, l, d], &random_vec(&mut r, n, 1.0)).unwrap();
        let (q, k, v) = (make(), make(), make());
        let opts = AttentionOptions {
            tuning: Some(tuning),
            ..Default::default()
        };
        let run = || {
            let t = Instant::now();
            let mut b = Batch::new(&ctx);
            let out = attention(
                &mut b,
                Heads::new(&q),
                Heads::new(&k),
                Heads::new(&v),
                &opts,
            )
            .unwrap();
            b.submit().unwrap();
            ctx.wait_idle().unwrap();
            drop(out);
            t.elapsed().as_secs_f64()
        };
        let warm = run();
        let cpu0 = cpu_seconds();
        let mut times: Vec<f64> = (0..5).map(|_| run()).collect();
        let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) / 5.0);
        times.sort_by(f64::total_cmp);
        let median = times[2];
        let flops = 4.0 * (heads * l * l * d) as f64;
        println!(
            "16 heads × {l} tokens × {d}: median {:.1} ms, {:.2} GFLOP/s (warm-up {:.1} s; runs {:?} ms)",
            median * 1e3,
            flops / median / 1e9,
            warm,
            times.iter().map(|t| (t * 1e3).round()).collect::<Vec<_>>()
        );
        if let Some(cpu) = cpu {
            // What two fully available cores would give, from the CPU time actually used.
            println!(
                "  {:.2} GFLOP/s per 2 cores of CPU time",
                flops / (cpu / 2.0) / 1e9
            );
        }
    }
}

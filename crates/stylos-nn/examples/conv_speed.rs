//! Speed of conv2d: 3×3, 256→256 channels, 128×128, N=1, stride 1, pad 1 (the blocked kernel), plus
//! a few other shapes the models use.
//!
//! `cargo run --release --example conv_speed [-- --general] [--profile] [name filters...]`. Warm-up once, then the
//! median of 5 runs, each timed from recording through submit to `wait_idle`. FLOPs are
//! 2·N·C_out·(C_in/groups)·kh·kw·H_out·W_out. `--general` also times the direct kernel on the
//! smaller shapes; `--profile` prints per-kernel GPU time of the last run.
use std::time::Instant;

use stylos_nn::{
    Activation, Batch, GpuContext, Tensor,
    conv_transpose::conv_transpose2d,
    conv2d::{Conv2dOptions, ConvPath, PadMode, conv2d_with_path},
    testing::{random_vec, rng},
};

struct Shape {
    name: &'static str,
    x: [usize; 4],
    w: [usize; 4],
    o: Conv2dOptions,
}

/// (median seconds, median GFLOP/s, best GFLOP/s).
fn time(ctx: &GpuContext, s: &Shape, path: ConvPath, profile: bool) -> (f64, f64, f64) {
    let mut r = rng(7);
    let x = Tensor::from_f32(ctx, &s.x, &random_vec(&mut r, s.x.iter().product(), 1.0)).unwrap();
    let w = Tensor::from_f32(ctx, &s.w, &random_vec(&mut r, s.w.iter().product(), 0.1)).unwrap();
    let bias = Tensor::from_f32(ctx, &[s.w[0]], &random_vec(&mut r, s.w[0], 0.1)).unwrap();
    let run = || {
        let t = Instant::now();
        let mut b = Batch::new(ctx);
        let out = conv2d_with_path(&mut b, &x, &w, Some(&bias), &s.o, path).unwrap();
        b.submit().unwrap();
        ctx.wait_idle().unwrap();
        drop(out);
        t.elapsed().as_secs_f64()
    };
    run();
    let mut times: Vec<f64> = (0..5).map(|_| run()).collect();
    if profile {
        ctx.set_profiling(true);
        run();
        for t in ctx.take_timings() {
            println!("    {:>10.3} ms  {}", t.nanos / 1e6, t.label);
        }
        ctx.set_profiling(false);
    }
    times.sort_by(f64::total_cmp);
    let median = times[2];
    let (ho, wo) = s.o.output_hw(s.x[2], s.x[3], s.w[2], s.w[3]).unwrap();
    let flops = 2.0 * (s.x[0] * s.w[0] * s.w[1] * s.w[2] * s.w[3] * ho * wo) as f64;
    (median, flops / median / 1e9, flops / times[0] / 1e9)
}

/// Median seconds and GFLOP/s of a transposed conv (kernel = stride = k) on `x` `[n, cin, h, w]`.
fn time_transpose(ctx: &GpuContext, x: [usize; 4], cout: usize, k: usize) -> (f64, f64) {
    let mut r = rng(8);
    let ws = [x[1], cout, k, k];
    let xt = Tensor::from_f32(ctx, &x, &random_vec(&mut r, x.iter().product(), 1.0)).unwrap();
    let wt = Tensor::from_f32(ctx, &ws, &random_vec(&mut r, ws.iter().product(), 0.1)).unwrap();
    let run = || {
        let t = Instant::now();
        let mut b = Batch::new(ctx);
        let out = conv_transpose2d(&mut b, &xt, &wt, None, Activation::None).unwrap();
        b.submit().unwrap();
        ctx.wait_idle().unwrap();
        drop(out);
        t.elapsed().as_secs_f64()
    };
    run();
    let mut times: Vec<f64> = (0..5).map(|_| run()).collect();
    times.sort_by(f64::total_cmp);
    let flops = 2.0 * (x.iter().product::<usize>() * cout * k * k) as f64;
    (times[2], flops / times[2] / 1e9)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let general = args.iter().any(|a| a == "--general");
    let profile = args.iter().any(|a| a == "--profile");
    let ctx = stylos_nn::testing::test_ctx();
    println!("{}", ctx.describe());
    let reflect = Conv2dOptions::new(1, 1).with_mode(PadMode::Reflect);
    let shapes = [
        Shape {
            name: "3x3 256->256 128x128 (target)",
            x: [1, 256, 128, 128],
            w: [256, 256, 3, 3],
            o: Conv2dOptions::new(1, 1),
        },
        Shape {
            name: "3x3 256->256 16x16 x4 (DPT refinenet4)",
            x: [4, 256, 16, 16],
            w: [256, 256, 3, 3],
            o: Conv2dOptions::new(1, 1),
        },
        Shape {
            name: "3x3 32->32 96x96 reflect, relu (style residual)",
            x: [1, 32, 96, 96],
            w: [32, 32, 3, 3],
            o: reflect.with_activation(Activation::Relu),
        },
        Shape {
            name: "3x3 64->64 75x75 (odd size)",
            x: [1, 64, 75, 75],
            w: [64, 64, 3, 3],
            o: Conv2dOptions::new(1, 1),
        },
        Shape {
            name: "3x3 s2 32->32 192x192 reflect (style contract)",
            x: [1, 32, 192, 192],
            w: [32, 32, 3, 3],
            o: Conv2dOptions::new(2, 1).with_mode(PadMode::Reflect),
        },
        Shape {
            name: "9x9 3->32 384x384 reflect (style contract.0)",
            x: [1, 3, 384, 384],
            w: [32, 3, 9, 9],
            o: Conv2dOptions::new(1, 4).with_mode(PadMode::Reflect),
        },
        Shape {
            name: "3x3 s2 1024->1024 32x32 (DPT resize l3)",
            x: [1, 1024, 32, 32],
            w: [1024, 1024, 3, 3],
            o: Conv2dOptions::new(2, 1),
        },
        Shape {
            name: "1x1 1024->256 32x32 (DPT project)",
            x: [1, 1024, 32, 32],
            w: [256, 1024, 1, 1],
            o: Conv2dOptions::new(1, 0),
        },
        Shape {
            name: "1x1 256->256 64x64",
            x: [1, 256, 64, 64],
            w: [256, 256, 1, 1],
            o: Conv2dOptions::new(1, 0),
        },
        Shape {
            name: "1x1 960->320 8x8 (style predictor b16 project)",
            x: [1, 960, 8, 8],
            w: [320, 960, 1, 1],
            o: Conv2dOptions::new(1, 0),
        },
        Shape {
            name: "1x1 96->576 16x16 relu6 (style predictor b11 expand)",
            x: [1, 96, 16, 16],
            w: [576, 96, 1, 1],
            o: Conv2dOptions::new(1, 0).with_activation(Activation::Relu6),
        },
        Shape {
            name: "1x1 16->96 128x128 relu6 (style predictor b1 expand)",
            x: [1, 16, 128, 128],
            w: [96, 16, 1, 1],
            o: Conv2dOptions::new(1, 0).with_activation(Activation::Relu6),
        },
        Shape {
            name: "3x3 depthwise 96 128x128",
            x: [1, 96, 128, 128],
            w: [96, 1, 3, 3],
            o: Conv2dOptions::new(1, 1).with_groups(96),
        },
    ];
    // Other arguments pick shapes by a part of their name.
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    for s in &shapes {
        if !filters.is_empty() && !filters.iter().any(|f| s.name.contains(f.as_str())) {
            continue;
        }
        let (t, g, best) = time(&ctx, s, ConvPath::Auto, profile);
        println!(
            "{:<50} {:>9.2} ms  {:>7.2} GFLOP/s (best {best:.2})",
            s.name,
            t * 1e3,
            g
        );
        if general && s.x[1] < 256 && s.x[2] < 384 && s.w[2] > 1 {
            let (t, g, best) = time(&ctx, s, ConvPath::General, false);
            println!(
                "{:<50} {:>9.2} ms  {:>7.2} GFLOP/s (best {best:.2})",
                "  (general kernel)",
                t * 1e3,
                g
            );
        }
    }
    for (name, x, cout, k) in [
        (
            "transposed k4 256->256 32x32 (DPT resize l0)",
            [1, 256, 32, 32],
            256,
            4,
        ),
        (
            "transposed k2 512->512 32x32 (DPT resize l1)",
            [1, 512, 32, 32],
            512,
            2,
        ),
    ] {
        if !filters.is_empty() && !filters.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let (t, g) = time_transpose(&ctx, x, cout, k);
        println!("{name:<50} {:>9.2} ms  {g:>7.2} GFLOP/s", t * 1e3);
    }
}

//! Rasterizer and voxel-fusion throughput on the current adapter:
//! `cargo bench --bench splat [-- --json] [-- --runs=N]`. Medians of N runs after one warm-up.
use std::time::Instant;

use rand::{Rng, SeedableRng, rngs::StdRng};
use stylos_gpu::{Batch, GpuContext, GpuOptions, Tensor};
use stylos_splat::fusion::fuse;
use stylos_splat::raster::{QuatOrder, RasterCamera, Rasterizer, Shape, Splats};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

struct RasterRow {
    n: usize,
    degree: u32,
    intersections: usize,
    w: u32,
    h: u32,
    total_ms: f64,
    project_ms: f64,
    sort_ms: f64,
    raster_ms: f64,
}

fn raster_row(ctx: &GpuContext, n: usize, w: u32, h: u32, runs: usize) -> RasterRow {
    let mut r = StdRng::seed_from_u64(n as u64);
    // A cloud in front of the camera, with scales that shrink as the count grows (as in real scenes).
    let s = 0.02 * (100_000.0 / n as f32).cbrt();
    let means: Vec<f32> = (0..n)
        .flat_map(|_| {
            [
                r.random_range(-2.0..2.0),
                r.random_range(-1.2..1.2),
                r.random_range(3.0..7.0),
            ]
        })
        .collect();
    let scales: Vec<f32> = (0..3 * n)
        .map(|_| r.random_range(0.3 * s..1.5 * s))
        .collect();
    let rots: Vec<f32> = (0..4 * n).map(|_| r.random_range(-1.0..1.0)).collect();
    let opac: Vec<f32> = (0..n).map(|_| r.random_range(0.2..1.0)).collect();
    // Degree-3 SH of 1M Gaussians (192 MB) is over the 128 MiB binding limit: degree 1 there.
    let degree: u32 = if n > 500_000 { 1 } else { 3 };
    let k = ((degree + 1) * (degree + 1)) as usize;
    let sh: Vec<f32> = (0..n * k * 3).map(|_| r.random_range(-0.4..0.4)).collect();
    let up = |shape: &[usize], v: &[f32]| Tensor::from_f32(ctx, shape, v).unwrap();
    let (tm, ts, tq, to, tsh) = (
        up(&[n, 3], &means),
        up(&[n, 3], &scales),
        up(&[n, 4], &rots),
        up(&[n], &opac),
        up(&[n, k, 3], &sh),
    );
    let splats = Splats {
        means: &tm,
        shape: Shape::ScaleRotation {
            scales: &ts,
            rotations: &tq,
            order: QuatOrder::Wxyz,
        },
        opacities: &to,
        sh: &tsh,
        sh_degree: degree,
    };
    let f = 0.8 * w as f32;
    let cam = RasterCamera {
        world_to_camera: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
        fx: f,
        fy: f,
        cx: w as f32 / 2.0,
        cy: h as f32 / 2.0,
        width: w,
        height: h,
        near: 0.01,
        far: 100.0,
    };
    let mut raster = Rasterizer::new();
    // Warm-up sizes the intersection buffers and compiles the kernels.
    raster.render(ctx, &splats, &cam, [0.0; 3]).unwrap();
    let mut b = Batch::new(ctx);
    let frame = raster.record(&mut b, &splats, &cam, [0.0; 3]).unwrap();
    b.submit().unwrap();
    let intersections = frame.sizes.to_u32_vec(ctx).unwrap()[1] as usize;
    let (mut total, mut project, mut sort, mut rast) = (vec![], vec![], vec![], vec![]);
    for _ in 0..runs {
        ctx.take_timings();
        // Recording (buffer allocation included) counts: it is part of every frame.
        let t = Instant::now();
        let mut b = Batch::new(ctx);
        raster.record(&mut b, &splats, &cam, [0.0; 3]).unwrap();
        b.submit().unwrap();
        ctx.wait_idle().unwrap();
        total.push(t.elapsed().as_secs_f64() * 1e3);
        let (mut p, mut s, mut ra) = (0.0, 0.0, 0.0);
        let timings = ctx.take_timings();
        if std::env::var_os("STYLOS_PROFILE_RASTER").is_some() {
            for k in &timings {
                eprintln!(
                    "raster {n} {w}x{h}: {:<45} {:>8.2} ms",
                    k.label,
                    k.nanos / 1e6
                );
            }
        }
        for k in timings {
            let ms = k.nanos / 1e6;
            if k.label.contains("radix") || k.label.contains("indirect") {
                s += ms;
            } else if k.label.contains("tile_ranges") || k.label.contains("rasterize") {
                ra += ms;
            } else {
                p += ms;
            }
        }
        project.push(p);
        sort.push(s);
        rast.push(ra);
    }
    RasterRow {
        n,
        degree,
        intersections,
        w,
        h,
        total_ms: median(total),
        project_ms: median(project),
        sort_ms: median(sort),
        raster_ms: median(rast),
    }
}

fn fusion_ms(ctx: &GpuContext, n: usize, runs: usize) -> (f64, usize) {
    let mut r = StdRng::seed_from_u64(11);
    // Depth-map-like points: a noisy surface sampled densely, several points per 0.002 voxel.
    let pos: Vec<f32> = (0..n)
        .flat_map(|_| {
            let (u, v) = (r.random_range(-1.0f32..1.0), r.random_range(-1.0f32..1.0));
            [
                u,
                v,
                0.3 * (3.0 * u).sin() * (2.0 * v).cos() + r.random_range(-0.001..0.001),
            ]
        })
        .collect();
    let conf: Vec<f32> = (0..n).map(|_| r.random_range(-2.0..2.0)).collect();
    let f1: Vec<f32> = (0..n * 6).map(|_| r.random_range(-1.0..1.0)).collect();
    let f2: Vec<f32> = (0..n * 5).map(|_| r.random_range(-1.0..1.0)).collect();
    let tp = Tensor::from_f32(ctx, &[n, 3], &pos).unwrap();
    let tc = Tensor::from_f32(ctx, &[n], &conf).unwrap();
    let (tf1, tf2) = (
        Tensor::from_f32(ctx, &[n, 6], &f1).unwrap(),
        Tensor::from_f32(ctx, &[n, 5], &f2).unwrap(),
    );
    let mut times = vec![];
    let mut voxels = 0;
    if std::env::var_os("STYLOS_PROFILE_FUSION").is_some() {
        ctx.take_timings();
        fuse(ctx, &tp, &tc, &[&tf1, &tf2], 0.002).unwrap();
        let mut per: std::collections::BTreeMap<String, (f64, usize)> = Default::default();
        for t in ctx.take_timings() {
            let e = per.entry(t.label).or_default();
            e.0 += t.nanos / 1e6;
            e.1 += 1;
        }
        for (k, (ms, c)) in per {
            eprintln!("fusion {n}: {k:<45} {ms:>8.1} ms over {c} dispatches");
        }
    }
    for i in 0..=runs {
        let t = Instant::now();
        let fused = fuse(ctx, &tp, &tc, &[&tf1, &tf2], 0.002).unwrap();
        if i > 0 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        voxels = fused.voxels;
    }
    (median(times), voxels)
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
    let ctx = GpuContext::new(&GpuOptions {
        profile: true,
        ..Default::default()
    })
    .unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let mut rasters = vec![];
    let only_fusion = args.iter().any(|a| a == "--fusion");
    // `--raster=N` and `--size=WxH` pick one row of the table; `--raster` alone skips fusion.
    let only_n: Option<usize> = args
        .iter()
        .find_map(|a| a.strip_prefix("--raster="))
        .and_then(|v| v.parse().ok());
    let only_size = args.iter().find_map(|a| a.strip_prefix("--size="));
    let only_raster = only_n.is_some() || args.iter().any(|a| a == "--raster");
    for &n in if only_fusion {
        &[][..]
    } else {
        &[10_000usize, 100_000, 1_000_000][..]
    } {
        if only_n.is_some_and(|m| m != n) {
            continue;
        }
        for &(w, h) in &[(512u32, 512u32), (1280, 720)] {
            if only_size.is_some_and(|s| s != format!("{w}x{h}")) {
                continue;
            }
            rasters.push(raster_row(&ctx, n, w, h, runs));
        }
    }
    let fusion_sizes: &[usize] = if only_raster {
        &[]
    } else {
        &[800_000, 4_000_000]
    };
    let fusions: Vec<(usize, f64, usize)> = fusion_sizes
        .iter()
        .map(|&n| {
            let (ms, v) = fusion_ms(&ctx, n, runs);
            (n, ms, v)
        })
        .collect();
    if json {
        let r: Vec<String> = rasters.iter().map(|r| format!("{{\"n\":{},\"sh_degree\":{},\"intersections\":{},\"w\":{},\"h\":{},\"total_ms\":{},\"project_ms\":{},\"sort_ms\":{},\"raster_ms\":{}}}", r.n, r.degree, r.intersections, r.w, r.h, r.total_ms, r.project_ms, r.sort_ms, r.raster_ms)).collect();
        let f: Vec<String> = fusions
            .iter()
            .map(|(n, ms, v)| format!("{{\"points\":{n},\"ms\":{ms},\"voxels\":{v}}}"))
            .collect();
        println!(
            "{{\"adapter\":{:?},\"raster\":[{}],\"fusion\":[{}]}}",
            ctx.describe(),
            r.join(","),
            f.join(",")
        );
        return;
    }
    println!("adapter: {}", ctx.describe());
    println!(
        "{:>10} {:>3} {:>11} {:>13} {:>10} {:>11} {:>9} {:>11} {:>14}",
        "gaussians",
        "SH",
        "size",
        "intersections",
        "ms/frame",
        "project ms",
        "sort ms",
        "raster ms",
        "Gaussians/s"
    );
    for r in &rasters {
        println!(
            "{:>10} {:>3} {:>11} {:>13} {:>10.1} {:>11.1} {:>9.1} {:>11.1} {:>14.3e}",
            r.n,
            r.degree,
            format!("{}x{}", r.w, r.h),
            r.intersections,
            r.total_ms,
            r.project_ms,
            r.sort_ms,
            r.raster_ms,
            r.n as f64 / (r.total_ms / 1e3)
        );
    }
    println!(
        "{:>10} {:>10} {:>10} {:>14}",
        "points", "voxels", "fusion ms", "points/s"
    );
    for (n, ms, v) in &fusions {
        println!(
            "{:>10} {:>10} {:>10.1} {:>14.3e}",
            n,
            v,
            ms,
            *n as f64 / (ms / 1e3)
        );
    }
}

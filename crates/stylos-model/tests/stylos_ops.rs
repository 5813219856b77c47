//! The Stylos model's small ops against the original's goldens (`stylos/ops.safetensors`): the
//! DINOv2 position-table resize, the DPT position embedding, and the DPT residual unit and fusion
//! block. (RoPE and the bilinear resize are checked in `stylos-nn`.)
use stylos_gpu::{Batch, GpuContext, GpuOptions, Tensor};
use stylos_model::stylos::dpt::{Conv, FusionBlock, residual_unit};
use stylos_model::stylos::posembed::{aa_bicubic_weights, dpt_pos_embed, resize_pos_embed};
use stylos_nn::testing::reference_path;
use stylos_nn::weights::WeightFile;

fn ops() -> Option<WeightFile> {
    let path = reference_path("stylos/ops.safetensors")?;
    Some(WeightFile::open(&path).unwrap())
}

fn max_rel(got: &[f32], want: &[f32]) -> f32 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-30);
    got.iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
        / scale
}

#[test]
fn position_table_resize_matches_the_original() {
    let Some(f) = ops() else { return };
    // The 1-D weight matrices PyTorch applies.
    for n in [3, 4, 5, 6, 32] {
        let (s, want) = f.f32(&format!("posembed.wmat_37to{n}"), None).unwrap();
        assert_eq!(s, [n, 37]);
        let got: Vec<f32> = aa_bicubic_weights(37, n)
            .iter()
            .map(|&w| w as f32)
            .collect();
        let err = max_rel(&got, &want);
        assert!(err <= 1e-6, "37→{n} weights: {err}");
    }
    let (s, table) = f.f32("posembed.input", None).unwrap();
    let c = s[2];
    for (rows, cols) in [(32, 32), (4, 6), (5, 3), (37, 37)] {
        let (_, want) = f.f32(&format!("posembed.out_{rows}x{cols}"), None).unwrap();
        let got = resize_pos_embed(&table, c, rows, cols);
        let err = max_rel(&got, &want);
        assert!(err <= 1e-6, "{rows}x{cols}: {err}");
    }
    // The upstream default (offset 0.1, scale-factor path) is different, and so not what we give.
    let (_, other) = f.f32("posembed.offset0p1_unused.out_4x6", None).unwrap();
    assert!(max_rel(&resize_pos_embed(&table, c, 4, 6), &other) > 1e-3);
}

#[test]
fn dpt_position_embedding_matches_the_original() {
    let Some(f) = ops() else { return };
    let mut cases = 0;
    for name in f.names() {
        let Some(rest) = name.strip_prefix("dpt_posemb.d") else {
            continue;
        };
        // d{D}_h{rows}_w{cols}_img{H}x{W}
        let parts: Vec<&str> = rest.split('_').collect();
        let num = |s: &str, p: &str| s.strip_prefix(p).unwrap().parse::<usize>().unwrap();
        let d: usize = parts[0].parse().unwrap();
        let (rows, cols) = (num(parts[1], "h"), num(parts[2], "w"));
        let (ih, iw) = parts[3]
            .strip_prefix("img")
            .unwrap()
            .split_once('x')
            .unwrap();
        let (ih, iw): (usize, usize) = (ih.parse().unwrap(), iw.parse().unwrap());
        let (s, want) = f.f32(&name, None).unwrap();
        assert_eq!(s, [rows, cols, d]);
        let got = dpt_pos_embed(d, rows, cols, ih, iw);
        let err = max_rel(&got, &want);
        assert!(err <= 1e-6, "{name}: {err}");
        cases += 1;
    }
    assert!(cases >= 8, "{cases} DPT position embeddings found");
}

fn upload(ctx: &GpuContext, f: &WeightFile, name: &str) -> Tensor {
    let (s, v) = f.f32(name, None).unwrap();
    Tensor::from_f32(ctx, &s, &v).unwrap()
}

fn conv(ctx: &GpuContext, f: &WeightFile, prefix: &str) -> Conv {
    Conv {
        weight: upload(ctx, f, &format!("{prefix}.weight")),
        bias: Some(upload(ctx, f, &format!("{prefix}.bias"))),
    }
}

#[test]
fn residual_unit_and_fusion_block_match_the_original() {
    let Some(f) = ops() else { return };
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let mut b = Batch::new(&ctx);
    let x = upload(&ctx, &f, "rcu.input");
    let rcu = residual_unit(
        &mut b,
        &x,
        &conv(&ctx, &f, "rcu.conv1"),
        &conv(&ctx, &f, "rcu.conv2"),
    )
    .unwrap();
    let unit = |i: usize| {
        (
            conv(&ctx, &f, &format!("fusion.resConfUnit{i}.conv1")),
            conv(&ctx, &f, &format!("fusion.resConfUnit{i}.conv2")),
        )
    };
    let block = FusionBlock {
        unit1: Some(unit(1)),
        unit2: unit(2),
        out_conv: conv(&ctx, &f, "fusion.out_conv"),
    };
    let (x0, x1) = (upload(&ctx, &f, "fusion.x0"), upload(&ctx, &f, "fusion.x1"));
    let sized = block.forward(&mut b, &x0, Some(&x1), Some((7, 9))).unwrap();
    let doubled = block.forward(&mut b, &x0, Some(&x1), None).unwrap();
    b.submit().unwrap();
    let got = ctx.read_all(&[&rcu, &sized, &doubled]).unwrap();
    for (g, name) in got
        .iter()
        .zip(["rcu.output", "fusion.out_size_7x9", "fusion.out_scale2"])
    {
        let (_, want) = f.f32(name, None).unwrap();
        let err = max_rel(g, &want);
        assert!(err <= 1e-5, "{name}: {err}");
    }
    // The textbook residual (`+ x`) is not what the original computes.
    let (_, textbook) = f
        .f32("rcu.output_if_skip_used_unrectified_x", None)
        .unwrap();
    assert!(max_rel(&got[0], &textbook) > 1e-3);
}

#[test]
fn gpu_pixels_match_the_cpu_reference() {
    use stylos_model::stylos::camera::PredictedCamera;
    use stylos_model::stylos::gaussians::{PixelBuffers, pixels};
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let mut seed = 7u32;
    let mut rnd = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 8) as f32 / (1 << 24) as f32 - 0.5
    };
    for (views, h, w) in [(2usize, 5usize, 7usize), (1, 1, 1), (3, 16, 12)] {
        let plane = h * w;
        let mut maps = |c: usize| -> Vec<f32> { (0..views * c * plane).map(|_| rnd()).collect() };
        let (d, g, c) = (maps(2), maps(9), maps(4));
        let cams: Vec<PredictedCamera> = (0..views)
            .map(|_| {
                let enc = [
                    rnd(),
                    rnd(),
                    rnd(),
                    rnd() * 0.3,
                    rnd() * 0.3,
                    rnd() * 0.3,
                    1.0,
                    0.9 + rnd(),
                    1.0 + rnd(),
                ];
                PredictedCamera::from_pose(&enc, w, h)
            })
            .collect();
        let want = pixels(&d, &g, &c, &cams, (h, w));
        let buffers = PixelBuffers::new(&ctx, views, (h, w)).unwrap();
        let mut b = Batch::new(&ctx);
        let view = |m: &[f32], ch: usize, v: usize| {
            let n = ch * plane;
            Tensor::from_f32(&ctx, &[1, ch, h, w], &m[v * n..(v + 1) * n]).unwrap()
        };
        for (v, cam) in cams.iter().enumerate() {
            let raws = [view(&d, 2, v), view(&g, 9, v), view(&c, 4, v)];
            buffers
                .record_view(&mut b, v, [&raws[0], &raws[1], &raws[2]], cam)
                .unwrap();
        }
        b.submit().unwrap();
        let got = ctx
            .read_all(&[
                &buffers.depth,
                &buffers.points,
                &buffers.conf,
                &buffers.geo_feats,
                &buffers.colour_feats,
            ])
            .unwrap();
        let what = format!("{views}×{h}×{w}");
        assert!(max_rel(&got[0], &want.depth) <= 1e-6, "depth {what}");
        let points: Vec<f32> = want.points.iter().flatten().copied().collect();
        assert!(max_rel(&got[1], &points) <= 1e-5, "points {what}");
        assert_eq!(got[2], want.conf, "conf {what}");
        let feats: Vec<f32> = got[3]
            .chunks(8)
            .zip(got[4].chunks(3))
            .flat_map(|(a, b)| a.iter().chain(b).copied())
            .collect();
        assert_eq!(feats, want.feats, "features {what}");
    }
    // A map of the wrong size is refused.
    let buffers = PixelBuffers::new(&ctx, 1, (4, 4)).unwrap();
    let bad = Tensor::zeros(&ctx, &[1, 2, 4, 5], stylos_gpu::DType::F32).unwrap();
    let mut b = Batch::new(&ctx);
    let cam = PredictedCamera::from_pose(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0], 4, 4);
    assert!(
        buffers
            .record_view(&mut b, 0, [&bad, &bad, &bad], &cam)
            .is_err()
    );
}

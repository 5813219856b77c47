//! The Stylos encoder against the original code's intermediates, for every case folder under
//! `$STYLOS_REFERENCE/stylos/` (tiny configurations with random weights under the real key names).
//! Tolerance: the reference README's, max |ours − golden| ≤ 1e-4 · max |golden| per tensor.
use std::path::PathBuf;

use stylos_gpu::{Batch, GpuContext, GpuOptions, Tensor};
use stylos_model::stylos::CheckpointInfo;
use stylos_model::stylos::blocks::Loader;
use stylos_model::stylos::camera::{CameraHead, PredictedCamera};
use stylos_model::stylos::checkpoint::PREFIX;
use stylos_model::stylos::dpt::DptHead;
use stylos_model::stylos::encoder::TokenStages;
use stylos_model::stylos::gaussians::{AdapterParams, FEATURES, adapt, pixels};
use stylos_nn::testing::reference_path;
use stylos_nn::weights::WeightFile;

fn cases() -> Vec<PathBuf> {
    let Some(dir) = reference_path("stylos") else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("outputs.safetensors").is_file())
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no case folders in {}", dir.display());
    v
}

fn compare(what: &str, got: &[f32], want: &[f32]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let err = got
        .iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    println!("{what}: max |ours − golden| {err:.2e} (max |golden| {scale:.3})");
    assert!(
        err <= 1e-4 * scale,
        "{what}: max |ours − golden| = {err:e}, allowed {:e}",
        1e-4 * scale
    );
}

#[test]
fn token_stages_match_the_original() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    for case in cases() {
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let info = CheckpointInfo::open(&case).unwrap_or_else(|e| panic!("{e}"));
        let weights = WeightFile::open(&info.table.path).unwrap();
        let stages = TokenStages::load(&ctx, &info.config, &weights).unwrap();
        let inputs = WeightFile::open(case.join("inputs.safetensors")).unwrap();
        let golden = WeightFile::open(case.join("outputs.safetensors")).unwrap();
        let (cs, content) = inputs.f32("content_images", None).unwrap();
        let (_, style) = inputs.f32("style_image", None).unwrap();
        let mut b = Batch::new(&ctx);
        let t = stages
            .forward(&mut b, &content, cs[0], (cs[2], cs[3]), &style)
            .unwrap();
        b.submit().unwrap();
        let want = |n: &str| golden.f32(n, None).unwrap().1;
        compare(
            &format!("{name} dino.pos_embed_resized"),
            &t.pos_embed,
            &want("dino.pos_embed_resized"),
        );
        let mut pairs: Vec<(String, &Tensor)> = vec![
            ("dino.content_tokens_in".into(), &t.dino_tokens_in),
            ("dino.content_patch_tokens".into(), &t.content_patches),
            ("dino.style_patch_tokens".into(), &t.style_patches),
            ("agg.tokens_in".into(), &t.tokens_in),
            ("style.kv_tokens".into(), &t.kv),
        ];
        for (l, tap) in t.taps.iter().enumerate() {
            pairs.push((format!("agg.tap{l}"), tap));
        }
        for (l, tap) in t.style_taps.iter().enumerate() {
            pairs.push((format!("style.tap{l}"), tap));
        }
        let tensors: Vec<&Tensor> = pairs.iter().map(|p| p.1).collect();
        let got = ctx.read_all(&tensors).unwrap();
        for ((n, _), g) in pairs.iter().zip(&got) {
            compare(&format!("{name} {n}"), g, &want(n));
        }
        // Positions exactly.
        for (n, tensor) in [("agg.pos", &t.pos), ("style.kv_pos", &t.kv_pos)] {
            let got: Vec<i32> = tensor
                .to_u32_vec(&ctx)
                .unwrap()
                .iter()
                .map(|&v| v as i32)
                .collect();
            assert_eq!(got, golden.i32(n).unwrap().1, "{name} {n}");
        }
        // Camera head: every iteration, then the decoded cameras.
        let loader = Loader {
            ctx: &ctx,
            file: &weights,
            prefix: PREFIX,
        };
        let head = CameraHead::load(&loader, &info.config.camera_head).unwrap();
        let mut b = Batch::new(&ctx);
        let poses = head.forward(&mut b, t.taps.last().unwrap()).unwrap();
        b.submit().unwrap();
        for (i, (raw, act)) in poses.raw.iter().zip(&poses.activated).enumerate() {
            let got = ctx.read_all(&[raw, act]).unwrap();
            compare(
                &format!("{name} camera.pose_raw_iter{i}"),
                &got[0],
                &want(&format!("camera.pose_raw_iter{i}")),
            );
            compare(
                &format!("{name} camera.pose_enc_iter{i}"),
                &got[1],
                &want(&format!("camera.pose_enc_iter{i}")),
            );
        }
        let enc = poses.activated.last().unwrap().to_f32_vec(&ctx).unwrap();
        compare(
            &format!("{name} camera.pose_enc"),
            &enc,
            &want("camera.pose_enc"),
        );
        let cams: Vec<PredictedCamera> = enc
            .chunks(9)
            .map(|e| PredictedCamera::from_pose(e, cs[3], cs[2]))
            .collect();
        let flat = |f: &dyn Fn(&PredictedCamera) -> Vec<f32>| -> Vec<f32> {
            cams.iter().flat_map(f).collect()
        };
        compare(
            &format!("{name} camera.extrinsic_w2c"),
            &flat(&|c| c.w2c.concat()),
            &want("camera.extrinsic_w2c"),
        );
        compare(
            &format!("{name} camera.intrinsic"),
            &flat(&|c| c.k.concat()),
            &want("camera.intrinsic"),
        );
        compare(
            &format!("{name} cameras.c2w"),
            &flat(&|c| c.c2w().concat()),
            &want("cameras.c2w"),
        );
        // The three DPT heads, every intermediate.
        let (h, w) = (cs[2], cs[3]);
        let grid = (h / 14, w / 14);
        let image = Tensor::from_f32(&ctx, &cs, &t.content_normalized).unwrap();
        let c = &info.config;
        let mut raws = Vec::new();
        for (golden_name, key, cfg, taps) in [
            ("depth_head", "depth_head", &c.depth_head, &t.taps),
            ("geo_head", "gaussian_param_head", &c.gaussian_head, &t.taps),
            (
                "style_head",
                "style_gaussian_param_head",
                &c.style_head,
                &t.style_taps,
            ),
        ] {
            let head = DptHead::load(&loader, key, cfg).unwrap();
            let mut b = Batch::new(&ctx);
            let tr = head.forward(&mut b, taps, grid, &image).unwrap();
            b.submit().unwrap();
            let mut pairs: Vec<(String, &Tensor)> = Vec::new();
            for (l, t) in tr.levels.iter().enumerate() {
                pairs.push((format!("{golden_name}.level{l}"), t));
            }
            for (r, t) in [4, 3, 2, 1].iter().zip(&tr.refine) {
                pairs.push((format!("{golden_name}.refinenet{r}"), t));
            }
            pairs.push((format!("{golden_name}.fused"), &tr.fused));
            if let Some(m) = &tr.input_merger {
                pairs.push((format!("{golden_name}.input_merger"), m));
            }
            pairs.push((format!("{golden_name}.conv2_in"), &tr.conv2_in));
            pairs.push((format!("{golden_name}.raw"), &tr.raw));
            let tensors: Vec<&Tensor> = pairs.iter().map(|p| p.1).collect();
            let got = ctx.read_all(&tensors).unwrap();
            for ((n, _), g) in pairs.iter().zip(&got) {
                compare(&format!("{name} {n}"), g, &want(n));
            }
            raws.push(got.last().unwrap().clone());
        }
        // Depth, world points and the per-pixel features.
        let px = pixels(&raws[0], &raws[1], &raws[2], &cams, (h, w));
        compare(
            &format!("{name} depth.depth"),
            &px.depth,
            &want("depth.depth"),
        );
        let points: Vec<f32> = px.points.iter().flatten().copied().collect();
        compare(
            &format!("{name} points.world"),
            &points,
            &want("points.world"),
        );
        compare(
            &format!("{name} pixels.feats"),
            &px.feats,
            &want("pixels.feats"),
        );
        compare(
            &format!("{name} pixels.conf"),
            &px.conf,
            &want("pixels.conf"),
        );
        // Voxel fusion on the golden inputs (keys must then match exactly), and the adapter.
        use stylos_splat::fusion::fuse;
        let gp = want("points.world");
        let n_px = gp.len() / 3;
        let tp = Tensor::from_f32(&ctx, &[n_px, 3], &gp).unwrap();
        let tc = Tensor::from_f32(&ctx, &[n_px], &want("pixels.conf")).unwrap();
        let tf = Tensor::from_f32(&ctx, &[n_px, FEATURES], &want("pixels.feats")).unwrap();
        let fused = fuse(&ctx, &tp, &tc, &[&tf], c.voxel_size).unwrap();
        let ints = |t: &Tensor| -> Vec<i32> {
            t.to_u32_vec(&ctx)
                .unwrap()
                .iter()
                .map(|&v| v as i32)
                .collect()
        };
        assert_eq!(
            ints(&fused.keys),
            golden.i32("voxel.keys").unwrap().1,
            "{name} keys"
        );
        assert_eq!(
            ints(&fused.inverse),
            golden.i32("voxel.inverse").unwrap().1,
            "{name} inverse"
        );
        assert_eq!(
            ints(&fused.counts),
            golden.i32("voxel.counts").unwrap().1,
            "{name} counts"
        );
        let got = ctx
            .read_all(&[&fused.weights, &fused.means, &fused.features[0]])
            .unwrap();
        compare(
            &format!("{name} voxel.weights"),
            &got[0],
            &want("voxel.weights"),
        );
        compare(
            &format!("{name} voxel.means"),
            &got[1],
            &want("voxel.means"),
        );
        compare(
            &format!("{name} voxel.feats"),
            &got[2],
            &want("voxel.feats"),
        );
        let means: Vec<[f32; 3]> = want("voxel.means")
            .chunks(3)
            .map(|m| [m[0], m[1], m[2]])
            .collect();
        let g = adapt(&means, &want("voxel.feats"), &AdapterParams::default());
        let flat3 = |v: &[[f32; 3]]| -> Vec<f32> { v.iter().flatten().copied().collect() };
        compare(
            &format!("{name} gaussians.means"),
            &flat3(&g.means),
            &want("gaussians.means"),
        );
        compare(
            &format!("{name} gaussians.opacities"),
            &g.opacities,
            &want("gaussians.opacities"),
        );
        compare(
            &format!("{name} gaussians.scales"),
            &flat3(&g.scales),
            &want("gaussians.scales"),
        );
        let rot: Vec<f32> = g.rotations_xyzw.iter().flatten().copied().collect();
        compare(
            &format!("{name} gaussians.rotations"),
            &rot,
            &want("gaussians.rotations"),
        );
        compare(
            &format!("{name} gaussians.harmonics"),
            &flat3(&g.harmonics),
            &want("gaussians.harmonics"),
        );
        let cov: Vec<f32> = g.covariances.iter().flatten().flatten().copied().collect();
        compare(
            &format!("{name} gaussians.covariances"),
            &cov,
            &want("gaussians.covariances"),
        );
        // End to end from our own points: the voxel count the original gets.
        let ours = Tensor::from_f32(&ctx, &[n_px, 3], &points).unwrap();
        let oc = Tensor::from_f32(&ctx, &[n_px], &px.conf).unwrap();
        let of = Tensor::from_f32(&ctx, &[n_px, FEATURES], &px.feats).unwrap();
        let own = fuse(&ctx, &ours, &oc, &[&of], c.voxel_size).unwrap();
        println!(
            "{name}: {} voxels end to end (original {})",
            own.voxels, fused.voxels
        );
        // As many taps as the original stores.
        let stored = |prefix: &str| {
            golden
                .names()
                .iter()
                .filter(|n| n.starts_with(prefix))
                .count()
        };
        assert_eq!(t.taps.len(), stored("agg.tap"), "{name}");
        assert_eq!(t.style_taps.len(), stored("style.tap"), "{name}");
    }
}

#[test]
fn style_blends_mix_the_style_tokens() {
    // kv of a blend is the blend of the kvs; the ends of a blend are the single styles, and small
    // steps move the colour head's inputs (the style taps) by small amounts.
    let Some(case) = cases().into_iter().next() else {
        return;
    };
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let info = CheckpointInfo::open(&case).unwrap();
    let weights = WeightFile::open(&info.table.path).unwrap();
    let stages = TokenStages::load(&ctx, &info.config, &weights).unwrap();
    let inputs = WeightFile::open(case.join("inputs.safetensors")).unwrap();
    let (cs, content) = inputs.f32("content_images", None).unwrap();
    let (_, a) = inputs.f32("style_image", None).unwrap();
    let plane = 3 * cs[2] * cs[3];
    let b_img = content[..plane].to_vec();
    let run = |mix: &[(&[f32], f32)]| {
        let mut b = Batch::new(&ctx);
        let t = stages
            .forward_mix(&mut b, &content, cs[0], (cs[2], cs[3]), mix)
            .unwrap();
        b.submit().unwrap();
        let got = ctx
            .read_all(&[&t.kv, t.style_taps.last().unwrap()])
            .unwrap();
        (got[0].clone(), got[1].clone())
    };
    let diff = |x: &[f32], y: &[f32]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0f32, f32::max)
    };
    let (kv_a, tap_a) = run(&[(&a, 1.0)]);
    let (kv_b, tap_b) = run(&[(&b_img, 1.0)]);
    let (kv_0, tap_0) = run(&[(&a, 1.0), (&b_img, 0.0)]);
    assert!(diff(&kv_0, &kv_a) < 1e-6 && diff(&tap_0, &tap_a) < 1e-5);
    let (kv_h, _) = run(&[(&a, 0.5), (&b_img, 0.5)]);
    let mid: Vec<f32> = kv_a
        .iter()
        .zip(&kv_b)
        .map(|(x, y)| 0.5 * x + 0.5 * y)
        .collect();
    assert!(diff(&kv_h, &mid) < 1e-5, "blended kv {}", diff(&kv_h, &mid));
    let ends = diff(&tap_a, &tap_b);
    let (_, tap_step) = run(&[(&a, 0.9), (&b_img, 0.1)]);
    let step = diff(&tap_step, &tap_a);
    assert!(ends > 1e-2 && step < 0.5 * ends, "step {step} of {ends}");
    let mut b = Batch::new(&ctx);
    assert!(
        stages
            .forward_mix(&mut b, &content, cs[0], (cs[2], cs[3]), &[(&a, 0.7)])
            .is_err()
    );
}

/// The reference case's weights with the two transformers in BF16, as the released checkpoint
/// stores them (everything else F32).
fn as_released_dtypes(file: &WeightFile) -> WeightFile {
    let mut header = serde_json::Map::new();
    let mut data = Vec::new();
    for name in file.names() {
        let (shape, v) = file.f32(&name, None).unwrap();
        let start = data.len();
        let half = name.starts_with("encoder.aggregator.")
            || name.starts_with("encoder.style_aggregator.");
        if half {
            for x in v {
                let b = x.to_bits();
                let h = ((b + 0x7fff + ((b >> 16) & 1)) >> 16) as u16;
                data.extend(h.to_le_bytes());
            }
        } else {
            for x in v {
                data.extend(x.to_le_bytes());
            }
        }
        let dtype = if half { "BF16" } else { "F32" };
        header.insert(
            name,
            serde_json::json!({"dtype": dtype, "shape": shape, "data_offsets": [start, data.len()]}),
        );
    }
    let text = serde_json::Value::Object(header).to_string();
    let mut bytes = (text.len() as u64).to_le_bytes().to_vec();
    bytes.extend(text.as_bytes());
    bytes.extend(data);
    WeightFile::from_bytes("bf16 copy", bytes).unwrap()
}

#[test]
fn bf16_transformer_weights_stay_within_the_reference_envelope() {
    // The README measured 0.5–1.2 % relative error with bf16 weights (taps about 1 %); the packed
    // BF16 path (fused qkv rows, LayerScale applied after the product) must land there too.
    let Some(case) = cases().into_iter().next() else {
        return;
    };
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let info = CheckpointInfo::open(&case).unwrap();
    let weights = as_released_dtypes(&WeightFile::open(&info.table.path).unwrap());
    let stages = TokenStages::load(&ctx, &info.config, &weights).unwrap();
    let inputs = WeightFile::open(case.join("inputs.safetensors")).unwrap();
    let golden = WeightFile::open(case.join("outputs.safetensors")).unwrap();
    let (cs, content) = inputs.f32("content_images", None).unwrap();
    let (_, style) = inputs.f32("style_image", None).unwrap();
    let mut b = Batch::new(&ctx);
    let t = stages
        .forward(&mut b, &content, cs[0], (cs[2], cs[3]), &style)
        .unwrap();
    b.submit().unwrap();
    let mut worst = 0.0f32;
    let mut tensors: Vec<(String, &Tensor)> = Vec::new();
    for (l, tap) in t.taps.iter().enumerate() {
        tensors.push((format!("agg.tap{l}"), tap));
    }
    for (l, tap) in t.style_taps.iter().enumerate() {
        tensors.push((format!("style.tap{l}"), tap));
    }
    for (name, tensor) in tensors {
        let got = tensor.to_f32_vec(&ctx).unwrap();
        let want = golden.f32(&name, None).unwrap().1;
        let scale = want.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        let err = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max)
            / scale;
        println!("bf16 {name}: {:.2} % of max |golden|", 100.0 * err);
        worst = worst.max(err);
    }
    assert!(
        worst > 1e-4,
        "bf16 weights changed nothing ({worst:e}): not the packed path?"
    );
    assert!(worst < 0.03, "bf16 weights: {:.2} % off", 100.0 * worst);
}

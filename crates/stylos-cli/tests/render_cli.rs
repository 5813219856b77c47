//! The `render` command end to end at small sizes, and its one-line errors for bad input.
use std::path::PathBuf;
use std::process::Command;

fn render() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_render"));
    c.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("stylos-cli-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&p).ok();
    p
}

#[test]
fn the_default_run_writes_every_output_and_keeps_the_style_in_3d() {
    let out = temp("default");
    let status = render()
        .args(["--views", "3", "--size", "64x64", "--frames", "4", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    for f in [
        "scene.ply",
        "sheet.png",
        "orbit.gif",
        "run.json",
        "content/cameras.json",
        "frames/0000.png",
        "frames/0000.exr",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // The PLY loads back.
    let scene = stylos::splat::ply::read_ply(out.join("scene.ply")).unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["gaussians"].as_u64().unwrap() as usize, scene.len());
    assert!(scene.len() > 500, "only {} Gaussians", scene.len());
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn metrics_report_consistency_and_the_three_style_losses() {
    let out = temp("metrics");
    let style = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/styles/swirls.png"
    );
    let status = render()
        .args([
            "--views",
            "3",
            "--size",
            "64x64",
            "--frames",
            "3",
            "--metrics",
        ])
        .args(["--style", style, "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let m = &run["metrics"];
    assert!(m["orbit_renders"]["short_rmse"].as_f64().is_some(), "{m}");
    let losses = &m["style_losses"];
    let level = |row: &str, level: &str| {
        losses[row][level]
            .as_f64()
            .unwrap_or_else(|| panic!("{row}.{level} missing: {losses}"))
    };
    for row in [
        "content",
        "fused_at_content_cameras",
        "stylized_views",
        "per_view_2d_baseline",
    ] {
        assert_eq!(losses[row]["layers"].as_array().unwrap().len(), 5);
        for l in ["image", "scene", "voxel"] {
            assert!(level(row, l).is_finite() && level(row, l) >= 0.0);
        }
    }
    // The style arrived: the fused scene is closer to the style than the content is, at every level.
    for l in ["image", "scene", "voxel"] {
        assert!(
            level("fused_at_content_cameras", l) < level("content", l),
            "{l}: {losses}"
        );
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn the_stylos_network_runs_on_photos() {
    // A tiny reference checkpoint (random weights under the real key names) on two photos.
    let Some(case) = stylos::nn::testing::reference_path("stylos/tiny-global") else {
        return;
    };
    let photos = temp("photos");
    std::fs::create_dir_all(&photos).unwrap();
    for (i, shift) in [0u32, 12].iter().enumerate() {
        let (w, h) = (96u32, 64u32);
        let data = (0..w * h)
            .flat_map(|p| {
                let (x, y) = (p % w + shift, p / w);
                [(x * 2 % 256) as u8, (y * 3 % 256) as u8, 128]
            })
            .collect();
        let img = stylos::scene::Rgb8::new(w, h, data).unwrap();
        stylos::scene::rgbd::write_rgb(&photos.join(format!("{i}.png")), &img).unwrap();
    }
    let out = temp("network");
    let output = render()
        .arg("--model")
        .arg(&case)
        .arg("--content")
        .arg(&photos)
        .args(["--frames", "2", "--size", "224x168", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let scene = stylos::splat::ply::read_ply(out.join("scene.ply")).unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["gaussians"].as_u64().unwrap() as usize, scene.len());
    assert!(scene.len() > 100, "{} Gaussians", scene.len());
    assert!(out.join("content/cameras.json").exists());
    assert_eq!(run["size"], serde_json::json!([224, 168]));
    // Bad arguments with --model: each a one-line error and a non-zero exit.
    let file = photos.join("0.png");
    let bad_runs: Vec<(Vec<std::ffi::OsString>, &str)> = vec![
        (vec!["--size".into(), "100x100".into()], "multiples of 14"),
        (
            vec!["--content".into(), file.clone().into()],
            "folder of photos",
        ),
        (
            vec!["--builtin-style".into(), "3".into()],
            "cannot be used with",
        ),
    ];
    for (extra, want) in bad_runs {
        let mut c = render();
        c.arg("--model").arg(&case);
        if !extra.iter().any(|a| a == "--content") {
            c.arg("--content").arg(&photos);
        }
        let o = c
            .args(&extra)
            .arg("--out")
            .arg(temp("network-args"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(want),
            "{extra:?}: {err}"
        );
    }
    // A folder that is not a checkpoint is a one-line error.
    let bad = render()
        .arg("--model")
        .arg(&photos)
        .arg("--content")
        .arg(&photos)
        .arg("--out")
        .arg(temp("network-bad"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("model.safetensors"), "{err}");
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_dir_all(&photos).ok();
}

#[test]
fn renders_from_content_cameras_keep_the_stylized_colours() {
    use stylos::gpu::{GpuContext, GpuOptions};
    use stylos::model::default_style::{MultiStyle26, StyleMix};
    use stylos::pipeline::{Norm, Style, stylize};
    use stylos::scene::gltf_scene::load;
    use stylos::scene::mesh_views::{MeshRenderer, MeshViewOptions};
    use stylos::scene::splat_views::{SplatViewOptions, render};
    use stylos::splat::scene::GpuGaussians;

    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/still_life.glb"
    );
    let scene = load(std::path::Path::new(path)).unwrap();
    let r = MeshRenderer::new(&ctx, &scene).unwrap();
    let views: Vec<_> = scene.cameras[..3]
        .iter()
        .map(|c| {
            r.render(
                &ctx,
                &c.to_camera(64, 64).unwrap(),
                &MeshViewOptions::default(),
            )
            .unwrap()
        })
        .collect();
    let ms = MultiStyle26::embedded(&ctx).unwrap();
    let style = Style::Builtin(&ms, StyleMix::single(7).unwrap());
    let out = stylize(&ctx, &views, &style, Norm::Voxel, None).unwrap();
    let gpu = GpuGaussians::upload(&ctx, &out.scene).unwrap();
    let cams: Vec<_> = views.iter().map(|v| v.camera.unwrap()).collect();
    let renders = render(&ctx, &gpu, &cams, &SplatViewOptions::default()).unwrap();
    let (mut diff, mut n) = (0.0f64, 0usize);
    let mut content_diff = 0.0f64;
    for ((v, s), r) in views.iter().zip(&out.views).zip(&renders) {
        for i in 0..(64 * 64) {
            if v.valid(i) && r.valid(i) {
                for c in 0..3 {
                    diff += (s.data[3 * i + c] as f64 - r.rgb.data[3 * i + c] as f64).abs();
                    content_diff +=
                        (v.rgb.data[3 * i + c] as f64 - r.rgb.data[3 * i + c] as f64).abs();
                }
                n += 3;
            }
        }
    }
    let (mad, mad_content) = (diff / n as f64 / 255.0, content_diff / n as f64 / 255.0);
    eprintln!(
        "renders vs stylized views: mean abs {mad:.3}; vs the unstylized content {mad_content:.3}"
    );
    assert!(
        mad < 0.12,
        "renders differ from the stylized views by {mad:.3} on average"
    );
    // Fusion makes the views agree: views one apart, compared by warping with depth, differ less
    // for the fused scene's renders than for each view stylized on its own.
    use stylos::model::default_style::NormMode;
    use stylos::pipeline::consistency::warp_rmse;
    let per_view = stylos::pipeline::stylize_views(&ctx, &views, &style, &NormMode::Image).unwrap();
    let (fused, _) = warp_rmse(&renders, None, 1).unwrap();
    let (baseline, _) = warp_rmse(&views, Some(&per_view), 1).unwrap();
    eprintln!("short-range warp RMSE: fused {fused:.4}, per-view 2D baseline {baseline:.4}");
    assert!(
        fused < baseline,
        "fused {fused:.4} is not steadier than the 2D baseline {baseline:.4}"
    );
    assert!(
        mad < 0.6 * mad_content,
        "renders are closer to the content ({mad_content:.3}) than to the style ({mad:.3})"
    );
}

#[test]
fn bad_arguments_are_one_line_errors() {
    let dir = temp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("scene.obj");
    std::fs::write(&junk, "x").unwrap();
    let blocked = dir.join("file-not-folder");
    std::fs::write(&blocked, "x").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--content".into(),
                dir.join("missing.glb").display().to_string(),
            ],
            "no such file",
        ),
        (
            vec!["--content".into(), junk.display().to_string()],
            "unknown content type",
        ),
        (vec!["--size".into(), "66x64".into()], "multiples of 4"),
        (vec!["--size".into(), "big".into()], "WxH"),
        (vec!["--views".into(), "0".into()], "0 is not in 1..=64"),
        (
            vec!["--out".into(), blocked.join("out").display().to_string()],
            "cannot create",
        ),
        (
            vec!["--builtin-style".into(), "26".into()],
            "26 is not in 0..26",
        ),
        (
            vec!["--style".into(), junk.display().to_string()],
            "not a readable image",
        ),
    ];
    for (args, expected) in cases {
        let out = render()
            .args(&args)
            .args(
                ["--out".to_string(), dir.join("o").display().to_string()]
                    .iter()
                    .filter(|_| !args.contains(&"--out".to_string())),
            )
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("");
        assert!(!out.status.success(), "{args:?}: succeeded");
        assert!(last.contains(expected), "{args:?}: {err}");
        assert!(!dir.join("o").exists(), "{args:?}: left an output folder");
    }
    std::fs::remove_dir_all(&dir).ok();
}

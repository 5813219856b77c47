//! Content views end to end: splat scenes rendered to views whose depth and cameras agree with each
//! other, RGB-D folders written and read back losslessly, and bad folders refused with clear errors.
use std::path::PathBuf;

use stylos_gpu::{GpuContext, GpuOptions};
use stylos_scene::placement::{ViewSpec, ring};
use stylos_scene::splat_views::{SplatViewOptions, render};
use stylos_scene::{ContentView, Rgb8, rgbd};
use stylos_splat::bounds::SceneBounds;
use stylos_splat::scene::{GaussianScene, GpuGaussians};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stylos-scene-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

/// A textured square floor of small, opaque Gaussians (y = 0, |x|, |z| ≤ 1) with a box on it.
fn floor_scene() -> GaussianScene {
    let mut means = Vec::new();
    let mut colors = Vec::new();
    let n = 60;
    for i in 0..n {
        for j in 0..n {
            let (x, z) = (
                -1.0 + 2.0 * i as f32 / (n - 1) as f32,
                -1.0 + 2.0 * j as f32 / (n - 1) as f32,
            );
            means.push([x, 0.0, z]);
            let check = ((i / 6 + j / 6) % 2) as f32;
            colors.push([0.8 * check + 0.1, 0.3, 0.9 - 0.7 * check]);
        }
    }
    for i in 0..20 {
        for j in 0..20 {
            let (a, b) = (-0.3 + 0.6 * i as f32 / 19.0, 0.6 * j as f32 / 19.0);
            means.push([a, b, 0.3]);
            colors.push([0.9, 0.8, 0.1]);
        }
    }
    let k = means.len();
    // Degree-0 SH: colour = 0.5 + C0 · dc.
    let c0 = 0.282_094_8;
    let sh = colors.iter().map(|c| c.map(|v| (v - 0.5) / c0)).collect();
    GaussianScene::new(
        means,
        vec![[0.025; 3]; k],
        vec![[1.0, 0.0, 0.0, 0.0]; k],
        vec![0.99; k],
        0,
        sh,
    )
    .unwrap()
}

#[test]
fn splat_views_have_consistent_depth_and_cameras() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let scene = floor_scene();
    let gpu = GpuGaussians::upload(&ctx, &scene).unwrap();
    let bounds = SceneBounds::of_scene(&scene).unwrap();
    let spec = ViewSpec {
        width: 96,
        height: 80,
        fov_y: 50f32.to_radians(),
        up: [0.0, 1.0, 0.0],
    };
    // Two views 45° apart, looking down at the floor.
    let cams = ring(&bounds, 8, &spec, 35f32.to_radians()).unwrap();
    let views = render(&ctx, &gpu, &cams[..2], &SplatViewOptions::default()).unwrap();
    let (a, b) = (&views[0], &views[1]);
    let valid = (0..(96 * 80)).filter(|&i| a.valid(i)).count();
    assert!(valid > 96 * 80 / 4, "only {valid} pixels see the scene");
    // Points seen by view A, projected into view B, have B's depth there (surfaces seen by both).
    let mut checked = 0;
    let mut errors = Vec::new();
    for y in (0..80).step_by(5) {
        for x in (0..96).step_by(5) {
            let Some(p) = a.unproject(x, y) else { continue };
            // The floor's points lie on y = 0 or on the box front.
            assert!(
                p[1].abs() < 0.06 || (p[2] - 0.3).abs() < 0.06,
                "{p:?} off the surfaces"
            );
            let cam_b = b.camera.as_ref().unwrap();
            let Some([u, v]) = cam_b.project(p) else {
                continue;
            };
            let (ub, vb) = (u.floor() as i64, v.floor() as i64);
            if !(2..94).contains(&ub) || !(2..78).contains(&vb) {
                continue;
            }
            let zb = cam_b.to_camera(p)[2];
            let i = (vb as u32 * 96 + ub as u32) as usize;
            if !b.valid(i) {
                continue;
            }
            let db = b.depth.as_ref().unwrap()[i];
            // Only where both see the same surface (not an occluder in front).
            if (db - zb).abs() / zb < 0.05 {
                let back = b.unproject(ub as u32, vb as u32).unwrap();
                let pa = a.camera.as_ref().unwrap().project(back).unwrap();
                errors.push(
                    ((pa[0] - x as f32 - 0.5).powi(2) + (pa[1] - y as f32 - 0.5).powi(2)).sqrt(),
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 40, "only {checked} points seen by both views");
    errors.sort_by(f32::total_cmp);
    let median = errors[errors.len() / 2];
    assert!(median < 1.0, "median reprojection error {median} px");
}

fn synthetic_view(seed: u32, w: u32, h: u32, with_depth: bool) -> ContentView {
    let data = (0..w * h * 3)
        .map(|i| ((i * 7 + seed * 13) % 256) as u8)
        .collect();
    let depth = with_depth.then(|| {
        (0..w * h)
            .map(|i| {
                if i % 11 == 0 {
                    0.0
                } else {
                    1.0 + (i as f32) * 1e-3 + 1.0 / 3.0
                }
            })
            .collect()
    });
    let k = stylos_splat::camera::Intrinsics::from_fov(w, h, 0.9);
    let camera = stylos_splat::camera::Camera::look_at(
        k,
        [seed as f32, 1.0, 3.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    )
    .unwrap();
    ContentView {
        rgb: Rgb8::new(w, h, data).unwrap(),
        depth,
        camera: Some(camera),
    }
}

#[test]
fn rgbd_folders_round_trip_losslessly() {
    let dir = temp_dir("roundtrip");
    let views = vec![
        synthetic_view(1, 33, 17, true),
        synthetic_view(2, 33, 17, false),
    ];
    rgbd::write(&dir, &views).unwrap();
    let back = rgbd::read(&dir).unwrap();
    assert_eq!(back, views);
    // An existing folder is never overwritten.
    let e = rgbd::write(&dir, &views).unwrap_err().to_string();
    assert!(e.contains("already exists"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_rgbd_folders_are_clear_errors() {
    let base = temp_dir("bad");
    let write = |name: &str, edit: &dyn Fn(&PathBuf)| -> String {
        let dir = base.join(name);
        rgbd::write(&dir, &[synthetic_view(3, 8, 6, true)]).unwrap();
        edit(&dir);
        rgbd::read(&dir).unwrap_err().to_string()
    };
    let cams = |dir: &PathBuf| dir.join("cameras.json");
    let replace = |dir: &PathBuf, from: &str, to: &str| {
        let t = std::fs::read_to_string(cams(dir)).unwrap();
        assert!(t.contains(from), "{t}");
        std::fs::write(cams(dir), t.replacen(from, to, 1)).unwrap();
    };
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "no-cameras",
            write("a", &|d| std::fs::remove_file(cams(d)).unwrap()),
            "cameras.json",
        ),
        (
            "not-json",
            write("b", &|d| std::fs::write(cams(d), "{").unwrap()),
            "not a cameras file",
        ),
        (
            "convention",
            write("c", &|d| replace(d, "\"opencv\"", "\"opengl\"")),
            "convention",
        ),
        (
            "path-name",
            write("d", &|d| replace(d, "\"0000\"", "\"../x\"")),
            "not a plain file name",
        ),
        (
            "missing-image",
            write("e", &|d| {
                std::fs::remove_file(d.join("rgb/0000.png")).unwrap()
            }),
            "no image",
        ),
        (
            "bad-image",
            write("f", &|d| {
                std::fs::write(d.join("rgb/0000.png"), "x").unwrap()
            }),
            "not a readable image",
        ),
        (
            "bad-exr",
            write("g", &|d| {
                std::fs::write(d.join("depth/0000.exr"), "x").unwrap()
            }),
            "not a readable EXR",
        ),
        (
            "size",
            write("h", &|d| replace(d, "\"width\": 8", "\"width\": 9")),
            "camera for 9×6",
        ),
        (
            "negative-focal",
            write("i", &|d| replace(d, "\"fx\": ", "\"fx\": -")),
            "must be positive",
        ),
        (
            "depth-size",
            write("j", &|d| {
                rgbd::write_depth(&d.join("depth/0000.exr"), 4, 4, &[1.0; 16]).unwrap()
            }),
            "depth is 4×4",
        ),
        (
            "negative-depth",
            write("k", &|d| {
                rgbd::write_depth(&d.join("depth/0000.exr"), 8, 6, &[-1.0; 48]).unwrap()
            }),
            "finite and not negative",
        ),
    ];
    for (what, message, expected) in cases {
        assert!(message.contains(expected), "{what}: {message}");
        assert!(
            !message.contains('\n'),
            "{what}: more than one line: {message}"
        );
    }
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn camera_files_reject_non_rigid_transforms() {
    let dir = temp_dir("cams");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cameras.json");
    std::fs::write(
        &path,
        r#"{"convention":"opencv","cameras":[{"name":"a","width":4,"height":4,"fx":2,"fy":2,"cx":2,"cy":2,
        "world_to_camera":[[2,0,0,0],[0,1,0,0],[0,0,1,0]]}]}"#,
    )
    .unwrap();
    let e = stylos_scene::cameras::read(&path).unwrap_err().to_string();
    assert!(e.contains("not a rotation"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Depth EXR files open in an independent reader (Python's `OpenEXR`, where it is installed) with
/// exactly our values.
#[test]
fn depth_exr_opens_in_openexr() {
    let has_openexr = std::process::Command::new("python3")
        .args(["-c", "import OpenEXR, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_openexr {
        eprintln!("Python's OpenEXR is not installed; skipping the independent EXR check");
        return;
    }
    let dir = temp_dir("openexr");
    std::fs::create_dir_all(&dir).unwrap();
    let mut args = Vec::new();
    for (i, (w, h)) in [(33u32, 17u32), (1, 1), (64, 3)].into_iter().enumerate() {
        let depth: Vec<f32> = (0..w * h)
            .map(|k| {
                if k % 5 == 0 {
                    0.0
                } else {
                    0.1 + k as f32 / 7.0
                }
            })
            .collect();
        let exr = dir.join(format!("{i}.exr"));
        let raw = dir.join(format!("{i}.raw"));
        rgbd::write_depth(&exr, w, h, &depth).unwrap();
        let bytes: Vec<u8> = depth.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(&raw, bytes).unwrap();
        args.extend([
            exr.display().to_string(),
            raw.display().to_string(),
            w.to_string(),
            h.to_string(),
        ]);
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/exr_check.py");
    let out = std::process::Command::new("python3")
        .arg(script)
        .args(&args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "OpenEXR disagrees: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

//! The desktop viewer as a person uses it, under Xvfb on lavapipe: a scripted session opens the
//! default scene, stylizes it, adds a second style and moves the blend slider, orbits, and takes
//! screenshots of the window and of the 3D view, which are then checked. Needs `xvfb-run` (CI
//! installs it; set `STYLOS_REQUIRE_XVFB=1` to make its absence a failure).
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn has_xvfb() -> bool {
    Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn load(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

fn mad(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let s: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (x as i32 - y as i32).unsigned_abs() as u64)
        .sum();
    s as f64 / a.as_raw().len() as f64
}

fn std_dev(img: &image::RgbImage) -> f64 {
    let v = img.as_raw();
    let mean = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
    (v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

#[test]
fn a_scripted_session_under_xvfb() {
    if !has_xvfb() {
        assert!(
            std::env::var_os("STYLOS_REQUIRE_XVFB").is_none(),
            "STYLOS_REQUIRE_XVFB is set but xvfb-run is missing (apt-get install xvfb xauth)"
        );
        eprintln!("xvfb-run not found: the desktop session is not run here");
        return;
    }
    let dir: PathBuf =
        std::env::temp_dir().join(format!("stylos-viewer-xvfb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |name: &str| dir.join(name).display().to_string();
    let script = serde_json::json!([
        {"wait": "idle"},
        {"save_view": p("style_a.png")},
        {"blend_with": 27},
        {"blend": 0.0},
        {"wait": "idle"},
        {"save_view": p("blend_0.png")},
        {"blend": 0.5},
        {"wait": "idle"},
        {"save_view": p("blend_50.png")},
        {"screenshot": p("window_blend.png")},
        {"blend": 1.0},
        {"wait": "idle"},
        {"save_view": p("blend_100.png")},
        {"orbit": [160.0, -25.0]},
        {"save_view": p("orbit.png")},
        {"screenshot": p("window.png")},
        {"report": p("report.json")},
        "quit"
    ]);
    let script_path = dir.join("session.json");
    std::fs::write(&script_path, serde_json::to_string_pretty(&script).unwrap()).unwrap();
    let mut child = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_stylos-viewer"))
        .arg("--script")
        .arg(&script_path)
        .env("WGPU_BACKEND", "vulkan")
        .spawn()
        .expect("xvfb-run starts");
    let deadline = Instant::now() + Duration::from_secs(600);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the scripted session did not finish in 10 minutes");
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(status.success(), "the viewer exited with {status}");

    // The window: panels and a non-blank 3D view.
    let window = load(&dir.join("window.png"));
    assert!(
        window.width() >= 1000 && window.height() >= 600,
        "{:?}",
        window.dimensions()
    );
    let view = load(&dir.join("orbit.png"));
    assert!(
        std_dev(&view) > 10.0,
        "the 3D view is blank (σ {:.1})",
        std_dev(&view)
    );
    // The slider: style B differs from A, the middle lies between, the ends are the styles.
    let (b0, b50, b100) = (
        load(&dir.join("blend_0.png")),
        load(&dir.join("blend_50.png")),
        load(&dir.join("blend_100.png")),
    );
    let a = load(&dir.join("style_a.png"));
    let ends = mad(&b0, &b100);
    assert!(
        mad(&a, &b0) < 0.05,
        "blend 0 is style A ({:.3})",
        mad(&a, &b0)
    );
    assert!(ends > 5.0, "moving the slider changed little ({ends:.2})");
    assert!(mad(&b0, &b50) < ends && mad(&b50, &b100) < ends);
    assert!(mad(&view, &b100) > 2.0, "orbiting did not move the view");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert!(report["gaussians"].as_u64().unwrap() > 1000, "{report}");
    std::fs::remove_dir_all(&dir).ok();
}

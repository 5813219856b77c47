//! The shipped default scene and styles: the generator reproduces the committed files byte for
//! byte, and two overlapping content views of the scene agree in 3D (depth and cameras unproject
//! to the same points, reprojecting within a pixel).
use std::path::PathBuf;

use stylos_gpu::{GpuContext, GpuOptions};
use stylos_scene::default_assets::{SCENE_NAME, STYLE_NAMES, scene_glb, style_images};
use stylos_scene::gltf_scene::load;
use stylos_scene::mesh_views::{MeshRenderer, MeshViewOptions};

fn assets() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets"))
}

#[test]
fn the_generator_reproduces_the_committed_assets() {
    let scene = scene_glb();
    let committed = std::fs::read(assets().join("scenes").join(SCENE_NAME)).unwrap();
    assert!(
        scene == committed,
        "assets/scenes/{SCENE_NAME} is stale: run `cargo run -p stylos-scene --example make_default_assets`"
    );
    assert!(
        scene.len() < 2 << 20,
        "the default scene is {} bytes",
        scene.len()
    );
    let mut means = Vec::new();
    for (name, bytes) in STYLE_NAMES.iter().zip(style_images()) {
        let committed = std::fs::read(assets().join("styles").join(name)).unwrap();
        assert!(bytes == committed, "assets/styles/{name} is stale");
        let img = image::load_from_memory(&bytes).unwrap().to_rgb8();
        assert!(img.width() >= 256 && img.height() >= 256);
        let n = (img.width() * img.height()) as f32;
        let mean = [0, 1, 2].map(|c| img.pixels().map(|p| p[c] as f32).sum::<f32>() / n);
        means.push(mean);
    }
    // Clearly different palettes.
    for i in 0..means.len() {
        for j in i + 1..means.len() {
            let d: f32 = (0..3).map(|c| (means[i][c] - means[j][c]).abs()).sum();
            assert!(
                d > 30.0,
                "styles {i} and {j} have similar mean colours: {means:?}"
            );
        }
    }
}

#[test]
fn overlapping_views_of_the_default_scene_reproject_within_a_pixel() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let scene = load(&assets().join("scenes").join(SCENE_NAME)).unwrap();
    assert_eq!(scene.cameras.len(), 8);
    let size = 96;
    let renderer = MeshRenderer::new(&ctx, &scene).unwrap();
    let views: Vec<_> = scene.cameras[..2]
        .iter()
        .map(|c| {
            let cam = c.to_camera(size, size).unwrap();
            renderer
                .render(&ctx, &cam, &MeshViewOptions::default())
                .unwrap()
        })
        .collect();
    let (a, b) = (&views[0], &views[1]);
    let (cam_a, cam_b) = (a.camera.unwrap(), b.camera.unwrap());
    let n = (size * size) as usize;
    assert!(
        (0..n).filter(|&i| a.valid(i)).count() > n * 9 / 10,
        "the room fills the view"
    );
    let mut errors = Vec::new();
    for y in (3..size - 3).step_by(3) {
        for x in (3..size - 3).step_by(3) {
            let Some(p) = a.unproject(x, y) else { continue };
            let Some([u, v]) = cam_b.project(p) else {
                continue;
            };
            let (ub, vb) = (u.floor(), v.floor());
            if !(1.0..(size - 1) as f32).contains(&ub) || !(1.0..(size - 1) as f32).contains(&vb) {
                continue;
            }
            let i = (vb as u32 * size + ub as u32) as usize;
            let zb = cam_b.to_camera(p)[2];
            // The same surface in both views (not occluded in B): depths agree.
            if !b.valid(i) || (b.depth.as_ref().unwrap()[i] - zb).abs() > 0.01 * zb {
                continue;
            }
            // B's pixel centre back into A: within a pixel of where we started (the half-pixel
            // rounding to B's pixel grid bounds the round trip).
            let q = b.unproject(ub as u32, vb as u32).unwrap();
            let [ua, va] = cam_a.project(q).unwrap();
            let (dx, dy) = (ua - (x as f32 + 0.5), va - (y as f32 + 0.5));
            errors.push((dx * dx + dy * dy).sqrt());
        }
    }
    assert!(
        errors.len() > 300,
        "only {} points seen by both views",
        errors.len()
    );
    errors.sort_by(f32::total_cmp);
    let (median, p95) = (errors[errors.len() / 2], errors[errors.len() * 95 / 100]);
    eprintln!(
        "{} points: reprojection error median {median:.3} px, 95% {p95:.3} px",
        errors.len()
    );
    assert!(p95 < 1.0, "95th percentile reprojection error {p95} px");
}

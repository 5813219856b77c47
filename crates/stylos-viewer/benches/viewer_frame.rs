//! Frame time of the viewer's 3D view: the default scene stylized as the viewer does at start-up
//! (8 views of 256², built-in style 8, voxel norm), drawn by `SceneView` (rasterize + pack +
//! texture copy) at 1280×720 from an orbit, each frame waited for. Side by side: the plain-Rust
//! reference rasterizer on one CPU thread at the same size (the baseline).
//!
//!     cargo bench -p stylos-viewer --bench viewer_frame [-- FRAMES]
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::splat::raster::{QuatOrder, RasterCamera, cpu};
use stylos_viewer::content::{self, Source, ViewSettings};
use stylos_viewer::engine::{self, Models, StyleInputs, StyleSettings};
use stylos_viewer::jobs::Progress;
use stylos_viewer::orbit::OrbitCamera;
use stylos_viewer::scene_view::SceneView;
use stylos_viewer::styles::StyleLibrary;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let frames: usize = std::env::args()
        .filter_map(|a| a.parse().ok())
        .next()
        .unwrap_or(30);
    let (w, h) = (1280u32, 720u32);
    let gpu = GpuContext::new(&GpuOptions::default()).expect("a GPU adapter");
    let models = Models::load(&gpu).unwrap();
    let c = pollster::block_on(content::load(
        &gpu,
        &Source::Default,
        ViewSettings::default(),
    ))
    .unwrap();
    let up = c.up;
    let (prepared, _) = pollster::block_on(engine::prepare(&gpu, c.views)).unwrap();
    let library = StyleLibrary::default();
    let settings = StyleSettings::default();
    let inputs = StyleInputs {
        a: library.entries[settings.a].clone(),
        b: None,
        own: None,
    };
    let out = pollster::block_on(engine::stylize(
        &gpu,
        &models,
        &prepared,
        &inputs,
        settings,
        &Progress::new(None),
    ))
    .unwrap();
    let scene = out.scene;
    let bounds = stylos::splat::bounds::SceneBounds::of_scene(&scene).unwrap();
    let mut orbit = OrbitCamera::framing(&bounds, up, 0.0, 0.4).unwrap();
    let d = orbit.pose.distance;
    let mut view = SceneView::default();
    view.depth_range = (d * 1e-3, d * 1e3);
    view.set_scene(&gpu, &scene).unwrap();
    view.resize(&gpu, w, h).unwrap();
    let first = orbit.camera(w, h).unwrap();
    pollster::block_on(view.render_complete(&gpu, &first)).unwrap();
    let mut gpu_ms = Vec::new();
    for _ in 0..frames {
        orbit.orbit(12.0, 0.0);
        let cam = orbit.camera(w, h).unwrap();
        let t = std::time::Instant::now();
        view.render(&gpu, &cam).unwrap();
        gpu.wait_idle().unwrap();
        gpu_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    // The baseline: the CPU reference, a few frames.
    let sh: Vec<f32> = scene.sh.iter().flatten().copied().collect();
    let g = cpu::Gaussians {
        means: &scene.means,
        scales: &scene.scales,
        rotations: &scene.rotations,
        order: QuatOrder::Wxyz,
        covariances: None,
        opacities: &scene.opacities,
        sh: &sh,
        sh_degree: 0,
    };
    let mut cpu_ms = Vec::new();
    for _ in 0..3 {
        orbit.orbit(12.0, 0.0);
        let cam = RasterCamera::from_camera(&orbit.camera(w, h).unwrap(), d * 1e-3, d * 1e3);
        let t = std::time::Instant::now();
        let _ = cpu::render(&g, &cam, [1.0; 3]);
        cpu_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (gm, cm) = (median(&mut gpu_ms), median(&mut cpu_ms));
    let n = scene.len();
    println!("adapter: {}", gpu.describe());
    println!("default scene, {n} Gaussians, {w}×{h}, {frames} frames orbiting");
    println!("| renderer | ms per frame (median) | frames/s | Gaussians/s |");
    println!("|---|---|---|---|");
    for (name, ms) in [
        ("3D view (WGSL rasterizer + pack + texture copy)", gm),
        ("CPU reference rasterizer, 1 thread (baseline)", cm),
    ] {
        println!(
            "| {name} | {ms:.1} | {:.1} | {:.2e} |",
            1e3 / ms,
            n as f64 / (ms / 1e3)
        );
    }
    println!("ratio: the 3D view is {:.1}× the baseline's speed", cm / gm);
}

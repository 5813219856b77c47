//! The blend slider as the viewer drives it: the default scene stylized at slider positions 0, 0.1,
//! …, 1 and drawn by the 3D view from one camera. Small slider steps must give small image changes,
//! and both ends must equal the single-style renders. Runs on the real GPU path (lavapipe in CI).
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::scene::Rgb8;
use stylos_viewer::content::{self, Source, ViewSettings};
use stylos_viewer::engine::{self, Models, StyleInputs, StyleSettings};
use stylos_viewer::jobs::Progress;
use stylos_viewer::orbit::OrbitCamera;
use stylos_viewer::scene_view::SceneView;
use stylos_viewer::styles::StyleLibrary;

/// Mean absolute difference of two renders, in 0..255 units.
fn mad(a: &Rgb8, b: &Rgb8) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let s: u64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(&x, &y)| (x as i32 - y as i32).unsigned_abs() as u64)
        .sum();
    s as f64 / a.data.len() as f64
}

struct Rig {
    gpu: GpuContext,
    models: Models,
    prepared: std::sync::Arc<stylos::pipeline::PreparedScene>,
    library: StyleLibrary,
    view: SceneView,
    camera: stylos::splat::camera::Camera,
}

impl Rig {
    fn new() -> Self {
        let gpu = GpuContext::new(&GpuOptions::default()).expect("a GPU adapter (lavapipe in CI)");
        let models = Models::load(&gpu).unwrap();
        let settings = ViewSettings {
            views: 4,
            elevation_deg: 25.0,
            size: 128,
        };
        let c = pollster::block_on(content::load(&gpu, &Source::Default, settings)).unwrap();
        let (prepared, _) = pollster::block_on(engine::prepare(&gpu, c.views)).unwrap();
        // Embeddings as the viewer caches them.
        let mut library = StyleLibrary::default();
        for e in library.entries.iter_mut().filter(|e| !e.is_builtin()) {
            e.embedding = pollster::block_on(engine::embedding_of(&gpu, &models, e)).unwrap();
        }
        let mut view = SceneView::default();
        view.resize(&gpu, 160, 120).unwrap();
        let bounds = stylos::splat::bounds::SceneBounds::of_scene(prepared.geometry()).unwrap();
        let orbit = OrbitCamera::framing(&bounds, c.up, 0.7, 0.35).unwrap();
        let d = orbit.pose.distance;
        view.depth_range = (d * 1e-3, d * 1e3);
        let camera = orbit.camera(160, 120).unwrap();
        Self {
            gpu,
            models,
            prepared,
            library,
            view,
            camera,
        }
    }

    fn render(&mut self, settings: StyleSettings) -> Rgb8 {
        let entry = |i: usize| self.library.entries[i].clone();
        let inputs = StyleInputs {
            a: entry(settings.a),
            b: settings.b.map(entry),
            own: None,
        };
        let p = Progress::new(None);
        let out = pollster::block_on(engine::stylize(
            &self.gpu,
            &self.models,
            &self.prepared,
            &inputs,
            settings,
            &p,
        ))
        .unwrap();
        self.view.set_scene(&self.gpu, &out.scene).unwrap();
        pollster::block_on(self.view.render_complete(&self.gpu, &self.camera)).unwrap()
    }
}

/// Steps of the slider from A to B: each small, together the whole way, ends exact.
fn check_slider(rig: &mut Rig, a: usize, b: usize) {
    let single = |rig: &mut Rig, i| {
        rig.render(StyleSettings {
            a: i,
            b: None,
            ..StyleSettings::default()
        })
    };
    let (ra, rb) = (single(rig, a), single(rig, b));
    let ends = mad(&ra, &rb);
    assert!(ends > 5.0, "styles {a} and {b} look alike ({ends:.2})");
    let renders: Vec<Rgb8> = (0..=10)
        .map(|k| {
            rig.render(StyleSettings {
                a,
                b: Some(b),
                blend: k as f32 / 10.0,
                ..StyleSettings::default()
            })
        })
        .collect();
    let to_a = mad(&renders[0], &ra);
    let to_b = mad(&renders[10], &rb);
    assert!(
        to_a < 0.05 && to_b < 0.05,
        "ends {to_a:.3} {to_b:.3} (of {ends:.2})"
    );
    let steps: Vec<f64> = renders.windows(2).map(|w| mad(&w[0], &w[1])).collect();
    eprintln!("styles {a}→{b}: ends apart {ends:.2}; slider steps of 0.1: {steps:.2?}");
    for (k, s) in steps.iter().enumerate() {
        assert!(*s > 0.0, "step {k} changed nothing");
        assert!(*s < 0.3 * ends, "step {k} jumps {s:.2} of {ends:.2}");
    }
    // Continuity, not a jump hidden in one place: the distance from A grows with the slider.
    let from_a: Vec<f64> = renders.iter().map(|r| mad(r, &ra)).collect();
    assert!(
        from_a[2] < from_a[5] && from_a[5] < from_a[8],
        "{from_a:.2?}"
    );
}

#[test]
fn the_blend_slider_changes_the_render_continuously() {
    let mut rig = Rig::new();
    let first_image = rig.library.first_image();
    // Two image styles blend their embeddings; a built-in with an image blends the images.
    check_slider(&mut rig, first_image, first_image + 1);
    check_slider(&mut rig, 3, first_image);
}

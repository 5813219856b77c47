//! The viewer's Stylos-network mode on the tiny reference checkpoint: a folder of photos opens as
//! content, blended image styles run one forward pass, the cameras come back predicted, and a
//! built-in style is refused with a clear message.
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::pipeline::network::StylosNetwork;
use stylos_viewer::content::{self, Source, ViewSettings};
use stylos_viewer::engine::StyleSettings;
use stylos_viewer::network;
use stylos_viewer::styles::StyleLibrary;

#[test]
fn photos_stylized_by_the_network_with_a_blend() {
    let Some(case) = stylos::nn::testing::reference_path("stylos/tiny-global") else {
        return;
    };
    let photos = std::env::temp_dir().join(format!("stylos-viewer-photos-{}", std::process::id()));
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
    let gpu = GpuContext::new(&GpuOptions::default()).expect("a GPU adapter");
    let net = StylosNetwork::open(&gpu, &case).unwrap();
    let settings = ViewSettings {
        views: 8,
        elevation_deg: 0.0,
        size: 224,
    };
    let c = pollster::block_on(content::load(
        &gpu,
        &Source::Photos(photos.clone()),
        settings,
    ))
    .unwrap();
    assert_eq!(c.views.len(), 2);
    assert_eq!((c.views[0].width(), c.views[0].height()), (224, 224));
    assert!(c.views[0].camera.is_none(), "photos are unposed");
    let lib = StyleLibrary::default();
    let first_image = lib.first_image();
    let rgb: Vec<_> = c.views.iter().map(|v| v.rgb.clone()).collect();
    let s = StyleSettings {
        a: first_image,
        b: Some(first_image + 1),
        blend: 0.5,
        strength: 0.8,
        ..StyleSettings::default()
    };
    let run = network::run(
        &gpu,
        &net,
        &rgb,
        &lib.entries[s.a],
        Some(&lib.entries[first_image + 1]),
        s,
    )
    .unwrap();
    assert!(!run.scene.is_empty());
    assert_eq!(run.cameras.len(), 2);
    assert!(run.cameras.iter().all(|c| c.is_some()), "predicted cameras");
    let e = network::run(&gpu, &net, &rgb, &lib.entries[0], None, s)
        .err()
        .unwrap();
    assert!(e.contains("image styles"), "{e}");
    std::fs::remove_dir_all(&photos).ok();
}

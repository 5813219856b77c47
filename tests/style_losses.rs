//! The paper's style losses as metrics (MobileNetV2 features): zero for the style image itself,
//! and lower for stylized views of the default scene than for its unstylized content, at every
//! level (image, scene, voxel).
use std::path::Path;

use stylos::gpu::{GpuContext, GpuOptions};
use stylos::model::default_style::{RgbImage, StylePredictor, StyleTransformer};
use stylos::pipeline::style_loss::{StyleReference, style_losses};
use stylos::pipeline::{Norm, Style, stylize};
use stylos::scene::{ContentView, Rgb8, gltf_scene, sources};

fn ctx() -> GpuContext {
    GpuContext::new(&GpuOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_style_image_has_no_style_loss() {
    let ctx = ctx();
    let predictor = StylePredictor::embedded(&ctx).unwrap();
    let style = RgbImage::open(&root().join("assets/styles/ink_hatch.png")).unwrap();
    let reference = StyleReference::new(&ctx, &predictor, &style).unwrap();
    // The style image as a view without depth: image and scene losses vanish, no voxel level.
    let view = ContentView {
        rgb: Rgb8::new(style.width as u32, style.height as u32, style.rgb.clone()).unwrap(),
        depth: None,
        camera: None,
    };
    let l = style_losses(&ctx, &predictor, &reference, &[view], None).unwrap();
    assert!(l.image < 1e-9 && l.scene < 1e-9, "{l:?}");
    assert!(l.voxel.is_none());
    assert_eq!(l.layers.len(), 5);
    assert!(style_losses(&ctx, &predictor, &reference, &[], None).is_err());
}

#[test]
fn stylized_views_are_closer_to_the_style_than_the_content() {
    let ctx = ctx();
    let scene = gltf_scene::load(&root().join("assets/scenes/still_life.glb")).unwrap();
    let views = sources::mesh_views(&ctx, &scene, 3, (64, 64)).unwrap();
    let predictor = StylePredictor::embedded(&ctx).unwrap();
    let transformer = StyleTransformer::embedded(&ctx).unwrap();
    let image = RgbImage::open(&root().join("assets/styles/swirls.png")).unwrap();
    let embedding = predictor.embed(&ctx, &image).unwrap();
    let style = Style::Embedding(&transformer, embedding);
    let out = stylize(&ctx, &views, &style, Norm::Voxel, None).unwrap();
    let reference = StyleReference::new(&ctx, &predictor, &image).unwrap();
    let content = style_losses(&ctx, &predictor, &reference, &views, None).unwrap();
    let styled = style_losses(&ctx, &predictor, &reference, &views, Some(&out.views)).unwrap();
    let (cv, sv) = (content.voxel.unwrap(), styled.voxel.unwrap());
    assert!(
        styled.image < 0.5 * content.image,
        "{styled:?} vs {content:?}"
    );
    assert!(
        styled.scene < 0.5 * content.scene,
        "{styled:?} vs {content:?}"
    );
    assert!(sv < 0.5 * cv, "voxel {sv} vs content {cv}");
    for l in &styled.layers {
        assert!(l.voxels > 0 && l.voxel_size > 0.0, "{l:?}");
    }
    // Coarser layers fuse into fewer, larger voxels.
    let sizes: Vec<f32> = styled.layers.iter().map(|l| l.voxel_size).collect();
    assert!(sizes.windows(2).all(|w| w[1] > w[0]), "{sizes:?}");
}

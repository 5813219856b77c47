//! `--metrics`: multi-view consistency of the renders and of a per-view 2D baseline, and the
//! paper's style losses with an image style.
use anyhow::Result;
use stylos::gpu::GpuContext;
use stylos::model::default_style::{RgbImage, StylePredictor};
use stylos::pipeline::Style;
use stylos::scene::ContentView;

/// Consistency: warp RMSE at 1 and 7 views apart for the orbit renders, the fused scene rendered
/// at the content cameras, the stylized views before fusion, and each view stylized on its own.
/// With an image style, the image, scene and voxel style losses of the same sets of views.
#[allow(clippy::too_many_arguments)]
pub fn metrics(
    ctx: &GpuContext,
    content: &[ContentView],
    style: &Style,
    style_image: Option<(&StylePredictor, &RgbImage)>,
    stylized: &[stylos::scene::Rgb8],
    at_content: &[ContentView],
    frames: &[ContentView],
) -> Result<serde_json::Value> {
    use stylos::model::default_style::NormMode;
    use stylos::pipeline::consistency::warp_rmse;
    let per_view = stylos::pipeline::stylize_views(ctx, content, style, &NormMode::Image)?;
    let losses = match style_image {
        Some((predictor, image)) => Some(style_loss_table(
            ctx, predictor, image, content, stylized, at_content, &per_view,
        )?),
        None => {
            eprintln!("style losses: need an image style (--style); built-in styles have none");
            None
        }
    };
    let row = |name: &str, views: &[ContentView], colours: Option<&[stylos::scene::Rgb8]>| {
        let (s, l) = (warp_rmse(views, colours, 1), warp_rmse(views, colours, 7));
        let show = |v: Option<(f64, usize)>| v.map_or("-".to_string(), |v| format!("{:.4}", v.0));
        eprintln!("{name:<42} short {:>8} long {:>8}", show(s), show(l));
        serde_json::json!({"short_rmse": s.map(|v| v.0), "long_rmse": l.map(|v| v.0),
            "short_pixels": s.map(|v| v.1), "long_pixels": l.map(|v| v.1)})
    };
    eprintln!("consistency (RGB RMSE of views warped by depth, lower is steadier):");
    Ok(serde_json::json!({
        "orbit_renders": row("orbit renders of the fused scene", frames, None),
        "fused_at_content_cameras": row("fused scene at the content cameras", at_content, None),
        "stylized_views": row("stylized views (chosen norm, no fusion)", content, Some(stylized)),
        "per_view_2d_baseline": row("each view stylized alone (2D baseline)", content, Some(&per_view)),
        "style_losses": losses,
    }))
}

/// The paper's image, scene and voxel style losses (MobileNetV2 features) of the content, the fused
/// scene at the content cameras, the stylized views and the 2D baseline.
fn style_loss_table(
    ctx: &GpuContext,
    predictor: &StylePredictor,
    image: &RgbImage,
    content: &[ContentView],
    stylized: &[stylos::scene::Rgb8],
    at_content: &[ContentView],
    per_view: &[stylos::scene::Rgb8],
) -> Result<serde_json::Value> {
    use stylos::pipeline::style_loss::{StyleReference, style_losses};
    let reference = StyleReference::new(ctx, predictor, image)?;
    eprintln!(
        "style losses (mean/std of MobileNetV2 features against the style image, lower is closer):"
    );
    let mut table = serde_json::Map::new();
    // (run.json key, label, views, colours replacing the views' own)
    type Row<'a> = (
        &'a str,
        &'a str,
        &'a [ContentView],
        Option<&'a [stylos::scene::Rgb8]>,
    );
    let rows: [Row; 4] = [
        ("content", "content views (no style)", content, None),
        (
            "fused_at_content_cameras",
            "fused scene at the content cameras",
            at_content,
            None,
        ),
        (
            "stylized_views",
            "stylized views (chosen norm, no fusion)",
            content,
            Some(stylized),
        ),
        (
            "per_view_2d_baseline",
            "each view stylized alone (2D baseline)",
            content,
            Some(per_view),
        ),
    ];
    for (key, name, views, colours) in rows {
        let l = style_losses(ctx, predictor, &reference, views, colours)?;
        let voxel = l.voxel.map_or("-".to_string(), |v| format!("{v:.3}"));
        eprintln!(
            "{name:<42} image {:>8.3} scene {:>8.3} voxel {voxel:>8}",
            l.image, l.scene
        );
        let layers: Vec<serde_json::Value> = l
            .layers
            .iter()
            .map(|x| {
                serde_json::json!({"layer": x.layer, "image": x.image, "scene": x.scene,
                    "voxel": x.voxel, "voxels": x.voxels, "voxel_size": x.voxel_size})
            })
            .collect();
        table.insert(
            key.to_string(),
            serde_json::json!({"image": l.image, "scene": l.scene, "voxel": l.voxel, "layers": layers}),
        );
    }
    Ok(serde_json::Value::Object(table))
}

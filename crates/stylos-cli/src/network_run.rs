//! `render --model DIR`: the paper's network on a folder of photos (unposed), with one style image.
use std::path::Path;

use anyhow::{Context, Result, bail};
use stylos::gpu::GpuContext;
use stylos::model::default_style::RgbImage;
use stylos::pipeline::network::StylosNetwork;
use stylos::scene::photos::{self, Fit};
use stylos::scene::splat_views::{SplatViewOptions, render as render_splats};
use stylos::scene::{Rgb8, rgbd};
use stylos::splat::camera::Camera;
use stylos::splat::scene::GpuGaussians;

use super::{Args, outputs, stages::Stages};

/// The default style of the network: the shipped swirls painting.
const DEFAULT_STYLE: &[u8] = include_bytes!("../../../assets/styles/swirls.png");
/// The network's world is VGGT's (OpenCV axes: y down).
const UP: [f32; 3] = [0.0, -1.0, 0.0];

pub fn produce(
    args: &Args,
    ctx: &GpuContext,
    model: &Path,
    (width, height): (u32, u32),
    dir: &Path,
    stages: &mut Stages,
) -> Result<serde_json::Value> {
    let content = args
        .content
        .as_ref()
        .context("--model needs --content with a folder of photos")?;
    if !content.is_dir() {
        bail!(
            "{}: --model takes a folder of photos as --content",
            content.display()
        );
    }
    // Photos and styles first: a bad file fails before the weights load.
    let (views, style, blend, style_image) = stages.run("photos", "photos", || {
        // 448² exactly as the original sizes photos; other sizes cover and crop the same way.
        let how = if (width, height) == (photos::SIDE, photos::SIDE) {
            Fit::Square
        } else {
            Fit::Crop { width, height }
        };
        let mut views = photos::read_folder(content, how)?;
        views.truncate(args.views as usize);
        let (style_rgb, style_image) = match &args.style {
            Some(p) => {
                let img = photos::load(p)?;
                (img, RgbImage::open(p)?)
            }
            None => {
                let img = RgbImage::decode(DEFAULT_STYLE)?;
                (
                    Rgb8::new(img.width as u32, img.height as u32, img.rgb.clone())?,
                    img,
                )
            }
        };
        let style = photos::fit(&style_rgb, how)?;
        let blend = args
            .blend
            .as_ref()
            .map(|p| -> Result<Rgb8> { Ok(photos::fit(&photos::load(Path::new(p))?, how)?) })
            .transpose()?;
        Ok((views, style, blend, style_image))
    })?;
    if views.is_empty() {
        bail!("{}: no photos", content.display());
    }
    // Style weights: the blend between the two styles, then the strength against the first
    // content view's own look.
    let s = args.strength;
    let mut styles: Vec<(&Rgb8, f32)> = match &blend {
        Some(other) => vec![(&style, (1.0 - args.mix) * s), (other, args.mix * s)],
        None => vec![(&style, s)],
    };
    if s < 1.0 {
        styles.push((&views[0].rgb, 1.0 - s));
    }
    let net = stages.run("loading the network", "network weights", || {
        StylosNetwork::open(ctx, model)
            .with_context(|| format!("loading the Stylos checkpoint {}", model.display()))
    })?;
    let (w, h) = (views[0].width(), views[0].height());
    let act = net.activation_bytes(views.len(), (w as usize, h as usize));
    eprintln!(
        "network: {} views of {w}x{h}; weights {:.2} GB, activations about {:.2} GB",
        views.len(),
        net.weight_bytes as f64 / 1e9,
        act as f64 / 1e9
    );
    let rgb: Vec<Rgb8> = views.iter().map(|v| v.rgb.clone()).collect();
    let out = stages.run("forward pass", "forward pass", || {
        net.run_mix(ctx, &rgb, &styles)
            .context("running the Stylos network")
    })?;
    let forward_ms = stages.last_ms();

    let (at_content, frames) = stages.run("renders", "renders", || {
        let gpu = GpuGaussians::upload(ctx, &out.scene)?;
        let cams: Vec<Camera> = out.views.iter().filter_map(|v| v.camera).collect();
        let at_content = render_splats(ctx, &gpu, &cams, &SplatViewOptions::default())?;
        let orbit_cams =
            stylos::export::orbit_cameras(&out.scene, &cams, args.frames as usize, (w, h), UP)?;
        let frames = render_splats(ctx, &gpu, &orbit_cams, &SplatViewOptions::default())?;
        Ok((at_content, frames))
    })?;

    stages.run("writing files", "files", || {
        stylos::splat::ply::write_ply(dir.join("scene.ply"), &out.scene)?;
        rgbd::write(&dir.join("content"), &out.views)?;
        outputs::write_frames(&dir.join("frames"), &frames)?;
        outputs::write_gif(&dir.join("orbit.gif"), &frames)?;
        let renders: Vec<Rgb8> = at_content.iter().map(|v| v.rgb.clone()).collect();
        outputs::write_sheet(
            &dir.join("sheet.png"),
            &out.views,
            &renders,
            &frames[..frames.len().min(out.views.len())],
            Some(&style_image),
        )
    })?;
    eprintln!(
        "{} photos of {w}x{h} → {} points → {} Gaussians; {} orbit frames",
        out.views.len(),
        out.points,
        out.scene.len(),
        frames.len()
    );
    Ok(serde_json::json!({
        "model": model.display().to_string(),
        "views": out.views.len(),
        "size": [w, h],
        "points": out.points,
        "gaussians": out.scene.len(),
        "voxel_size": net.config.voxel_size,
        "frames": frames.len(),
        "forward_ms": forward_ms,
        "forward_stages_ms": out
            .stage_ms
            .iter()
            .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
            .collect::<serde_json::Map<_, _>>(),
        "weight_bytes": net.weight_bytes,
    }))
}

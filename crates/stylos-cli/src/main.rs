//! `render`: content + style → stylized 3D Gaussians → files.
//!
//! With no arguments it stylizes the embedded default scene with a built-in style and writes to
//! `stylos-out/`. See the README for every flag and output.
mod network_run;
mod outputs;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use stylos::export::orbit_cameras;
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::model::default_style::{
    MultiStyle26, RgbImage, StyleMix, StylePredictor, StyleTransformer,
};
use stylos::pipeline::{Norm, Style, stylize};
use stylos::scene::gltf_scene::load_bytes;
use stylos::scene::splat_views::{SplatViewOptions, render as render_splats};
use stylos::scene::{ContentView, rgbd, sources};
use stylos::splat::camera::Camera;
use stylos::splat::scene::GpuGaussians;

/// The default scene, embedded so that `render` works from anywhere.
const DEFAULT_SCENE: &[u8] = include_bytes!("../../../assets/scenes/still_life.glb");
/// The built-in style used when none is given.
const DEFAULT_BUILTIN_STYLE: usize = 7;

#[derive(Parser, Debug)]
#[command(
    name = "render",
    about = "Stylize a 3D scene: content + style → stylized 3D Gaussians → files"
)]
struct Args {
    /// Content: a glTF scene (.gltf/.glb), a 3DGS .ply or an RGB-D folder. Default: the shipped scene.
    #[arg(long)]
    content: Option<PathBuf>,
    /// Content views to stylize.
    #[arg(long, default_value_t = 8)]
    views: usize,
    /// Size of the content views and renders, WxH: multiples of 4, 256x256 by default; with
    /// --model multiples of 14, 448x448 by default (the original's preprocessing).
    #[arg(long)]
    size: Option<String>,
    /// Style image (PNG or JPEG), applied by the arbitrary-style network.
    #[arg(long, conflicts_with = "builtin_style")]
    style: Option<PathBuf>,
    /// One of the 26 built-in styles (0..=25).
    #[arg(long)]
    builtin_style: Option<usize>,
    /// A second style to blend with: an image path, or a built-in style number.
    #[arg(long)]
    blend: Option<String>,
    /// Blend factor toward --blend (0 = the style, 1 = the blend style).
    #[arg(long, default_value_t = 0.5)]
    mix: f32,
    /// Style strength for image styles (1 = full style, 0 = the content's own look).
    #[arg(long, default_value_t = 1.0)]
    strength: f32,
    /// Instance-norm statistics: image (per view), scene (all views) or voxel (each 3D point once).
    #[arg(long, default_value = "voxel")]
    norm: Norm,
    /// Fusion voxel size in scene units (default: twice the median pixel footprint).
    #[arg(long)]
    voxel_size: Option<f32>,
    /// Frames of the orbit render.
    #[arg(long, default_value_t = 36)]
    frames: usize,
    /// Output folder (must not exist unless --overwrite).
    #[arg(long, default_value = "stylos-out")]
    out: PathBuf,
    /// Replace an existing output folder.
    #[arg(long)]
    overwrite: bool,
    /// Measure multi-view consistency (warp RMSE of the renders, and of a per-view 2D stylization).
    #[arg(long)]
    metrics: bool,
    /// A Stylos checkpoint folder (config.json + model.safetensors): run the paper's network on the
    /// photos of --content (unposed) with --style (default: the shipped swirls painting).
    #[arg(long, conflicts_with_all = ["builtin_style", "metrics"])]
    model: Option<PathBuf>,
}

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
        std::process::exit(1);
    }
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .context("--size must be WxH, for example 256x256")?;
    let (w, h): (u32, u32) = (
        w.trim().parse().context("--size: width is not a number")?,
        h.trim().parse().context("--size: height is not a number")?,
    );
    if w < 32 || h < 32 || !w.is_multiple_of(4) || !h.is_multiple_of(4) || w > 4096 || h > 4096 {
        bail!("--size {w}x{h}: sides must be multiples of 4 between 32 and 4096");
    }
    Ok((w, h))
}

/// A progress spinner for one stage; finished with its time.
fn stage(name: &str) -> (ProgressBar, Instant) {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("valid template"),
    );
    bar.set_message(name.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    (bar, Instant::now())
}

fn finish(bar: ProgressBar, t: Instant, timings: &mut Vec<(String, f64)>, name: &str) {
    let ms = t.elapsed().as_secs_f64() * 1e3;
    bar.finish_and_clear();
    eprintln!("{name:<22} {:>9.1} ms", ms);
    timings.push((name.to_string(), ms));
}

/// `--size` for the Stylos network: sides multiples of its 14-pixel patches.
fn parse_network_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .context("--size must be WxH, for example 448x448")?;
    let (w, h): (u32, u32) = (
        w.trim().parse().context("--size: width is not a number")?,
        h.trim().parse().context("--size: height is not a number")?,
    );
    if w < 28 || h < 28 || !w.is_multiple_of(14) || !h.is_multiple_of(14) || w > 4088 || h > 4088 {
        bail!("--size {w}x{h}: with --model, sides must be multiples of 14 between 28 and 4088");
    }
    Ok((w, h))
}

fn run(args: Args) -> Result<()> {
    let (w, h) = match (&args.size, &args.model) {
        (Some(s), None) => parse_size(s)?,
        (None, None) => (256, 256),
        (Some(s), Some(_)) => parse_network_size(s)?,
        (None, Some(_)) => (448, 448),
    };
    if args.views == 0 || args.views > 64 {
        bail!("--views {}: between 1 and 64", args.views);
    }
    if !(0.0..=1.0).contains(&args.mix) || !(0.0..=1.0).contains(&args.strength) {
        bail!("--mix and --strength must be between 0 and 1");
    }
    let out = args.out.clone();
    if out.exists() && !args.overwrite {
        bail!(
            "{} already exists (use --overwrite to replace it, or another --out)",
            out.display()
        );
    }
    let partial = out.with_extension("partial");
    if partial.exists() {
        std::fs::remove_dir_all(&partial)
            .with_context(|| format!("removing {}", partial.display()))?;
    }
    std::fs::create_dir_all(&partial)
        .with_context(|| format!("cannot create {}", partial.display()))?;
    let result = produce(&args, (w, h), &partial);
    if result.is_err() {
        std::fs::remove_dir_all(&partial).ok();
        return result;
    }
    if out.exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("replacing {}", out.display()))?;
    }
    std::fs::rename(&partial, &out)
        .with_context(|| format!("moving the results to {}", out.display()))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// The content as views, and its world's up direction (+y for glTF, −y for 3DGS and RGB-D).
fn content_views(
    ctx: &GpuContext,
    args: &Args,
    size: (u32, u32),
) -> Result<(Vec<ContentView>, [f32; 3])> {
    match &args.content {
        Some(path) => Ok(sources::content_views(ctx, path, args.views, size)?),
        None => {
            let scene = load_bytes(
                Path::new("embedded still_life.glb"),
                DEFAULT_SCENE,
                Path::new("."),
            )?;
            Ok((
                sources::mesh_views(ctx, &scene, args.views, size)?,
                sources::GLTF_UP,
            ))
        }
    }
}

/// Consistency: warp RMSE at 1 and 7 views apart for the orbit renders, the fused scene rendered
/// at the content cameras, the stylized views before fusion, and each view stylized on its own.
/// With an image style, the image, scene and voxel style losses of the same sets of views.
#[allow(clippy::too_many_arguments)]
fn metrics(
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

fn produce(args: &Args, size: (u32, u32), dir: &Path) -> Result<()> {
    let mut timings = Vec::new();
    let (bar, t) = stage("starting the GPU");
    let ctx = GpuContext::new(&GpuOptions::default())?;
    finish(bar, t, &mut timings, "GPU");
    if let Some(model) = &args.model {
        let mut run = network_run::produce(args, &ctx, model, size, dir, &mut timings)?;
        run["args"] = serde_json::json!(format!("{args:?}"));
        run["adapter"] = serde_json::json!(ctx.describe());
        run["timings_ms"] = timings
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::json!(v)))
            .collect::<serde_json::Map<_, _>>()
            .into();
        std::fs::write(dir.join("run.json"), serde_json::to_string_pretty(&run)?)?;
        return Ok(());
    }
    let (bar, t) = stage("content views");
    let (views, up) = content_views(&ctx, args, size)?;
    finish(bar, t, &mut timings, "content views");

    let (bar, t) = stage("style");
    let mut predictor_for_losses = None;
    let transformer;
    let ms26;
    let (style, style_image) = if let Some(path) = &args.style {
        let predictor: &StylePredictor =
            predictor_for_losses.insert(StylePredictor::embedded(&ctx)?);
        transformer = StyleTransformer::embedded(&ctx)?;
        let image = RgbImage::open(path)?;
        let mut e = predictor.embed(&ctx, &image)?;
        if let Some(other) = &args.blend {
            let img = RgbImage::open(Path::new(other))
                .with_context(|| "--blend with an image style takes an image path")?;
            e = e.blend(&predictor.embed(&ctx, &img)?, args.mix)?;
        }
        if args.strength < 1.0 {
            let first = &views[0].rgb;
            let own = RgbImage::from_rgb(
                first.width as usize,
                first.height as usize,
                first.data.clone(),
            )?;
            e = e.with_strength(&predictor.embed(&ctx, &own)?, args.strength)?;
        }
        (Style::Embedding(&transformer, e), Some(image))
    } else {
        ms26 = MultiStyle26::embedded(&ctx)?;
        let k = args.builtin_style.unwrap_or(DEFAULT_BUILTIN_STYLE);
        let mut mix = StyleMix::single(k)?;
        if let Some(other) = &args.blend {
            let j: usize = other
                .parse()
                .context("--blend with a built-in style takes a style number")?;
            mix = mix.blend(&StyleMix::single(j)?, args.mix)?;
        }
        (Style::Builtin(&ms26, mix), None)
    };
    finish(bar, t, &mut timings, "style networks");

    let (bar, t) = stage("stylizing and fusing");
    // All views go through the network as one batch (scene and voxel norms pool their statistics).
    let result = stylize(&ctx, &views, &style, args.norm, args.voxel_size).context(
        "stylizing the views in one batch (if it does not fit this adapter, use fewer --views or a smaller --size)",
    )?;
    finish(bar, t, &mut timings, "stylize + fusion");

    let (bar, t) = stage("renders");
    let gpu = GpuGaussians::upload(&ctx, &result.scene)?;
    let content_cams: Vec<Camera> = views.iter().filter_map(|v| v.camera).collect();
    let at_content = render_splats(&ctx, &gpu, &content_cams, &SplatViewOptions::default())?;
    let orbit_cams = orbit_cameras(&result.scene, &content_cams, args.frames, size, up)?;
    let frames = render_splats(&ctx, &gpu, &orbit_cams, &SplatViewOptions::default())?;
    finish(bar, t, &mut timings, "renders");

    let metrics = if args.metrics {
        let (bar, t) = stage("metrics");
        let reference = predictor_for_losses.as_ref().zip(style_image.as_ref());
        let m = metrics(
            &ctx,
            &views,
            &style,
            reference,
            &result.views,
            &at_content,
            &frames,
        )?;
        finish(bar, t, &mut timings, "metrics");
        Some(m)
    } else {
        None
    };

    let (bar, t) = stage("writing files");
    stylos::splat::ply::write_ply(dir.join("scene.ply"), &result.scene)?;
    rgbd::write(&dir.join("content"), &views)?;
    outputs::write_frames(&dir.join("frames"), &frames)?;
    outputs::write_gif(&dir.join("orbit.gif"), &frames)?;
    outputs::write_sheet(
        &dir.join("sheet.png"),
        &views,
        &result.views,
        &at_content,
        style_image.as_ref(),
    )?;
    finish(bar, t, &mut timings, "files");

    let run = serde_json::json!({
        "args": format!("{args:?}"),
        "adapter": ctx.describe(),
        "views": views.len(),
        "size": [size.0, size.1],
        "points": result.points,
        "gaussians": result.scene.len(),
        "voxel_size": result.voxel_size,
        "norm": format!("{:?}", args.norm),
        "frames": frames.len(),
        "metrics": metrics,
        "timings_ms": timings.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
    });
    std::fs::write(dir.join("run.json"), serde_json::to_string_pretty(&run)?)?;
    eprintln!(
        "{} views of {}x{} → {} points → {} Gaussians (voxel {:.4}); {} orbit frames",
        views.len(),
        size.0,
        size.1,
        result.points,
        result.scene.len(),
        result.voxel_size,
        frames.len()
    );
    Ok(())
}

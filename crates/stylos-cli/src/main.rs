//! `render`: content + style → stylized 3D Gaussians → files.
//!
//! With no arguments it stylizes the embedded default scene with a built-in style and writes to
//! `stylos-out/`. See the README for every flag and output.
mod args;
mod metrics;
mod network_run;
mod outputs;
mod stages;

use std::path::Path;

use anyhow::Result;
use clap::Parser;
use stylos::export::orbit_cameras;
use stylos::fs::{OutputFolder, interrupt, marker};
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::model::default_style::{
    MultiStyle26, RgbImage, StyleEmbedding, StyleMix, StylePredictor, StyleTransformer,
};
use stylos::pipeline::{Style, stylize};
use stylos::scene::gltf_scene::load_bytes;
use stylos::scene::splat_views::{SplatViewOptions, render as render_splats};
use stylos::scene::{ContentView, rgbd, sources};
use stylos::splat::camera::Camera;
use stylos::splat::scene::GpuGaussians;

use args::{Args, Blend};
use stages::Stages;

/// The default scene, embedded so that `render` works from anywhere.
const DEFAULT_SCENE: &[u8] = include_bytes!("../../../assets/scenes/still_life.glb");

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    // Ctrl-C removes the unfinished output folder and exits with 130.
    interrupt::install();
    let args = match Args::try_parse().and_then(|a| a.validate().map(|()| a)) {
        Ok(a) => a,
        Err(e) => args::exit_with(e),
    };
    if let Err(e) = run(args) {
        eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
        std::process::exit(1);
    }
}

/// The image styles, decoded before the GPU starts so that a bad file fails at once.
struct StyleImages {
    style: Option<RgbImage>,
    blend: Option<RgbImage>,
}

impl StyleImages {
    fn read(args: &Args) -> Result<Self> {
        if args.model.is_some() {
            // The network run reads its own (it sizes them as the original does).
            return Ok(Self {
                style: None,
                blend: None,
            });
        }
        let style = args.style.as_deref().map(RgbImage::open).transpose()?;
        let blend = match args.blend() {
            Some(Blend::Image(p)) => Some(RgbImage::open(&p)?),
            _ => None,
        };
        Ok(Self { style, blend })
    }
}

/// The style networks a run loads, with what they make of the chosen style.
enum StyleNetworks {
    Image(Box<(StylePredictor, StyleTransformer, StyleEmbedding)>),
    Builtin(MultiStyle26, StyleMix),
}

fn run(args: Args) -> Result<()> {
    let images = StyleImages::read(&args)?;
    // Refuses an --out that could hold the user's files before any work; everything is written
    // into a temporary sibling that replaces --out only once complete.
    let out = OutputFolder::begin(&args.out, args.overwrite)?;
    produce(&args, images, out.path())?;
    out.commit()?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

/// `run.json`: the marker of a Stylos-rs output, the arguments (as structured JSON and as the
/// command line, to replay the run), the adapter and `fields`.
fn run_json(
    args: &Args,
    ctx: &GpuContext,
    stages: &Stages,
    fields: serde_json::Value,
) -> Result<String> {
    let mut run = marker::fields("render");
    run.insert("args".into(), serde_json::to_value(args)?);
    run.insert(
        "command_line".into(),
        std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect(),
    );
    run.insert("adapter".into(), ctx.describe().into());
    if let serde_json::Value::Object(f) = fields {
        run.extend(f);
    }
    run.insert("timings_ms".into(), stages.to_json());
    Ok(serde_json::to_string_pretty(&run)?)
}

/// The content as views, and its world's up direction (+y for glTF, −y for 3DGS and RGB-D).
fn content_views(
    ctx: &GpuContext,
    args: &Args,
    size: (u32, u32),
) -> Result<(Vec<ContentView>, [f32; 3])> {
    match &args.content {
        Some(path) => Ok(sources::content_views(
            ctx,
            path,
            args.views as usize,
            size,
        )?),
        None => {
            let scene = load_bytes(
                Path::new("embedded still_life.glb"),
                DEFAULT_SCENE,
                Path::new("."),
            )?;
            Ok((
                sources::mesh_views(ctx, &scene, args.views as usize, size)?,
                sources::GLTF_UP,
            ))
        }
    }
}

fn produce(args: &Args, images: StyleImages, dir: &Path) -> Result<()> {
    let size = args.frame_size();
    let mut stages = Stages::default();
    let ctx = stages.run("starting the GPU", "GPU", || {
        Ok(GpuContext::new(&GpuOptions::default())?)
    })?;
    if let Some(model) = &args.model {
        let run = network_run::produce(args, &ctx, model, size, dir, &mut stages)?;
        let text = run_json(args, &ctx, &stages, run)?;
        stylos::fs::write_atomic(&dir.join(marker::FILE), text.as_bytes())?;
        return Ok(());
    }
    let (views, up) = stages.run("content views", "content views", || {
        content_views(&ctx, args, size)
    })?;

    let networks = stages.run("style", "style networks", || {
        Ok(if let Some(image) = &images.style {
            let predictor = StylePredictor::embedded(&ctx)?;
            let transformer = StyleTransformer::embedded(&ctx)?;
            let mut e = predictor.embed(&ctx, image)?;
            if let Some(other) = &images.blend {
                e = e.blend(&predictor.embed(&ctx, other)?, args.mix)?;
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
            StyleNetworks::Image(Box::new((predictor, transformer, e)))
        } else {
            let mut mix = StyleMix::single(args.builtin() as usize)?;
            if let Some(Blend::Builtin(j)) = args.blend() {
                mix = mix.blend(&StyleMix::single(j as usize)?, args.mix)?;
            }
            StyleNetworks::Builtin(MultiStyle26::embedded(&ctx)?, mix)
        })
    })?;
    let (style, predictor_for_losses) = match &networks {
        StyleNetworks::Image(n) => (Style::Embedding(&n.1, n.2.clone()), Some(&n.0)),
        StyleNetworks::Builtin(m, mix) => (Style::Builtin(m, mix.clone()), None),
    };
    let style_image = images.style.as_ref();

    // All views go through the network as one batch (scene and voxel norms pool their statistics).
    let result = stages.run("stylizing and fusing", "stylize + fusion", || {
        Ok(stylize(
            &ctx,
            &views,
            &style,
            args.norm.into(),
            args.voxel_size,
        )?)
    })?;

    let (at_content, frames) = stages.run("renders", "renders", || {
        let gpu = GpuGaussians::upload(&ctx, &result.scene)?;
        let content_cams: Vec<Camera> = views.iter().filter_map(|v| v.camera).collect();
        let at_content = render_splats(&ctx, &gpu, &content_cams, &SplatViewOptions::default())?;
        let orbit_cams =
            orbit_cameras(&result.scene, &content_cams, args.frames as usize, size, up)?;
        let frames = render_splats(&ctx, &gpu, &orbit_cams, &SplatViewOptions::default())?;
        Ok((at_content, frames))
    })?;

    let metrics = if args.metrics {
        let reference = predictor_for_losses.zip(style_image);
        Some(stages.run("metrics", "metrics", || {
            metrics::metrics(
                &ctx,
                &views,
                &style,
                reference,
                &result.views,
                &at_content,
                &frames,
            )
        })?)
    } else {
        None
    };

    stages.run("writing files", "files", || {
        stylos::splat::ply::write_ply(dir.join("scene.ply"), &result.scene)?;
        rgbd::write(&dir.join("content"), &views)?;
        outputs::write_frames(&dir.join("frames"), &frames)?;
        outputs::write_gif(&dir.join("orbit.gif"), &frames)?;
        outputs::write_sheet(
            &dir.join("sheet.png"),
            &views,
            &result.views,
            &at_content,
            style_image,
        )
    })?;

    let fields = serde_json::json!({
        "views": views.len(),
        "size": [size.0, size.1],
        "points": result.points,
        "gaussians": result.scene.len(),
        "voxel_size": result.voxel_size,
        "frames": frames.len(),
        "metrics": metrics,
    });
    let text = run_json(args, &ctx, &stages, fields)?;
    stylos::fs::write_atomic(&dir.join(marker::FILE), text.as_bytes())?;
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

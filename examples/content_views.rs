//! Writes the content views the stylizer would see as an RGB-D folder (PNG images, EXR depth,
//! cameras.json): `cargo run --release --example content_views -- <source> <out folder> [views=6]
//! [size=256]`. The source is a 3DGS `.ply` (rendered on a ring around it), an RGB-D folder (copied
//! through the reader) or a folder of photos (sized for the Stylos network; no depth or cameras, so
//! written as PNGs only).
use std::path::Path;

use anyhow::{Context, Result, bail};
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::scene::gltf_scene;
use stylos::scene::mesh_views::{MeshRenderer, MeshViewOptions};
use stylos::scene::placement::{ViewSpec, ring};
use stylos::scene::splat_views::{SplatViewOptions, render};
use stylos::scene::{photos, rgbd};
use stylos::splat::bounds::SceneBounds;
use stylos::splat::camera::OPENCV_UP;
use stylos::splat::ply::read_ply;
use stylos::splat::scene::GpuGaussians;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [source, output, rest @ ..] = args.as_slice() else {
        bail!(
            "usage: content_views <scene.ply | RGB-D folder | photo folder> <out folder> [views=6] [size=256]"
        );
    };
    let number = |i: usize, default: u32, what: &str| -> Result<u32> {
        rest.get(i)
            .map(|v| {
                v.parse()
                    .with_context(|| format!("{what} must be a number"))
            })
            .transpose()
            .map(|v| v.unwrap_or(default))
    };
    let (n, size) = (number(0, 6, "views")?, number(1, 256, "size")?);
    let (source, output) = (Path::new(source), Path::new(output));
    let views = if source.is_dir() && source.join("cameras.json").exists() {
        rgbd::read(source)?
    } else if source.is_dir() {
        let views = photos::read_folder(source, photos::Fit::Square)?;
        std::fs::create_dir_all(output)
            .with_context(|| format!("creating {}", output.display()))?;
        for (i, v) in views.iter().enumerate() {
            rgbd::write_rgb(&output.join(format!("{i:04}.png")), &v.rgb)?;
        }
        println!("wrote {} photos to {}", views.len(), output.display());
        return Ok(());
    } else if source
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
    {
        let scene = gltf_scene::load(source)?;
        let ctx = GpuContext::new(&GpuOptions::default())?;
        let cameras = if scene.cameras.is_empty() {
            let pts: Vec<[f32; 3]> = scene.positions().collect();
            let bounds =
                SceneBounds::of_points(&pts, 0.0).context("the scene has no finite points")?;
            let spec = ViewSpec {
                width: size,
                height: size,
                fov_y: 50f32.to_radians(),
                // glTF's up is +y.
                up: [0.0, 1.0, 0.0],
            };
            ring(&bounds, n as usize, &spec, 20f32.to_radians())?
        } else {
            scene
                .cameras
                .iter()
                .take(n as usize)
                .map(|c| c.to_camera(size, size))
                .collect::<Result<Vec<_>, _>>()?
        };
        let renderer = MeshRenderer::new(&ctx, &scene)?;
        cameras
            .iter()
            .map(|c| renderer.render(&ctx, c, &MeshViewOptions::default()))
            .collect::<Result<Vec<_>, _>>()?
    } else {
        let scene = read_ply(source)?;
        let ctx = GpuContext::new(&GpuOptions::default())?;
        let bounds = SceneBounds::of_scene(&scene).context("the scene has no finite points")?;
        let spec = ViewSpec {
            width: size,
            height: size,
            fov_y: 50f32.to_radians(),
            // 3DGS scenes (COLMAP, INRIA) use OpenCV's world: up is −y.
            up: OPENCV_UP,
        };
        let cameras = ring(&bounds, n as usize, &spec, 20f32.to_radians())?;
        let gpu = GpuGaussians::upload(&ctx, &scene)?;
        render(&ctx, &gpu, &cameras, &SplatViewOptions::default())?
    };
    rgbd::write(output, &views)?;
    println!(
        "wrote {} content views to {}",
        views.len(),
        output.display()
    );
    Ok(())
}

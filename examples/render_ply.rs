//! Renders a standard 3DGS `.ply` from an orbit camera to a PNG strip (one frame per view):
//! `cargo run --release --example render_ply -- scene.ply out.png [views] [size]`.
use anyhow::{Context, Result, bail};
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::splat::{
    bounds::SceneBounds,
    camera::{Intrinsics, orbit},
    ply::read_ply,
    raster::{RasterCamera, Rasterizer},
    scene::GpuGaussians,
};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output, rest @ ..] = args.as_slice() else {
        bail!("usage: render_ply <scene.ply> <out.png> [views=4] [size=256]");
    };
    let views: usize = rest
        .first()
        .map(|v| v.parse())
        .transpose()
        .context("views must be a number")?
        .unwrap_or(4);
    let size: u32 = rest
        .get(1)
        .map(|v| v.parse())
        .transpose()
        .context("size must be a number")?
        .unwrap_or(256);
    let scene = read_ply(input)?;
    let ctx = GpuContext::new(&GpuOptions::default())?;
    println!(
        "{} Gaussians (SH degree {}) on {}",
        scene.len(),
        scene.sh_degree,
        ctx.describe()
    );
    let bounds = SceneBounds::of_scene(&scene).context("the scene has no finite points")?;
    let intrinsics = Intrinsics::from_fov(size, size, 50f32.to_radians());
    let cameras = orbit(
        bounds.center,
        0.9 * bounds.orbit_distance(&intrinsics),
        0.35,
        views,
        intrinsics,
    )?;
    let gpu = GpuGaussians::upload(&ctx, &scene)?;
    let mut raster = Rasterizer::new();
    let (w, h) = (size as usize, size as usize);
    let mut strip = vec![0u8; w * views * h * 3];
    for (v, cam) in cameras.iter().enumerate() {
        let t = std::time::Instant::now();
        let image = raster.render(
            &ctx,
            &gpu.splats(),
            &RasterCamera::from_camera(cam, 0.01, 1e4),
            [1.0; 3],
        )?;
        println!("view {v}: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let value = image.rgba[(y * w + x) * 4 + c].clamp(0.0, 1.0);
                    strip[(y * w * views + v * w + x) * 3 + c] = (value * 255.0 + 0.5) as u8;
                }
            }
        }
    }
    // Written beside the target, then renamed: no half-written PNG, none left on Ctrl-C.
    stylos::fs::interrupt::install();
    stylos::fs::write_atomic_with(std::path::Path::new(output), |file| {
        let mut encoder = png::Encoder::new(file, (w * views) as u32, h as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .write_header()
            .and_then(|mut h| h.write_image_data(&strip))
            .map_err(std::io::Error::other)
    })?;
    println!("wrote {output}");
    Ok(())
}

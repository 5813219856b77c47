//! Writes the content views the stylizer would see as an RGB-D folder (PNG images, EXR depth,
//! cameras.json): `cargo run --release --example content_views -- <source> <out folder> [views=6]
//! [size=256]`. The source is what `render --content` takes (a glTF scene: its own cameras when it
//! has enough, else a ring around it; a 3DGS `.ply`: a ring around it; an RGB-D folder: copied
//! through the reader), or a folder of photos (sized for the Stylos network; no depth or cameras, so
//! written as PNGs only).
use std::path::Path;

use anyhow::{Context, Result, bail};
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::scene::{ContentView, Rgb8, photos, rgbd, sources};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [source, output, rest @ ..] = args.as_slice() else {
        bail!(
            "usage: content_views <scene.gltf | scene.glb | scene.ply | RGB-D folder | photo folder> <out folder> [views=6] [size=256]"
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
    stylos::fs::interrupt::install();
    if source.is_dir() && !source.join("cameras.json").exists() {
        let views = photos::read_folder(source, photos::Fit::Square)?;
        // A new folder, built aside and renamed into place (never one of the user's).
        let folder = stylos::fs::OutputFolder::begin(output, false)?;
        for (i, v) in views.iter().enumerate() {
            rgbd::write_rgb(&folder.path().join(format!("{i:04}.png")), &v.rgb)?;
        }
        folder.commit()?;
        println!("wrote {} photos to {}", views.len(), output.display());
        return Ok(());
    }
    let ctx = GpuContext::new(&GpuOptions::default())?;
    let (views, _) = sources::content_views(&ctx, source, n as usize, (size, size))?;
    rgbd::write(output, &views)?;
    let preview = output.join("preview.png");
    rgbd::write_rgb(&preview, &preview_sheet(&views)?)?;
    println!(
        "wrote {} content views to {} (and {}: RGB above, depth below)",
        views.len(),
        output.display(),
        preview.display()
    );
    Ok(())
}

/// The views side by side, their depth maps below (near light, far dark; no surface white).
fn preview_sheet(views: &[ContentView]) -> Result<Rgb8> {
    let (w, h) = (views[0].width(), views[0].height());
    let depths: Vec<f32> = views
        .iter()
        .flat_map(|v| v.depth.iter().flatten().copied())
        .filter(|&d| d > 0.0)
        .collect();
    let lo = depths.iter().copied().fold(f32::MAX, f32::min);
    let hi = depths
        .iter()
        .copied()
        .fold(f32::MIN, f32::max)
        .max(lo + 1e-6);
    let mut shaded = Vec::new();
    for v in views {
        if (v.width(), v.height()) != (w, h) {
            bail!("views of different sizes");
        }
        let grey = (0..(w * h) as usize).flat_map(|i| {
            let g = match v.depth.as_ref().map(|d| d[i]).filter(|&d| d > 0.0) {
                Some(d) => (255.0 * (1.0 - 0.85 * (d - lo) / (hi - lo))) as u8,
                None => 255,
            };
            [g, g, g]
        });
        shaded.push(Rgb8::new(w, h, grey.collect())?);
    }
    let rows = vec![
        views.iter().map(|v| Some(&v.rgb)).collect(),
        shaded.iter().map(Some).collect(),
    ];
    Ok(Rgb8::sheet(&rows, (w, h), 4)?)
}

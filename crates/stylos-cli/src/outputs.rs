//! The files `render` writes: orbit frames (PNG, with EXR depth), an animated GIF and the contact
//! sheet.
use std::path::Path;

use anyhow::{Context, Result};
use image::imageops::FilterType;
use stylos::model::default_style::RgbImage;
use stylos::scene::{ContentView, Rgb8, rgbd};

pub fn write_frames(dir: &Path, frames: &[ContentView]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for (i, f) in frames.iter().enumerate() {
        rgbd::write_rgb(&dir.join(format!("{i:04}.png")), &f.rgb)?;
        if let Some(d) = &f.depth {
            rgbd::write_depth(&dir.join(format!("{i:04}.exr")), f.width(), f.height(), d)?;
        }
    }
    Ok(())
}

pub fn write_gif(path: &Path, frames: &[ContentView]) -> Result<()> {
    let rgb: Vec<Rgb8> = frames.iter().map(|f| f.rgb.clone()).collect();
    stylos::export::write_atomic(path, &stylos::export::encode_gif(&rgb)?)?;
    Ok(())
}

/// Content views above, stylized views in the middle, renders of the fused scene from the content
/// cameras below; the style image (when there is one) at the left of the middle row.
pub fn write_sheet(
    path: &Path,
    content: &[ContentView],
    stylized: &[Rgb8],
    renders: &[ContentView],
    style: Option<&RgbImage>,
) -> Result<()> {
    let (w, h) = (content[0].width(), content[0].height());
    let style = style
        .map(|s| -> Result<Rgb8> {
            let img = image::RgbImage::from_raw(s.width as u32, s.height as u32, s.rgb.clone())
                .context("style image")?;
            let small = image::imageops::resize(&img, w, h, FilterType::Lanczos3);
            Ok(Rgb8::new(w, h, small.into_raw())?)
        })
        .transpose()?;
    // With a style image every row starts one cell later; the style takes that cell of the middle row.
    let mut rows: Vec<Vec<Option<&Rgb8>>> = if style.is_some() {
        vec![vec![None], vec![style.as_ref()], vec![None]]
    } else {
        vec![vec![], vec![], vec![]]
    };
    rows[0].extend(content.iter().map(|v| Some(&v.rgb)));
    rows[1].extend(stylized.iter().map(Some));
    rows[2].extend(renders.iter().map(|v| Some(&v.rgb)));
    let sheet = Rgb8::sheet(&rows, (w, h), 4)?;
    // The output folder is renamed into place as a whole, so the file is written directly.
    rgbd::write_rgb(path, &sheet)?;
    Ok(())
}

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
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut enc = image::codecs::gif::GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    enc.set_repeat(image::codecs::gif::Repeat::Infinite)?;
    for f in frames {
        let rgba = image::RgbaImage::from_fn(f.width(), f.height(), |x, y| {
            let i = 3 * (y * f.width() + x) as usize;
            image::Rgba([f.rgb.data[i], f.rgb.data[i + 1], f.rgb.data[i + 2], 255])
        });
        let frame = image::Frame::from_parts(rgba, 0, 0, image::Delay::from_numer_denom_ms(80, 1));
        enc.encode_frame(frame)?;
    }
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
    let gap = 4;
    let lead = if style.is_some() { w + gap } else { 0 };
    let cols = content.len() as u32;
    let sheet_w = lead + cols * (w + gap) - gap;
    let sheet_h = 3 * (h + gap) - gap;
    let mut sheet = image::RgbImage::from_pixel(sheet_w, sheet_h, image::Rgb([255, 255, 255]));
    let mut put = |img: &Rgb8, col: u32, row: u32, offset: u32| {
        for y in 0..h.min(img.height) {
            for x in 0..w.min(img.width) {
                let i = 3 * (y * img.width + x) as usize;
                let px = image::Rgb([img.data[i], img.data[i + 1], img.data[i + 2]]);
                sheet.put_pixel(offset + col * (w + gap) + x, row * (h + gap) + y, px);
            }
        }
    };
    for (i, v) in content.iter().enumerate() {
        put(&v.rgb, i as u32, 0, lead);
    }
    for (i, v) in stylized.iter().enumerate() {
        put(v, i as u32, 1, lead);
    }
    for (i, v) in renders.iter().enumerate() {
        put(&v.rgb, i as u32, 2, lead);
    }
    if let Some(s) = style {
        let img = image::RgbImage::from_raw(s.width as u32, s.height as u32, s.rgb.clone())
            .context("style image")?;
        let small = image::imageops::resize(&img, w, h, FilterType::Lanczos3);
        put(&Rgb8::new(w, h, small.into_raw())?, 0, 1, 0);
    }
    let tmp = path.with_extension("png.partial");
    sheet.save_with_format(&tmp, image::ImageFormat::Png)?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

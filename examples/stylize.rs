//! Stylizes one image with the embedded default networks and writes a contact sheet: the content and
//! its stylization by each style image on the first row, a blend from the first style to the second
//! (t = 0, ¼, ½, ¾, 1) on the second:
//! `cargo run --release --example stylize -- content.png sheet.png style1.jpg [style2.jpg ...]`.
use anyhow::{Context, Result, bail};
use image::imageops::FilterType;
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::model::default_style::{
    NormMode, RgbImage, StyleEmbedding, StylePredictor, StyleTransformer,
};
use stylos::scene::Rgb8;

/// Longest side of the stylized images (the networks' look was tuned around 256–384 px).
const MAX_SIDE: u32 = 384;

fn main() -> Result<()> {
    // Ctrl-C leaves no half-written sheet behind.
    stylos::fs::interrupt::install();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [content, output, styles @ ..] = args.as_slice() else {
        bail!("usage: stylize <content image> <out.png> <style image>...");
    };
    if styles.is_empty() {
        bail!("give at least one style image");
    }
    let ctx = GpuContext::new(&GpuOptions::default())?;
    let predictor = StylePredictor::embedded(&ctx)?;
    let transformer = StyleTransformer::embedded(&ctx)?;
    let content = RgbImage::open(content.as_ref())?;
    let content = fit(&content)?;
    let (w, h) = (content.width, content.height);
    let planar = content.to_planar();
    let embeddings = styles
        .iter()
        .map(|s| {
            let img = RgbImage::open(s.as_ref())?;
            Ok(predictor.embed(&ctx, &img)?)
        })
        .collect::<Result<Vec<_>>>()?;
    let stylize = |e: &StyleEmbedding| -> Result<RgbImage> {
        let out = transformer.stylize_planar(&ctx, &planar, 1, (h, w), &[e], &NormMode::Image)?;
        Ok(RgbImage::from_planar(&out, w, h)?)
    };
    let mut rows = vec![vec![content.clone()]];
    for e in &embeddings {
        rows[0].push(stylize(e)?);
    }
    if embeddings.len() >= 2 {
        let mut blends = Vec::new();
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            blends.push(stylize(&embeddings[0].blend(&embeddings[1], t)?)?);
        }
        rows.push(blends);
    }
    write_sheet(&rows, w, h, output.as_ref()).with_context(|| format!("writing {output}"))?;
    println!("wrote {output}");
    Ok(())
}

/// The image scaled down (Lanczos) so that its longer side is at most `MAX_SIDE`.
fn fit(img: &RgbImage) -> Result<RgbImage> {
    let long = img.width.max(img.height) as u32;
    if long <= MAX_SIDE {
        return Ok(img.clone());
    }
    let s = MAX_SIDE as f32 / long as f32;
    let (w, h) = (
        (img.width as f32 * s).round() as u32,
        (img.height as f32 * s).round() as u32,
    );
    let src = image::RgbImage::from_raw(img.width as u32, img.height as u32, img.rgb.clone())
        .context("image buffer")?;
    let out = image::imageops::resize(&src, w.max(32), h.max(32), FilterType::Lanczos3);
    Ok(RgbImage::from_rgb(
        out.width() as usize,
        out.height() as usize,
        out.into_raw(),
    )?)
}

/// Tiles of `w × h` in rows, with a 4 px white gutter; written to a temporary name, then renamed.
fn write_sheet(rows: &[Vec<RgbImage>], w: usize, h: usize, path: &std::path::Path) -> Result<()> {
    let tiles: Vec<Vec<Rgb8>> = rows
        .iter()
        .map(|row| {
            row.iter()
                .map(|t| Rgb8::new(t.width as u32, t.height as u32, t.rgb.clone()))
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    let cells: Vec<Vec<Option<&Rgb8>>> =
        tiles.iter().map(|r| r.iter().map(Some).collect()).collect();
    let sheet = Rgb8::sheet(&cells, (w as u32, h as u32), 4)?;
    stylos::scene::rgbd::write_rgb(path, &sheet)?;
    Ok(())
}

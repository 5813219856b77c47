//! The viewer's work, as async functions that run the same way on a worker thread (natively, under
//! `pollster`) and on the browser's event loop: loading the networks, making content views,
//! preparing their geometry, stylizing with a blend and a strength, and the swatches.
use std::sync::Arc;

use stylos::gpu::GpuContext;
use stylos::model::default_style::{
    MultiStyle26, RgbImage, StyleEmbedding, StyleMix, StylePredictor, StyleTransformer,
};
use stylos::pipeline::{Norm, PreparedScene, Style, stylize_views_async};
use stylos::scene::{ContentView, Rgb8};
use stylos::splat::scene::GaussianScene;

use crate::jobs::Progress;
use crate::styles::{StyleEntry, StyleSource, neutral_image};

/// The three embedded networks.
pub struct Models {
    pub transformer: StyleTransformer,
    pub multistyle: MultiStyle26,
    pub predictor: StylePredictor,
}

impl Models {
    pub fn load(ctx: &GpuContext) -> Result<Self, String> {
        let e = |what: &str, err: &dyn std::fmt::Display| format!("loading the {what}: {err}");
        Ok(Self {
            transformer: StyleTransformer::embedded(ctx).map_err(|x| e("style transformer", &x))?,
            multistyle: MultiStyle26::embedded(ctx).map_err(|x| e("26-style network", &x))?,
            predictor: StylePredictor::embedded(ctx).map_err(|x| e("style predictor", &x))?,
        })
    }
}

/// What the user chose in the style panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StyleSettings {
    /// Gallery index of style A.
    pub a: usize,
    /// Gallery index of style B; `None` shows A alone.
    pub b: Option<usize>,
    /// 0 = A, 1 = B.
    pub blend: f32,
    /// 1 = full style, 0 = the content's own look.
    pub strength: f32,
    pub norm: Norm,
}

impl Default for StyleSettings {
    fn default() -> Self {
        Self {
            a: 7,
            b: None,
            blend: 0.5,
            strength: 1.0,
            norm: Norm::Voxel,
        }
    }
}

/// A stylized scene and how long its stages took.
pub struct StylizedScene {
    pub scene: GaussianScene,
    pub views: Vec<Rgb8>,
    pub timings: Vec<(String, f64)>,
}

/// Milliseconds since `t`.
fn ms(t: web_time::Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The embedding of an image style, computed once.
pub async fn embedding_of(
    ctx: &GpuContext,
    models: &Models,
    entry: &StyleEntry,
) -> Result<Option<StyleEmbedding>, String> {
    match (&entry.source, &entry.embedding) {
        (StyleSource::Builtin(_), _) => Ok(None),
        (_, Some(e)) => Ok(Some(e.clone())),
        (StyleSource::Image(img), None) => models
            .predictor
            .embed_async(ctx, img)
            .await
            .map(Some)
            .map_err(|e| format!("{}: {e}", entry.name)),
    }
}

/// The content image's own embedding (what strength 0 means for image styles).
pub async fn own_embedding(
    ctx: &GpuContext,
    models: &Models,
    view: &ContentView,
) -> Result<StyleEmbedding, String> {
    let own = RgbImage::from_rgb(
        view.rgb.width as usize,
        view.rgb.height as usize,
        view.rgb.data.clone(),
    )
    .map_err(|e| e.to_string())?;
    models
        .predictor
        .embed_async(ctx, &own)
        .await
        .map_err(|e| e.to_string())
}

/// `(1 − t)·a + t·b` per channel.
pub fn mix_images(a: &[Rgb8], b: &[Rgb8], t: f32) -> Vec<Rgb8> {
    a.iter()
        .zip(b)
        .map(|(x, y)| Rgb8 {
            width: x.width,
            height: x.height,
            data: x
                .data
                .iter()
                .zip(&y.data)
                .map(|(&p, &q)| ((1.0 - t) * p as f32 + t * q as f32).round() as u8)
                .collect(),
        })
        .collect()
}

/// The inputs of one stylization: the gallery entries it uses (with their embeddings filled
/// where known) and the content's own embedding for strength below 1.
pub struct StyleInputs {
    pub a: StyleEntry,
    pub b: Option<StyleEntry>,
    pub own: Option<StyleEmbedding>,
}

/// Stylizes the prepared views of one style entry at `strength` (image styles through the
/// embedding, built-ins by mixing the stylized views with the content).
async fn one_style(
    ctx: &GpuContext,
    models: &Models,
    prepared: &PreparedScene,
    entry: &StyleEntry,
    own: Option<&StyleEmbedding>,
    strength: f32,
    norm: Norm,
) -> Result<Vec<Rgb8>, String> {
    let mode = prepared.norm_mode(norm);
    let err = |e: stylos::pipeline::PipelineError| format!("stylizing with {}: {e}", entry.name);
    match &entry.source {
        StyleSource::Builtin(k) => {
            let mix = StyleMix::single(*k).map_err(|e| e.to_string())?;
            let style = Style::Builtin(&models.multistyle, mix);
            let views = stylize_views_async(ctx, prepared.views(), &style, &mode)
                .await
                .map_err(err)?;
            Ok(with_strength(prepared.views(), views, strength))
        }
        StyleSource::Image(_) => {
            let mut e = embedding_of(ctx, models, entry)
                .await?
                .ok_or("an image style without an embedding")?;
            if strength < 1.0 {
                let own = own.ok_or("strength below 1 needs the content's own embedding")?;
                e = e.with_strength(own, strength).map_err(|e| e.to_string())?;
            }
            let style = Style::Embedding(&models.transformer, e);
            stylize_views_async(ctx, prepared.views(), &style, &mode)
                .await
                .map_err(err)
        }
    }
}

/// Built-in styles have no embedding of the content: strength mixes the stylized views with it.
fn with_strength(content: &[ContentView], styled: Vec<Rgb8>, s: f32) -> Vec<Rgb8> {
    if s >= 1.0 {
        return styled;
    }
    let rgb: Vec<Rgb8> = content.iter().map(|v| v.rgb.clone()).collect();
    mix_images(&rgb, &styled, s)
}

/// Stylizes the prepared views with `settings` and fuses their colours onto the cached geometry.
///
/// Two styles of the same kind blend in their embedding space (the 100-d vectors, or the 26-d
/// mixes), which is how these networks interpolate styles; a built-in with an image style blends
/// the two stylized images, since the two networks share no embedding.
pub async fn stylize(
    ctx: &GpuContext,
    models: &Models,
    prepared: &PreparedScene,
    inputs: &StyleInputs,
    settings: StyleSettings,
    progress: &Progress,
) -> Result<StylizedScene, String> {
    let mut timings = Vec::new();
    let t = web_time::Instant::now();
    let (a, own, s, t_mix) = (
        &inputs.a,
        inputs.own.as_ref(),
        settings.strength,
        settings.blend,
    );
    let mode = prepared.norm_mode(settings.norm);
    progress.set(0.3, "stylizing the views");
    let views = match &inputs.b {
        None => one_style(ctx, models, prepared, a, own, s, settings.norm).await?,
        Some(b) => match (&a.source, &b.source) {
            (StyleSource::Builtin(i), StyleSource::Builtin(j)) => {
                let single = |k: usize| StyleMix::single(k).map_err(|e| e.to_string());
                let mix = single(*i)?
                    .blend(&single(*j)?, t_mix)
                    .map_err(|e| e.to_string())?;
                let style = Style::Builtin(&models.multistyle, mix);
                let v = stylize_views_async(ctx, prepared.views(), &style, &mode)
                    .await
                    .map_err(|e| e.to_string())?;
                with_strength(prepared.views(), v, s)
            }
            (StyleSource::Image(_), StyleSource::Image(_)) => {
                let ea = embedding_of(ctx, models, a).await?.ok_or("style A")?;
                let eb = embedding_of(ctx, models, b).await?.ok_or("style B")?;
                let mut e = ea.blend(&eb, t_mix).map_err(|e| e.to_string())?;
                if s < 1.0 {
                    let own = own.ok_or("strength below 1 needs the content's own embedding")?;
                    e = e.with_strength(own, s).map_err(|e| e.to_string())?;
                }
                let style = Style::Embedding(&models.transformer, e);
                stylize_views_async(ctx, prepared.views(), &style, &mode)
                    .await
                    .map_err(|e| e.to_string())?
            }
            _ => {
                let va = one_style(ctx, models, prepared, a, own, s, settings.norm).await?;
                progress.check()?;
                progress.set(0.6, "stylizing the views with style B");
                let vb = one_style(ctx, models, prepared, b, own, s, settings.norm).await?;
                mix_images(&va, &vb, t_mix)
            }
        },
    };
    timings.push(("style network".to_string(), ms(t)));
    progress.check()?;
    progress.set(0.85, "fusing colours");
    let t = web_time::Instant::now();
    let scene = prepared
        .fuse_colours(ctx, &views)
        .await
        .map_err(|e| e.to_string())?;
    timings.push(("colour fusion".to_string(), ms(t)));
    Ok(StylizedScene {
        scene,
        views,
        timings,
    })
}

/// Prepares `views`: their Gaussians, the voxel assignment and the fused geometry.
pub async fn prepare(
    ctx: &GpuContext,
    views: Vec<ContentView>,
) -> Result<(Arc<PreparedScene>, f64), String> {
    let t = web_time::Instant::now();
    let p = PreparedScene::new_async(ctx, views, None)
        .await
        .map_err(|e| e.to_string())?;
    Ok((Arc::new(p), ms(t)))
}

/// Swatches of `entries` (index, entry): built-ins in one batch with one mix per swatch, images
/// one by one after their embeddings. Returns (index, swatch, embedding of image styles).
pub async fn swatches(
    ctx: &GpuContext,
    models: &Models,
    entries: &[(usize, StyleEntry)],
    progress: &Progress,
) -> Result<Vec<(usize, Rgb8, Option<StyleEmbedding>)>, String> {
    let neutral = neutral_image();
    let (w, h) = (neutral.width as usize, neutral.height as usize);
    let planar = neutral.planar();
    let mut out = Vec::new();
    let builtins: Vec<(usize, StyleMix)> = entries
        .iter()
        .filter_map(|(i, e)| match e.source {
            StyleSource::Builtin(k) => StyleMix::single(k).ok().map(|m| (*i, m)),
            StyleSource::Image(_) => None,
        })
        .collect();
    if !builtins.is_empty() {
        progress.set(0.1, "swatches of the built-in styles");
        let n = builtins.len();
        let views: Vec<f32> = (0..n).flat_map(|_| planar.iter().copied()).collect();
        let mixes: Vec<&StyleMix> = builtins.iter().map(|(_, m)| m).collect();
        let mode = stylos::model::default_style::NormMode::Image;
        let y = models
            .multistyle
            .stylize_planar_in_chunks_async(ctx, &views, n, (h, w), &mixes, &mode, usize::MAX)
            .await
            .map_err(|e| e.to_string())?;
        for (k, (i, _)) in builtins.iter().enumerate() {
            let planar = &y[k * 3 * w * h..(k + 1) * 3 * w * h];
            let swatch =
                Rgb8::from_planar_unit(w as u32, h as u32, planar).map_err(|e| e.to_string())?;
            out.push((*i, swatch, None));
        }
    }
    let images: Vec<&(usize, StyleEntry)> =
        entries.iter().filter(|(_, e)| !e.is_builtin()).collect();
    for (done, (i, e)) in images.iter().enumerate() {
        progress.check()?;
        progress.set(
            0.5 + 0.5 * done as f32 / images.len() as f32,
            &format!("swatch of {}", e.name),
        );
        let emb = embedding_of(ctx, models, e).await?.ok_or("image style")?;
        let style = Style::Embedding(&models.transformer, emb.clone());
        let view = ContentView {
            rgb: neutral.clone(),
            depth: None,
            camera: None,
        };
        let v = stylize_views_async(
            ctx,
            std::slice::from_ref(&view),
            &style,
            &stylos::model::default_style::NormMode::Image,
        )
        .await
        .map_err(|e| e.to_string())?;
        out.push((*i, v.into_iter().next().ok_or("no swatch")?, Some(emb)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_mixes_are_exact_at_the_ends() {
        let a = vec![Rgb8 {
            width: 1,
            height: 1,
            data: vec![0, 100, 255],
        }];
        let b = vec![Rgb8 {
            width: 1,
            height: 1,
            data: vec![255, 0, 10],
        }];
        assert_eq!(mix_images(&a, &b, 0.0)[0].data, a[0].data);
        assert_eq!(mix_images(&a, &b, 1.0)[0].data, b[0].data);
        assert_eq!(mix_images(&a, &b, 0.5)[0].data, vec![128, 50, 133]);
    }
}

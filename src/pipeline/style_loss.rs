//! The paper's three style losses (its Eq. 2, 3 and 4 and Algorithm 1) as metrics of how much of the
//! style arrived: per-channel mean and standard deviation of features of a set of views, matched to
//! those of the style image, `Σ_l α_l (‖μ − μ_s‖² + ‖σ − σ_s‖²)` with `α_l = 1 / C_l` (the paper
//! leaves α open; this is the mean over channels that AdaIN-style losses take, so that the
//! 160-channel layer does not drown the 24-channel one).
//!
//! * image level: statistics per view, the loss averaged over the views;
//! * scene level: statistics over the pixels of all views pooled;
//!
//! both over the feature pixels whose view pixel (nearest to the feature pixel's centre) sees the
//! scene (has depth), so that a render's empty background and a stylized view's painted one compare
//! alike; views without depth count whole;
//! * voxel level (3D): each feature pixel unprojected with the view's depth, fused per voxel with the
//!   confidence softmax on the GPU (the same fusion as the Gaussians), statistics over the voxels.
//!
//! The paper takes VGG-19 features, which cannot ship; these take the default style predictor's
//! MobileNetV2 activations at its five resolutions ([`FEATURE_LAYERS`]: the stem, blocks 2, 5, 12
//! and 15, at 1/2 … 1/32 of the input), with images resized so that the short side is 256.
//! Each layer's voxel size is twice the median pixel footprint of the views times the layer's
//! stride in view pixels, so that a voxel spans about two feature pixels at every level.
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_model::default_style::{FEATURE_LAYERS, RgbImage, StylePredictor};
use stylos_scene::{ContentView, Rgb8};
use stylos_splat::fusion::fuse;

use super::{PipelineError, Result, median, pixel_gaussians};

/// Added to variances before the square root, as instance norm does.
const VAR_EPS: f64 = 1e-5;

/// Per-channel mean and standard deviation of one feature layer.
#[derive(Clone, Debug, PartialEq)]
pub struct Moments {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl Moments {
    /// Moments of `channels` channels; `value(c)` yields the samples of channel c.
    fn of<I: Iterator<Item = f32>>(channels: usize, value: impl Fn(usize) -> I) -> Self {
        let (mut mean, mut std) = (Vec::new(), Vec::new());
        for c in 0..channels {
            let (mut n, mut s, mut s2) = (0usize, 0.0f64, 0.0f64);
            let m0 = value(c).next().unwrap_or(0.0) as f64;
            // About the first sample, so that a large common offset costs no accuracy.
            for v in value(c) {
                let d = v as f64 - m0;
                n += 1;
                s += d;
                s2 += d * d;
            }
            let n = n.max(1) as f64;
            let m = s / n;
            mean.push(m0 + m);
            std.push(((s2 / n - m * m).max(0.0) + VAR_EPS).sqrt());
        }
        Self { mean, std }
    }

    /// `(‖μ − μ_s‖² + ‖σ − σ_s‖²) / C`.
    fn distance(&self, style: &Moments) -> f64 {
        let sq = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
        (sq(&self.mean, &style.mean) + sq(&self.std, &style.std)) / self.mean.len().max(1) as f64
    }
}

/// Feature maps of a set of views at one layer: `[N, C, h, w]`.
struct LayerMaps {
    channels: usize,
    h: usize,
    w: usize,
    data: Vec<f32>,
}

impl LayerMaps {
    fn plane(&self, view: usize, c: usize) -> &[f32] {
        let hw = self.h * self.w;
        let at = (view * self.channels + c) * hw;
        &self.data[at..at + hw]
    }
}

/// The style image's moments at every feature layer.
pub struct StyleReference {
    layers: Vec<Moments>,
}

impl StyleReference {
    pub fn new(ctx: &GpuContext, predictor: &StylePredictor, style: &RgbImage) -> Result<Self> {
        let maps = features(ctx, predictor, std::slice::from_ref(style))?;
        Ok(Self {
            layers: maps
                .iter()
                .map(|m| Moments::of(m.channels, |c| m.plane(0, c).iter().copied()))
                .collect(),
        })
    }

    /// The moments of each layer, in [`FEATURE_LAYERS`] order.
    pub fn layers(&self) -> &[Moments] {
        &self.layers
    }
}

/// The three losses at one feature layer.
#[derive(Clone, Debug)]
pub struct LayerLoss {
    pub layer: &'static str,
    pub image: f64,
    pub scene: f64,
    /// `None` when no view has depth.
    pub voxel: Option<f64>,
    pub voxels: usize,
    pub voxel_size: f32,
}

/// The three style losses of a set of views (sums over the layers).
#[derive(Clone, Debug)]
pub struct StyleLosses {
    pub image: f64,
    pub scene: f64,
    pub voxel: Option<f64>,
    pub layers: Vec<LayerLoss>,
}

/// The style losses of `views` (all one size; depth and cameras for the voxel level) against
/// `style`. `colours` replaces each view's own RGB (stylized images on content geometry).
pub fn style_losses(
    ctx: &GpuContext,
    predictor: &StylePredictor,
    style: &StyleReference,
    views: &[ContentView],
    colours: Option<&[Rgb8]>,
) -> Result<StyleLosses> {
    let first = views
        .first()
        .ok_or_else(|| PipelineError::Input("style losses of no views".into()))?;
    if colours.is_some_and(|c| c.len() != views.len()) {
        return Err(PipelineError::Input(
            "style losses: one colour image per view needed".into(),
        ));
    }
    let (w, h) = (first.width(), first.height());
    let images = views
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let rgb = colours.map_or(&v.rgb, |c| &c[i]);
            if (rgb.width, rgb.height, v.width(), v.height()) != (w, h, w, h) {
                return Err(PipelineError::Input(format!(
                    "style losses: view {i} is not {w}×{h} like view 0"
                )));
            }
            Ok(RgbImage::from_rgb(
                w as usize,
                h as usize,
                rgb.data.clone(),
            )?)
        })
        .collect::<Result<Vec<_>>>()?;
    let maps = features(ctx, predictor, &images)?;
    let pixels: Vec<_> = views.iter().map(pixel_gaussians).collect();
    let footprint = median(pixels.iter().flat_map(|p| p.footprint.iter().copied()));
    let n = views.len();
    let mut layers = Vec::new();
    for ((m, s), spec) in maps.iter().zip(&style.layers).zip(FEATURE_LAYERS) {
        let masks: Vec<Vec<bool>> = views.iter().map(|v| seen(m, v)).collect();
        let masks = &masks;
        let seen_in = |v: usize, c: usize| {
            m.plane(v, c)
                .iter()
                .zip(&masks[v])
                .filter_map(|(&x, &k)| k.then_some(x))
        };
        let counted: Vec<usize> = (0..n).filter(|&v| masks[v].contains(&true)).collect();
        if counted.is_empty() {
            return Err(PipelineError::Input(format!(
                "style losses: no view sees the scene at layer {}",
                spec.name
            )));
        }
        let image = counted
            .iter()
            .map(|&v| Moments::of(m.channels, |c| seen_in(v, c)).distance(s))
            .sum::<f64>()
            / counted.len() as f64;
        let scene = Moments::of(m.channels, |c| {
            counted.iter().flat_map(move |&v| seen_in(v, c))
        })
        .distance(s);
        let stride = w as f32 / m.w as f32;
        let voxel_size = footprint.map_or(0.0, |f| 2.0 * f * stride);
        let fused = match footprint {
            Some(_) => voxel_moments(ctx, m, views, &pixels, voxel_size)?,
            None => None,
        };
        layers.push(LayerLoss {
            layer: spec.name,
            image,
            scene,
            voxel: fused.as_ref().map(|(mo, _)| mo.distance(s)),
            voxels: fused.map_or(0, |f| f.1),
            voxel_size,
        });
    }
    Ok(StyleLosses {
        image: layers.iter().map(|l| l.image).sum(),
        scene: layers.iter().map(|l| l.scene).sum(),
        voxel: layers.iter().map(|l| l.voxel).sum(),
        layers,
    })
}

/// Algorithm 1's VoxelizeAndFuse and MeanStd at one layer: every feature pixel whose view pixel
/// (nearest to its centre) has a point becomes a point with that pixel's confidence; fused per voxel
/// on the GPU; moments over the voxels, each voxel once. `None` when no pixel has a point.
fn voxel_moments(
    ctx: &GpuContext,
    m: &LayerMaps,
    views: &[ContentView],
    pixels: &[super::PixelGaussians],
    voxel_size: f32,
) -> Result<Option<(Moments, usize)>> {
    let (mut pos, mut conf, mut feat) = (Vec::new(), Vec::new(), Vec::new());
    for (v, (view, px)) in views.iter().zip(pixels).enumerate() {
        // The Gaussian (point and confidence) of each view pixel that has one.
        let mut at = vec![None; (view.width() * view.height()) as usize];
        for (k, &i) in px.index.iter().enumerate() {
            at[i as usize] = Some(k);
        }
        for i in 0..m.h * m.w {
            let Some(k) = at[view_pixel(m, view, i)] else {
                continue;
            };
            pos.extend(px.position[k]);
            conf.push(px.confidence[k]);
            feat.extend((0..m.channels).map(|c| m.plane(v, c)[i]));
        }
    }
    let n = conf.len();
    if n == 0 {
        return Ok(None);
    }
    let tp = Tensor::from_f32(ctx, &[n, 3], &pos)?;
    let tc = Tensor::from_f32(ctx, &[n], &conf)?;
    let tf = Tensor::from_f32(ctx, &[n, m.channels], &feat)?;
    let fused = fuse(ctx, &tp, &tc, &[&tf], voxel_size)?;
    let f = fused.features[0].to_f32_vec(ctx)?;
    let voxels = fused.voxels;
    let c = m.channels;
    let f = &f;
    let moments = Moments::of(c, |ch| (0..voxels).map(move |i| f[i * c + ch]));
    Ok(Some((moments, voxels)))
}

/// The view pixel nearest to the centre of feature pixel `i` of `m`.
fn view_pixel(m: &LayerMaps, view: &ContentView, i: usize) -> usize {
    let (w, h) = (view.width() as usize, view.height() as usize);
    let (fy, fx) = (i / m.w, i % m.w);
    let y = ((fy as f32 + 0.5) * h as f32 / m.h as f32) as usize;
    let x = ((fx as f32 + 0.5) * w as f32 / m.w as f32) as usize;
    y.min(h - 1) * w + x.min(w - 1)
}

/// Which feature pixels of `m` see the scene in `view` (all of them without depth).
fn seen(m: &LayerMaps, view: &ContentView) -> Vec<bool> {
    (0..m.h * m.w)
        .map(|i| view.depth.is_none() || view.valid(view_pixel(m, view, i)))
        .collect()
}

/// The feature maps of `images` (one size) at every layer, in chunks that fit one binding.
fn features(
    ctx: &GpuContext,
    predictor: &StylePredictor,
    images: &[RgbImage],
) -> Result<Vec<LayerMaps>> {
    let inputs: Vec<(Vec<f32>, (usize, usize))> =
        images.iter().map(RgbImage::feature_input).collect();
    let (h, w) = inputs[0].1;
    // The widest activation: block 1's expansion, 96 channels at half size (24 values per pixel).
    let per_view = (24 * h * w * 4) as u64;
    let per_chunk = (ctx.max_binding_bytes() / per_view).max(1) as usize;
    let mut maps: Vec<LayerMaps> = FEATURE_LAYERS
        .iter()
        .map(|l| LayerMaps {
            channels: l.channels,
            h: h / l.stride,
            w: w / l.stride,
            data: Vec::new(),
        })
        .collect();
    for chunk in inputs.chunks(per_chunk) {
        let planar: Vec<f32> = chunk.iter().flat_map(|(v, _)| v.iter().copied()).collect();
        let x = Tensor::from_f32(ctx, &[chunk.len(), 3, h, w], &planar)?;
        let mut b = Batch::new(ctx);
        let taps = predictor.features(&mut b, &x)?;
        b.submit()?;
        let refs: Vec<&Tensor> = taps.iter().collect();
        for (m, data) in maps.iter_mut().zip(ctx.read_all(&refs)?) {
            m.data.extend(data);
        }
    }
    Ok(maps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_are_mean_and_std() {
        let m = Moments::of(2, |c| {
            [1.0f32, 2.0, 3.0, 4.0]
                .into_iter()
                .map(move |v| v * (c + 1) as f32 + 1000.0)
        });
        assert!((m.mean[0] - 1002.5).abs() < 1e-9 && (m.mean[1] - 1005.0).abs() < 1e-9);
        assert!((m.std[0] - (1.25f64 + VAR_EPS).sqrt()).abs() < 1e-9);
        assert!((m.std[1] - (5.0f64 + VAR_EPS).sqrt()).abs() < 1e-9);
        assert_eq!(m.distance(&m), 0.0);
    }
}

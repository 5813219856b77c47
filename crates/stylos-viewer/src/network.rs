//! The paper's Stylos network in the viewer (native): a checkpoint folder, a folder of unposed
//! photos as content, and image styles. The network predicts the geometry, the cameras and the
//! colours together, so every change of style runs one whole forward pass (nothing is cached).
use stylos::gpu::GpuContext;
use stylos::pipeline::network::StylosNetwork;
use stylos::scene::Rgb8;
use stylos::scene::photos::{self, Fit};
use stylos::splat::camera::Camera;
use stylos::splat::scene::GaussianScene;

use crate::engine::StyleSettings;
use crate::styles::{StyleEntry, StyleSource};

/// The network's world is VGGT's: OpenCV axes, y down.
pub const UP: [f32; 3] = stylos::splat::camera::OPENCV_UP;

/// How photos (and style images) are sized for a view side of `size` pixels: the original's
/// 448² preprocessing at 448, else the same cover-and-crop at the nearest multiple of 14.
pub fn photo_fit(size: u32) -> Fit {
    let side = ((size + 7) / photos::PATCH).max(2) * photos::PATCH;
    if side == photos::SIDE {
        Fit::Square
    } else {
        Fit::Crop {
            width: side,
            height: side,
        }
    }
}

/// The style-token weights for A, B and the content's own look: `(1 − t)·s` for A, `t·s` for B
/// and `1 − s` for the first content view (as `render --model` weighs them).
pub fn style_weights<'a>(
    a: &'a Rgb8,
    b: Option<&'a Rgb8>,
    own: &'a Rgb8,
    blend: f32,
    strength: f32,
) -> Vec<(&'a Rgb8, f32)> {
    let (t, s) = (blend.clamp(0.0, 1.0), strength.clamp(0.0, 1.0));
    let mut w = match b {
        Some(b) => vec![(a, (1.0 - t) * s), (b, t * s)],
        None => vec![(a, s)],
    };
    if s < 1.0 {
        w.push((own, 1.0 - s));
    }
    w.retain(|(_, x)| *x > 0.0);
    w
}

/// One forward pass's result.
pub struct NetworkRun {
    pub scene: GaussianScene,
    /// The predicted camera of each content view, in order.
    pub cameras: Vec<Option<Camera>>,
    pub stage_ms: Vec<(String, f64)>,
}

/// A style image sized like the content views.
fn style_image(entry: &StyleEntry, like: &Rgb8) -> Result<Rgb8, String> {
    let StyleSource::Image(img) = &entry.source else {
        return Err(format!(
            "{}: the Stylos network takes image styles, not the built-in ones",
            entry.name
        ));
    };
    let rgb = Rgb8::new(img.width as u32, img.height as u32, img.rgb.clone())
        .map_err(|e| e.to_string())?;
    let fit = Fit::Crop {
        width: like.width,
        height: like.height,
    };
    photos::fit(&rgb, fit).map_err(|e| format!("{}: {e}", entry.name))
}

/// Runs the network on `content` with the styles of `settings` (blocking: call it off the UI).
pub fn run(
    ctx: &GpuContext,
    net: &StylosNetwork,
    content: &[Rgb8],
    a: &StyleEntry,
    b: Option<&StyleEntry>,
    settings: StyleSettings,
) -> Result<NetworkRun, String> {
    let first = content.first().ok_or("no photos chosen")?;
    let sa = style_image(a, first)?;
    let sb = b.map(|b| style_image(b, first)).transpose()?;
    let weights = style_weights(&sa, sb.as_ref(), first, settings.blend, settings.strength);
    let out = net
        .run_mix(ctx, content, &weights)
        .map_err(|e| format!("the Stylos network: {e}"))?;
    Ok(NetworkRun {
        scene: out.scene,
        cameras: out.views.iter().map(|v| v.camera).collect(),
        stage_ms: out
            .stage_ms
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(v: u8) -> Rgb8 {
        Rgb8::new(1, 1, vec![v; 3]).unwrap()
    }

    #[test]
    fn style_weights_follow_the_sliders_and_sum_to_one() {
        let (a, b, own) = (img(1), img(2), img(3));
        let w = style_weights(&a, Some(&b), &own, 0.25, 0.8);
        let total: f32 = w.iter().map(|x| x.1).sum();
        assert!((total - 1.0).abs() < 1e-6);
        assert_eq!(w.len(), 3);
        assert!((w[0].1 - 0.6).abs() < 1e-6 && (w[1].1 - 0.2).abs() < 1e-6);
        // The ends of the sliders drop the styles that weigh nothing.
        assert_eq!(style_weights(&a, Some(&b), &own, 0.0, 1.0).len(), 1);
        assert_eq!(style_weights(&a, None, &own, 0.5, 0.0)[0].0.data, own.data);
    }

    #[test]
    fn photos_are_sized_in_patches() {
        assert_eq!(photo_fit(448), Fit::Square);
        assert_eq!(
            photo_fit(256),
            Fit::Crop {
                width: 252,
                height: 252
            }
        );
        assert_eq!(
            photo_fit(8),
            Fit::Crop {
                width: 28,
                height: 28
            }
        );
    }
}

//! A weight-free multi-view consistency metric: for pairs of views `gap` apart, each valid pixel of
//! the first is unprojected with its depth and camera, projected into the second, and the colours are
//! compared where the second view sees the same surface (its depth there agrees within 2%: occluded
//! and out-of-view pixels are masked). The result is the RMSE of RGB in [0, 1] over all compared
//! pixels of all pairs: the geometric counterpart of the paper's flow-warped consistency protocol.
use stylos_scene::ContentView;

/// RMSE and compared pixel count over the pairs (i, i + gap), or `None` when no pixel compares.
/// `colours` overrides each view's own RGB (for stylized images on content geometry).
pub fn warp_rmse(
    views: &[ContentView],
    colours: Option<&[stylos_scene::Rgb8]>,
    gap: usize,
) -> Option<(f64, usize)> {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for i in 0..views.len().saturating_sub(gap) {
        let (a, b) = (&views[i], &views[i + gap]);
        let (Some(cam_b), Some(depth_b)) = (b.camera.as_ref(), b.depth.as_ref()) else {
            continue;
        };
        let rgb_a = colours.map_or(&a.rgb, |c| &c[i]);
        let rgb_b = colours.map_or(&b.rgb, |c| &c[i + gap]);
        for (k, p) in a.points().into_iter().enumerate() {
            let Some(p) = p else { continue };
            let Some([u, v]) = cam_b.project(p) else {
                continue;
            };
            if !(u >= 0.0 && v >= 0.0 && u < b.width() as f32 && v < b.height() as f32) {
                continue;
            }
            let j = (v as u32 * b.width() + u as u32) as usize;
            let z = cam_b.to_camera(p)[2];
            if !(depth_b[j] > 0.0 && (depth_b[j] - z).abs() <= 0.02 * z) {
                continue;
            }
            for c in 0..3 {
                let d = (rgb_a.data[3 * k + c] as f64 - rgb_b.data[3 * j + c] as f64) / 255.0;
                sum += d * d;
            }
            n += 1;
        }
    }
    (n > 0).then(|| ((sum / (3 * n) as f64).sqrt(), n))
}

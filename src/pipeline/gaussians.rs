//! One Gaussian per valid pixel of a content view: position, normal, footprint and confidence.
use stylos_scene::ContentView;
use stylos_splat::vec3::{cross, dot, length, normalize, sub};

/// The pixels of one view that become Gaussians, as parallel arrays.
#[derive(Default)]
pub struct PixelGaussians {
    /// Row-major pixel index of each Gaussian.
    pub index: Vec<u32>,
    pub position: Vec<[f32; 3]>,
    /// Unit normal facing the camera.
    pub normal: Vec<[f32; 3]>,
    /// World size of the pixel at its depth (`depth / f`).
    pub footprint: Vec<f32>,
    /// `ln(cos θ / depth)`.
    pub confidence: Vec<f32>,
}

/// Every pixel with depth whose four neighbours have depth too (the normal needs them).
pub fn pixel_gaussians(view: &ContentView) -> PixelGaussians {
    let mut out = PixelGaussians::default();
    let (Some(cam), Some(depth)) = (view.camera.as_ref(), view.depth.as_ref()) else {
        return out;
    };
    let (w, h) = (view.width(), view.height());
    let f = 0.5 * (cam.intrinsics.fx + cam.intrinsics.fy);
    let eye = cam.center();
    let points = view.points();
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let i = (y * w + x) as usize;
            let d = depth[i];
            let row = w as usize;
            let (Some(p), Some(l), Some(r), Some(u), Some(dn)) = (
                points[i],
                points[i - 1],
                points[i + 1],
                points[i - row],
                points[i + row],
            ) else {
                continue;
            };
            // Neighbours across a depth edge would tilt the normal: skip silhouettes.
            let near = |q: [f32; 3]| length(sub(q, p)) < 4.0 * d / f;
            if !(near(l) && near(r) && near(u) && near(dn)) {
                continue;
            }
            let n = cross(sub(r, l), sub(dn, u));
            let Some(mut n) = normalize(n) else { continue };
            let to_eye = normalize(sub(eye, p)).unwrap_or([0.0, 0.0, 1.0]);
            if dot(n, to_eye) < 0.0 {
                n = n.map(|c| -c);
            }
            let cos = dot(n, to_eye).max(0.05);
            out.index.push(i as u32);
            out.position.push(p);
            out.normal.push(n);
            out.footprint.push(d / f);
            out.confidence.push((cos / d).ln());
        }
    }
    out
}

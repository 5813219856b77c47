//! From the heads' raw maps to Gaussians (`STYLOS-MODEL.md` §4): depth → world points with integer
//! pixel coordinates (§4.1), the 11 raw per-pixel features and the fusion logit (§4.2), and, after
//! voxel fusion (§5, done by the splatting crate's GPU fusion), the Gaussian adapter (§4.3).
use stylos_gpu::{Batch, DType, GpuContext, Grid, Tensor};

use super::camera::{PredictedCamera, quat_xyzw_to_matrix};
use super::{Result, StylosError};

/// Raw feature channels per pixel / voxel: opacity logit, 3 scale pre-activations, quaternion
/// (xyzw), 3 SH DC coefficients.
pub const FEATURES: usize = 11;

/// Per-pixel outputs of all views, pixel `t = (s·H + y)·W + x`.
pub struct Pixels {
    /// `exp` of the depth head's channel 0, `[S·H·W]`.
    pub depth: Vec<f32>,
    /// World points, `[S·H·W][3]`.
    pub points: Vec<[f32; 3]>,
    /// `[S·H·W, 11]`: geometry head channels 0..8, then colour head channels 0..3.
    pub feats: Vec<f32>,
    /// The fusion-weight logit (geometry head channel 8), `[S·H·W]`.
    pub conf: Vec<f32>,
}

/// `depth_raw [S, 2, H, W]`, `geo_raw [S, 9, H, W]`, `style_raw [S, 4, H, W]` and one camera per view.
pub fn pixels(
    depth_raw: &[f32],
    geo_raw: &[f32],
    style_raw: &[f32],
    cams: &[PredictedCamera],
    (h, w): (usize, usize),
) -> Pixels {
    let s = cams.len();
    let plane = h * w;
    let at = |t: &[f32], channels: usize, v: usize, c: usize, i: usize| {
        t[(v * channels + c) * plane + i]
    };
    let mut out = Pixels {
        depth: Vec::with_capacity(s * plane),
        points: Vec::with_capacity(s * plane),
        feats: Vec::with_capacity(s * plane * FEATURES),
        conf: Vec::with_capacity(s * plane),
    };
    for (v, cam) in cams.iter().enumerate() {
        let (fx, fy, cx, cy) = (cam.k[0][0], cam.k[1][1], cam.k[0][2], cam.k[1][2]);
        let r = cam.w2c;
        for i in 0..plane {
            let (y, x) = ((i / w) as f32, (i % w) as f32);
            let d = at(depth_raw, 2, v, 0, i).exp();
            // Integer pixel coordinates (no +0.5), then the closed-form inverse Rᵀ(X − t).
            let xc = [(x - cx) * d / fx, (y - cy) * d / fy, d];
            let rel = [0, 1, 2].map(|k| xc[k] - r[k][3]);
            let world = [0, 1, 2].map(|j| r[0][j] * rel[0] + r[1][j] * rel[1] + r[2][j] * rel[2]);
            out.depth.push(d);
            out.points.push(world);
            out.feats.extend((0..8).map(|c| at(geo_raw, 9, v, c, i)));
            out.feats.extend((0..3).map(|c| at(style_raw, 4, v, c, i)));
            out.conf.push(at(geo_raw, 9, v, 8, i));
        }
    }
    out
}

/// The adapter's settings (`gaussian_adapter` of the configuration; the released values by default).
#[derive(Clone, Copy, Debug)]
pub struct AdapterParams {
    pub scale_multiplier: f32,
    pub scale_max: f32,
    /// The opacity mapping's exponents at the current step: `e = 2^(initial + min(step/warm_up, 1)
    /// · (final − initial))`.
    pub opacity_initial: f32,
    pub opacity_final: f32,
    pub opacity_progress: f32,
}

impl Default for AdapterParams {
    fn default() -> Self {
        Self {
            scale_multiplier: 0.001,
            scale_max: 0.3,
            opacity_initial: 0.0,
            opacity_final: 0.0,
            opacity_progress: 1.0,
        }
    }
}

/// Gaussians as the original returns them (rotations xyzw).
pub struct AdaptedGaussians {
    pub means: Vec<[f32; 3]>,
    pub opacities: Vec<f32>,
    pub scales: Vec<[f32; 3]>,
    pub rotations_xyzw: Vec<[f32; 4]>,
    pub harmonics: Vec<[f32; 3]>,
    pub covariances: Vec<[[f32; 3]; 3]>,
}

/// PyTorch's softplus (β = 1, linear above 20).
fn softplus(x: f32) -> f32 {
    if x > 20.0 { x } else { x.exp().ln_1p() }
}

/// §4.3 for every fused voxel: `means [N][3]`, raw `feats [N, 11]`.
pub fn adapt(means: &[[f32; 3]], feats: &[f32], p: &AdapterParams) -> AdaptedGaussians {
    let e = 2f32.powf(
        p.opacity_initial + p.opacity_progress.min(1.0) * (p.opacity_final - p.opacity_initial),
    );
    let mut g = AdaptedGaussians {
        means: means.to_vec(),
        opacities: Vec::new(),
        scales: Vec::new(),
        rotations_xyzw: Vec::new(),
        harmonics: Vec::new(),
        covariances: Vec::new(),
    };
    for f in feats.chunks_exact(FEATURES) {
        let sigma = 1.0 / (1.0 + (-f[0]).exp());
        g.opacities
            .push(0.5 * (1.0 - (1.0 - sigma).powf(e) + sigma.powf(1.0 / e)));
        let s = [1, 2, 3].map(|i| (p.scale_multiplier * softplus(f[i])).min(p.scale_max));
        let norm = (f[4] * f[4] + f[5] * f[5] + f[6] * f[6] + f[7] * f[7]).sqrt();
        let q = [4, 5, 6, 7].map(|i| f[i] / (norm + 1e-8));
        g.harmonics.push([f[8], f[9], f[10]]);
        // Σ = R S Sᵀ Rᵀ with R from (x, y, z, w), 2/(‖q‖² + 1e-8).
        let r = quat_xyzw_to_matrix(q, 1e-8);
        let cov = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| (0..3).map(|k| r[i][k] * s[k] * s[k] * r[j][k]).sum::<f32>())
        });
        g.scales.push(s);
        g.rotations_xyzw.push(q);
        g.covariances.push(cov);
    }
    g
}

/// [`pixels`] on the GPU (`shaders/model/stylos_pixels.wgsl`), view by view into buffers that hold
/// all views, so that fusion reads them in place: depth `[T]`, points `[T, 3]`, the fusion logit
/// `[T]`, and the raw features as two fusion groups, geometry `[T, 8]` and colour `[T, 3]`.
pub struct PixelBuffers {
    pub depth: Tensor,
    pub points: Tensor,
    pub conf: Tensor,
    pub geo_feats: Tensor,
    pub colour_feats: Tensor,
    plane: usize,
    size: (usize, usize),
}

impl PixelBuffers {
    pub fn new(ctx: &GpuContext, views: usize, (h, w): (usize, usize)) -> Result<Self> {
        let t = views * h * w;
        let z = |shape: &[usize]| Tensor::zeros(ctx, shape, DType::F32);
        Ok(Self {
            depth: z(&[t])?,
            points: z(&[t, 3])?,
            conf: z(&[t])?,
            geo_feats: z(&[t, 8])?,
            colour_feats: z(&[t, 3])?,
            plane: h * w,
            size: (h, w),
        })
    }

    /// Records view `v` from its raw maps (`[1, 2, H, W]`, `[1, 9, H, W]`, `[1, 4, H, W]`).
    pub fn record_view(
        &self,
        b: &mut Batch,
        v: usize,
        raw: [&Tensor; 3],
        cam: &PredictedCamera,
    ) -> Result<()> {
        let (h, w) = self.size;
        for (t, c, what) in [
            (raw[0], 2, "depth"),
            (raw[1], 9, "geometry"),
            (raw[2], 4, "colour"),
        ] {
            if t.shape() != [1, c, h, w] {
                return Err(StylosError::Config(format!(
                    "the {what} head's map is {:?}, expected [1, {c}, {h}, {w}]",
                    t.shape()
                )));
            }
        }
        let mut words: Vec<u32> = vec![w as u32, h as u32, (v * self.plane) as u32, 0];
        words.extend([cam.k[0][0], cam.k[1][1], cam.k[0][2], cam.k[1][2]].map(f32::to_bits));
        for row in &cam.w2c {
            words.extend([row[0], row[1], row[2], 0.0].map(f32::to_bits));
        }
        words.extend([cam.w2c[0][3], cam.w2c[1][3], cam.w2c[2][3], 0.0].map(f32::to_bits));
        let bytes: Vec<u8> = words.iter().flat_map(|x| x.to_le_bytes()).collect();
        let k = b.ctx().kernel("model/stylos_pixels.wgsl", "pixels", &[])?;
        b.dispatch(
            &k,
            &bytes,
            &[
                raw[0],
                raw[1],
                raw[2],
                &self.depth,
                &self.points,
                &self.conf,
                &self.geo_feats,
                &self.colour_feats,
            ],
            Grid::cover(self.plane as u64, 256),
        )?;
        Ok(())
    }
}

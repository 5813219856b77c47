//! The camera head (`STYLOS-MODEL.md` §3.1) and the pose decoding (§3.2): from the last aggregator
//! tap's camera tokens, four modulated refinement iterations of a small transformer trunk, each
//! adding a 9-d pose delta `[t, q (xyzw), fov_h, fov_w]`; then world→camera extrinsics and pixel
//! intrinsics (with the original's `+1e-3` in the FoV → focal conversion).
use stylos_gpu::{Batch, Tensor};
use stylos_nn::Activation;
use stylos_nn::channels::slice_channels;
use stylos_nn::elementwise::{BinaryOp, activate, add, binary};
use stylos_nn::layernorm::layer_norm;

use super::Result;
use super::blocks::{Block, BlockSpec, Linear, Loader, Norm};
use super::config::CameraHeadConfig;

pub struct CameraHead {
    empty_pose: Vec<f32>,
    embed_pose: Linear,
    modulation: Linear,
    token_norm: Norm,
    trunk: Vec<Block>,
    trunk_norm: Norm,
    fc1: Linear,
    fc2: Linear,
    iterations: usize,
    dim: usize,
}

/// The head's pose encodings per iteration.
pub struct PoseIterations {
    /// Raw running sums (what is fed back), `[S, 9]` each.
    pub raw: Vec<Tensor>,
    /// The same with ReLU on the two FoV entries (what the original returns).
    pub activated: Vec<Tensor>,
}

impl CameraHead {
    pub fn load(l: &Loader, cfg: &CameraHeadConfig) -> Result<Self> {
        let p = "camera_head";
        let spec = BlockSpec {
            dim: cfg.dim,
            heads: cfg.num_heads,
            eps: 1e-5,
            qk_norm: false,
        };
        Ok(Self {
            empty_pose: l.values(&format!("{p}.empty_pose_tokens"))?.1,
            embed_pose: Linear::load(l, &format!("{p}.embed_pose"), None, None)?,
            modulation: Linear::load(l, &format!("{p}.poseLN_modulation.1"), None, None)?,
            token_norm: Norm::load(l, &format!("{p}.token_norm"), 1e-5)?,
            trunk: (0..cfg.trunk_depth)
                .map(|i| Block::load(l, &format!("{p}.trunk.{i}"), spec))
                .collect::<Result<_>>()?,
            trunk_norm: Norm::load(l, &format!("{p}.trunk_norm"), 1e-5)?,
            fc1: Linear::load(l, &format!("{p}.pose_branch.fc1"), None, None)?,
            fc2: Linear::load(l, &format!("{p}.pose_branch.fc2"), None, None)?,
            iterations: cfg.num_iterations,
            dim: cfg.dim,
        })
    }

    /// From the last aggregator tap `[S, P, 2C]`.
    pub fn forward(&self, b: &mut Batch, last_tap: &Tensor) -> Result<PoseIterations> {
        let s = last_tap.shape()[0];
        let d = self.dim;
        // Token 0 of every view, as one sequence of S tokens.
        let tokens = slice_channels(b, last_tap, 0, 1)?.reshape(&[1, s, d])?;
        let p0 = self.token_norm.forward(b, &tokens)?;
        let normed = layer_norm(b, &p0, None, 1e-6)?;
        let empty: Vec<f32> = self
            .empty_pose
            .iter()
            .copied()
            .cycle()
            .take(9 * s)
            .collect();
        let empty = Tensor::from_f32(b.ctx(), &[1, s, 9], &empty)?;
        let mut raw: Option<Tensor> = None;
        let mut out = PoseIterations {
            raw: Vec::new(),
            activated: Vec::new(),
        };
        // ReLU on the FoV entries only: y = relu(x)·m + x·(1 − m) with m selecting entries 7, 8.
        let fov_mask = Tensor::from_f32(
            b.ctx(),
            &[9],
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0],
        )?;
        let keep_mask = Tensor::from_f32(
            b.ctx(),
            &[9],
            &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0],
        )?;
        for _ in 0..self.iterations {
            let input = raw.as_ref().unwrap_or(&empty);
            let inp = self.embed_pose.forward(b, input, Activation::None, None)?;
            let inp = activate(b, &inp, Activation::Silu)?;
            let m = self
                .modulation
                .forward(b, &inp, Activation::None, None)?
                .reshape(&[s, 3 * d])?;
            let part = |b: &mut Batch, i: usize| -> Result<Tensor> {
                Ok(slice_channels(b, &m, i * d, (i + 1) * d)?.reshape(&[1, s, d])?)
            };
            let (shift, scale, gate) = (part(b, 0)?, part(b, 1)?, part(b, 2)?);
            // gate · (norm(P0) · (1 + scale) + shift) + P0
            let scaled = binary(b, &normed, &scale, BinaryOp::Mul)?;
            let t = add(b, &normed, &scaled)?;
            let t = add(b, &t, &shift)?;
            let gated = binary(b, &gate, &t, BinaryOp::Mul)?;
            let mut x = add(b, &gated, &p0)?;
            for block in &self.trunk {
                x = block.forward(b, &x, None)?;
            }
            let x = self.trunk_norm.forward(b, &x)?;
            let h = self.fc1.forward(b, &x, Activation::Gelu, None)?;
            let next = self.fc2.forward(b, &h, Activation::None, raw.as_ref())?;
            let relu = activate(b, &next, Activation::Relu)?;
            let fov = binary(b, &relu, &fov_mask, BinaryOp::Mul)?;
            let rest = binary(b, &next, &keep_mask, BinaryOp::Mul)?;
            let activated = add(b, &fov, &rest)?;
            out.raw.push(next.reshape(&[s, 9])?);
            out.activated.push(activated.reshape(&[s, 9])?);
            raw = Some(next);
        }
        Ok(out)
    }
}

/// A view's camera from its pose encoding: world→camera `[R | t]` (OpenCV axes) and pixel
/// intrinsics for an image of `width × height`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictedCamera {
    pub w2c: [[f32; 4]; 3],
    pub k: [[f32; 3]; 3],
}

impl PredictedCamera {
    /// §3.2: the quaternion (xyzw) need not be unit (`2/‖q‖²`, no eps); `fx = (W/2) / (tan(fov_w/2)
    /// + 1e-3)`, `fy` likewise with the height, principal point at the image centre.
    pub fn from_pose(enc: &[f32], width: usize, height: usize) -> Self {
        let [tx, ty, tz, x, y, z, w, fov_h, fov_w] = [0, 1, 2, 3, 4, 5, 6, 7, 8].map(|i| enc[i]);
        let r = quat_xyzw_to_matrix([x, y, z, w], 0.0);
        let t = [tx, ty, tz];
        let w2c = [0, 1, 2].map(|i| [r[i][0], r[i][1], r[i][2], t[i]]);
        let (wf, hf) = (width as f32, height as f32);
        let fx = (wf / 2.0) / ((fov_w / 2.0).tan() + 1e-3);
        let fy = (hf / 2.0) / ((fov_h / 2.0).tan() + 1e-3);
        let k = [[fx, 0.0, wf / 2.0], [0.0, fy, hf / 2.0], [0.0, 0.0, 1.0]];
        Self { w2c, k }
    }

    /// Camera → world as a general 4×4 inverse of `[R | t; 0 0 0 1]` (as the original returns it).
    pub fn c2w(&self) -> [[f32; 4]; 4] {
        let m: [[f64; 4]; 4] = [
            self.w2c[0].map(f64::from),
            self.w2c[1].map(f64::from),
            self.w2c[2].map(f64::from),
            [0.0, 0.0, 0.0, 1.0],
        ];
        invert4(m).map(|row| row.map(|v| v as f32))
    }
}

/// The rotation of a quaternion (x, y, z, w), not necessarily unit, with `2 / (‖q‖² + eps)`: the
/// camera path takes eps 0, the Gaussians' covariances 1e-8 (reference quirk 10).
pub(crate) fn quat_xyzw_to_matrix([x, y, z, w]: [f32; 4], eps: f32) -> [[f32; 3]; 3] {
    let two_s = 2.0 / (x * x + y * y + z * z + w * w + eps);
    [
        [
            1.0 - two_s * (y * y + z * z),
            two_s * (x * y - z * w),
            two_s * (x * z + y * w),
        ],
        [
            two_s * (x * y + z * w),
            1.0 - two_s * (x * x + z * z),
            two_s * (y * z - x * w),
        ],
        [
            two_s * (x * z - y * w),
            two_s * (y * z + x * w),
            1.0 - two_s * (x * x + y * y),
        ],
    ]
}

/// Gauss–Jordan inverse of a 4×4 matrix with partial pivoting (a singular one gives NaNs).
fn invert4(m: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut a = [[0.0; 8]; 4];
    for i in 0..4 {
        a[i][..4].copy_from_slice(&m[i]);
        a[i][4 + i] = 1.0;
    }
    for col in 0..4 {
        let pivot = (col..4)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        let p = a[col][col];
        for v in a[col].iter_mut() {
            *v /= p;
        }
        for row in 0..4 {
            if row != col {
                let f = a[row][col];
                let pivot_row = a[col];
                for (v, pv) in a[row].iter_mut().zip(pivot_row) {
                    *v -= f * pv;
                }
            }
        }
    }
    [0, 1, 2, 3].map(|i| [a[i][4], a[i][5], a[i][6], a[i][7]])
}

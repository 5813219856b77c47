//! The Gaussian scene: on the CPU as [`GaussianScene`], on the GPU as [`GpuGaussians`]
//! (structure-of-arrays tensors, one per attribute).
//!
//! Values are stored *activated*: linear scales, unit quaternions (w, x, y, z), opacities in [0, 1]
//! and SH coefficients coefficient-major with RGB inner (coefficient 0 is the DC term). The PLY codec
//! converts to and from the file's logit / log encoding at the boundary.

use stylos_gpu::{GpuContext, GpuError, Tensor};
use thiserror::Error;

/// The highest spherical-harmonics degree a scene may carry.
pub const MAX_SH_DEGREE: u32 = 3;

/// Number of SH coefficients per colour channel for `degree`: `(degree + 1)²`.
pub const fn sh_coeffs(degree: u32) -> usize {
    ((degree + 1) * (degree + 1)) as usize
}

/// What can be wrong with a scene's arrays or its GPU tensors.
#[derive(Debug, Error)]
pub enum SceneError {
    #[error("SH degree {0} is not supported (0..=3)")]
    ShDegree(u32),
    #[error("{field} has {got} entries, expected {expected} for {n} Gaussians")]
    Length {
        field: &'static str,
        expected: usize,
        got: usize,
        n: usize,
    },
    #[error("{field} of Gaussian {index} is not finite ({value})")]
    NonFinite {
        field: &'static str,
        index: usize,
        value: f32,
    },
    #[error("GPU tensor `{field}` has shape {got:?}, expected {expected:?}")]
    TensorShape {
        field: &'static str,
        expected: Vec<usize>,
        got: Vec<usize>,
    },
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// N Gaussians on the CPU. Fields are public for cheap access; constructors and [`validate`]
/// check the invariants (consistent lengths, finite values, degree ≤ 3).
///
/// [`validate`]: GaussianScene::validate
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GaussianScene {
    /// Centres in world units, `[N][3]`.
    pub means: Vec<[f32; 3]>,
    /// Linear (not log) standard deviations along the local axes, `[N][3]`.
    pub scales: Vec<[f32; 3]>,
    /// Unit quaternions, **w, x, y, z** order, `[N][4]`.
    pub rotations: Vec<[f32; 4]>,
    /// Linear opacities in [0, 1] (not logits), `[N]`.
    pub opacities: Vec<f32>,
    /// SH degree, 0..=3.
    pub sh_degree: u32,
    /// SH coefficients, `[N][(sh_degree + 1)²][3]` flattened over the first two axes: entry
    /// `i * sh_coeffs(sh_degree) + k` is coefficient `k` (0 = DC) of Gaussian `i`, RGB.
    pub sh: Vec<[f32; 3]>,
}

impl GaussianScene {
    /// A scene with no Gaussians.
    pub fn empty(sh_degree: u32) -> Result<Self, SceneError> {
        Self::new(vec![], vec![], vec![], vec![], sh_degree, vec![])
    }

    /// Builds and validates a scene.
    pub fn new(
        means: Vec<[f32; 3]>,
        scales: Vec<[f32; 3]>,
        rotations: Vec<[f32; 4]>,
        opacities: Vec<f32>,
        sh_degree: u32,
        sh: Vec<[f32; 3]>,
    ) -> Result<Self, SceneError> {
        let scene = Self {
            means,
            scales,
            rotations,
            opacities,
            sh_degree,
            sh,
        };
        scene.validate()?;
        Ok(scene)
    }

    pub fn len(&self) -> usize {
        self.means.len()
    }

    pub fn is_empty(&self) -> bool {
        self.means.is_empty()
    }

    /// SH coefficients per channel and Gaussian, `(sh_degree + 1)²`.
    pub fn coeffs_per_gaussian(&self) -> usize {
        sh_coeffs(self.sh_degree)
    }

    /// The SH coefficients of Gaussian `i` (DC first). Panics when `i` is out of range.
    pub fn sh_of(&self, i: usize) -> &[[f32; 3]] {
        let k = self.coeffs_per_gaussian();
        &self.sh[i * k..(i + 1) * k]
    }

    /// Checks that every array has N entries and every value is finite.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.sh_degree > MAX_SH_DEGREE {
            return Err(SceneError::ShDegree(self.sh_degree));
        }
        let n = self.len();
        let k = self.coeffs_per_gaussian();
        check_len("scales", self.scales.len(), n, n)?;
        check_len("rotations", self.rotations.len(), n, n)?;
        check_len("opacities", self.opacities.len(), n, n)?;
        check_len("sh", self.sh.len(), n * k, n)?;
        check_finite("means", self.means.iter().map(|v| v.as_slice()), 1)?;
        check_finite("scales", self.scales.iter().map(|v| v.as_slice()), 1)?;
        check_finite("rotations", self.rotations.iter().map(|v| v.as_slice()), 1)?;
        check_finite("opacities", self.opacities.chunks(1), 1)?;
        check_finite("sh", self.sh.iter().map(|v| v.as_slice()), k)?;
        Ok(())
    }
}

fn check_len(field: &'static str, got: usize, expected: usize, n: usize) -> Result<(), SceneError> {
    if got != expected {
        return Err(SceneError::Length {
            field,
            expected,
            got,
            n,
        });
    }
    Ok(())
}

/// `per` rows belong to one Gaussian (SH has several coefficient rows per Gaussian).
fn check_finite<'a>(
    field: &'static str,
    rows: impl Iterator<Item = &'a [f32]>,
    per: usize,
) -> Result<(), SceneError> {
    for (row, values) in rows.enumerate() {
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(SceneError::NonFinite {
                field,
                index: row / per,
                value,
            });
        }
    }
    Ok(())
}

/// A scene on the GPU as structure-of-arrays f32 tensors: `means [N,3]`, `scales [N,3]` (linear),
/// `rotations [N,4]` (w,x,y,z), `opacities [N]` (linear), `sh [N,(deg+1)²,3]`.
#[derive(Clone, Debug)]
pub struct GpuGaussians {
    means: Tensor,
    scales: Tensor,
    rotations: Tensor,
    opacities: Tensor,
    sh: Tensor,
    sh_degree: u32,
}

impl GpuGaussians {
    /// Validates `scene` and uploads it. An empty scene gives tensors with N = 0.
    pub fn upload(ctx: &GpuContext, scene: &GaussianScene) -> Result<Self, SceneError> {
        scene.validate()?;
        let n = scene.len();
        let k = scene.coeffs_per_gaussian();
        Ok(Self {
            means: Tensor::from_f32(ctx, &[n, 3], scene.means.as_flattened())?,
            scales: Tensor::from_f32(ctx, &[n, 3], scene.scales.as_flattened())?,
            rotations: Tensor::from_f32(ctx, &[n, 4], scene.rotations.as_flattened())?,
            opacities: Tensor::from_f32(ctx, &[n], &scene.opacities)?,
            sh: Tensor::from_f32(ctx, &[n, k, 3], scene.sh.as_flattened())?,
            sh_degree: scene.sh_degree,
        })
    }

    /// Wraps tensors made on the GPU (for example by fusion), checking their shapes and types.
    pub fn from_tensors(
        means: Tensor,
        scales: Tensor,
        rotations: Tensor,
        opacities: Tensor,
        sh: Tensor,
        sh_degree: u32,
    ) -> Result<Self, SceneError> {
        if sh_degree > MAX_SH_DEGREE {
            return Err(SceneError::ShDegree(sh_degree));
        }
        let n = means.shape().first().copied().unwrap_or(0);
        let k = sh_coeffs(sh_degree);
        for (field, t, expected) in [
            ("means", &means, vec![n, 3]),
            ("scales", &scales, vec![n, 3]),
            ("rotations", &rotations, vec![n, 4]),
            ("opacities", &opacities, vec![n]),
            ("sh", &sh, vec![n, k, 3]),
        ] {
            t.expect_dtype(stylos_gpu::DType::F32, field)?;
            if t.shape() != expected.as_slice() {
                return Err(SceneError::TensorShape {
                    field,
                    expected,
                    got: t.shape().to_vec(),
                });
            }
        }
        Ok(Self {
            means,
            scales,
            rotations,
            opacities,
            sh,
            sh_degree,
        })
    }

    /// Reads the scene back in one submission. Values are returned as they are on the GPU (no
    /// finiteness check, so that a kernel's NaN can be inspected).
    pub async fn download_async(&self, ctx: &GpuContext) -> Result<GaussianScene, SceneError> {
        let data = ctx
            .read_all_async(&[
                &self.means,
                &self.scales,
                &self.rotations,
                &self.opacities,
                &self.sh,
            ])
            .await?;
        Ok(self.assemble(data))
    }

    /// Blocking [`GpuGaussians::download_async`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn download(&self, ctx: &GpuContext) -> Result<GaussianScene, SceneError> {
        let data = ctx.read_all(&[
            &self.means,
            &self.scales,
            &self.rotations,
            &self.opacities,
            &self.sh,
        ])?;
        Ok(self.assemble(data))
    }

    fn assemble(&self, data: Vec<Vec<f32>>) -> GaussianScene {
        let mut it = data.into_iter();
        let mut next = || it.next().unwrap_or_default();
        let (means, scales, rotations, opacities, sh) = (next(), next(), next(), next(), next());
        GaussianScene {
            means: rows(&means),
            scales: rows(&scales),
            rotations: rows(&rotations),
            opacities,
            sh_degree: self.sh_degree,
            sh: rows(&sh),
        }
    }

    pub fn len(&self) -> usize {
        self.opacities.numel()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn sh_degree(&self) -> u32 {
        self.sh_degree
    }
    /// `[N, 3]` centres.
    pub fn means(&self) -> &Tensor {
        &self.means
    }
    /// `[N, 3]` linear scales.
    pub fn scales(&self) -> &Tensor {
        &self.scales
    }
    /// `[N, 4]` unit quaternions, w, x, y, z.
    pub fn rotations(&self) -> &Tensor {
        &self.rotations
    }
    /// `[N]` linear opacities.
    pub fn opacities(&self) -> &Tensor {
        &self.opacities
    }
    /// `[N, (deg+1)², 3]` SH coefficients, DC first.
    pub fn sh(&self) -> &Tensor {
        &self.sh
    }
}

/// Regroups a flat array into fixed-size rows (the tensor shapes guarantee whole rows).
fn rows<const W: usize>(flat: &[f32]) -> Vec<[f32; W]> {
    flat.chunks_exact(W)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(sh_degree: u32) -> GaussianScene {
        let k = sh_coeffs(sh_degree);
        GaussianScene {
            means: vec![[1.0, 2.0, 3.0]],
            scales: vec![[0.1, 0.2, 0.3]],
            rotations: vec![[1.0, 0.0, 0.0, 0.0]],
            opacities: vec![0.5],
            sh_degree,
            sh: vec![[0.1, 0.2, 0.3]; k],
        }
    }

    #[test]
    fn validation_catches_lengths_nan_and_degree() {
        assert!(one(3).validate().is_ok());
        assert!(GaussianScene::empty(2).is_ok_and(|s| s.is_empty()));
        let mut s = one(1);
        s.sh.pop();
        assert!(matches!(
            s.validate(),
            Err(SceneError::Length { field: "sh", .. })
        ));
        let mut s = one(0);
        s.opacities.push(1.0);
        assert!(matches!(
            s.validate(),
            Err(SceneError::Length {
                field: "opacities",
                ..
            })
        ));
        let mut s = one(2);
        s.sh[5][1] = f32::NAN;
        let err = s.validate().unwrap_err();
        assert!(
            matches!(
                err,
                SceneError::NonFinite {
                    field: "sh",
                    index: 0,
                    ..
                }
            ),
            "{err}"
        );
        let mut s = one(0);
        s.scales[0][2] = f32::INFINITY;
        assert!(matches!(
            s.validate(),
            Err(SceneError::NonFinite {
                field: "scales",
                ..
            })
        ));
        assert!(matches!(one(4).validate(), Err(SceneError::ShDegree(4))));
    }
}

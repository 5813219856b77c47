//! The embedded default style networks (weights: Apache-2.0, Google Magenta / TensorFlow; see
//! `assets/models/LICENSE-default-style.md`), run in fp32 with their int8 weights dequantized at load:
//!
//! * [`StylePredictor`]: MobileNetV2 1.0 at 256² → a 100-d [`StyleEmbedding`] of any style image;
//! * [`StyleTransformer`]: content image + embedding → stylized image (conditional instance norm whose
//!   γ and β are affine in the embedding), at any size that is a multiple of 4;
//! * [`MultiStyle26`]: content image + a [`StyleMix`] of 26 built-in styles → stylized image.
//!
//! Images are NCHW f32 tensors in `[0, 1]`. The transformer and the 26-style network normalise with
//! per-image statistics, or jointly over the views of one scene ([`NormMode`]), which keeps the
//! colours of all views of a scene consistent.
// Weight errors carry the file, tensor name and shapes a user needs; they are rare.
#![allow(clippy::result_large_err)]

mod cin;
mod embedding;
mod image_io;
mod multistyle;
mod predictor;
mod transformer;
mod weights;

pub use cin::{NormMode, VoxelWeights};
pub use embedding::{StyleCache, StyleEmbedding, StyleMix};
pub use image_io::{RgbImage, crop, pad_to_multiple};
pub use multistyle::MultiStyle26;
pub use predictor::{FEATURE_LAYERS, FeatureLayer, StylePredictor};
pub use transformer::{StyleParams, StyleTransformer};
pub use weights::{EMBEDDED_MULTISTYLE26, EMBEDDED_PREDICTOR, EMBEDDED_TRANSFORMER};

use std::path::PathBuf;

use stylos_gpu::GpuError;
use stylos_nn::weights::WeightsError;
use thiserror::Error;

/// Side of the square image the style predictor takes.
pub const STYLE_SIZE: usize = 256;
/// Length of the arbitrary-style embedding.
pub const EMBEDDING_DIM: usize = 100;
/// Number of built-in styles of [`MultiStyle26`].
pub const BUILTIN_STYLES: usize = 26;
/// The smallest image side the networks accept (as the package they come from).
pub const MIN_SIDE: usize = 32;
/// Instance-norm epsilon of both networks.
pub const CIN_EPS: f32 = 1e-5;

/// A problem running the default style networks; messages name the file or the offending input.
#[derive(Debug, Error)]
pub enum StyleError {
    #[error(transparent)]
    Weights(#[from] WeightsError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("{path}: {problem}")]
    Image { path: PathBuf, problem: String },
    /// A file that could not be read, or is over its size cap.
    #[error(transparent)]
    File(#[from] stylos_fs::FsError),
    #[error("{0}")]
    Input(String),
}

pub type Result<T, E = StyleError> = std::result::Result<T, E>;

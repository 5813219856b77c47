//! The paper's model (Stylos: a VGGT geometry backbone, a style aggregator of CrossBlocks, camera,
//! depth and Gaussian heads; `STYLOS-MODEL.md`). So far: its configuration, resolved from a
//! checkpoint's tensor shapes and `config.json` ([`StylosConfig::resolve`]), the exact tensor schema
//! of a configuration ([`schema()`]), and a strict check of a checkpoint folder against it
//! ([`CheckpointInfo::open`]), reading only the safetensors header; the position embeddings
//! ([`posembed`]) and the DPT heads' residual and fusion blocks ([`dpt`]).
// Errors carry the file and the lists of offending tensors a user needs; they are rare.
#![allow(clippy::result_large_err)]

pub mod blocks;
pub mod camera;
pub mod checkpoint;
pub mod config;
pub mod dpt;
pub mod encoder;
pub mod gaussians;
pub mod posembed;
pub mod schema;

use std::path::PathBuf;

pub use checkpoint::{CheckpointInfo, TensorTable, check};
pub use config::{ConfigOnly, HeadConfig, HeadNorm, HeadResize, StyleOrder, StylosConfig};
pub use schema::{ReleasedDtype, Schema, schema};

use thiserror::Error;

/// How many names each list of a [`StylosError::Mismatch`] message shows.
const SHOWN: usize = 6;

fn listed(what: &str, names: &[String]) -> Option<String> {
    if names.is_empty() {
        return None;
    }
    let mut s = format!(
        "{} {what}: {}",
        names.len(),
        names[..names.len().min(SHOWN)].join(", ")
    );
    if names.len() > SHOWN {
        s.push_str(&format!(", and {} more", names.len() - SHOWN));
    }
    Some(s)
}

/// A problem with a Stylos checkpoint or configuration; messages name the file and the tensors.
#[derive(Debug, Error)]
pub enum StylosError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a safetensors file: {problem}", path.display())]
    Header { path: PathBuf, problem: String },
    #[error("{0}")]
    Config(String),
    #[error(transparent)]
    Gpu(#[from] stylos_gpu::GpuError),
    #[error(transparent)]
    Weights(#[from] stylos_nn::weights::WeightsError),
    #[error("{}: the tensors do not match the model: {}", path.display(), [
        listed("missing", missing),
        listed("unexpected", unexpected),
        listed("with a wrong shape or dtype", misshaped),
    ].into_iter().flatten().collect::<Vec<_>>().join("; "))]
    Mismatch {
        path: PathBuf,
        missing: Vec<String>,
        unexpected: Vec<String>,
        misshaped: Vec<String>,
    },
}

pub type Result<T, E = StylosError> = std::result::Result<T, E>;

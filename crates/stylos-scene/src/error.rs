use std::path::PathBuf;

use stylos_gpu::GpuError;
use stylos_splat::camera::CameraError;
use thiserror::Error;

/// A problem reading, writing or rendering content; messages name the file and the problem.
#[derive(Debug, Error)]
pub enum SceneError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {problem}")]
    Format { path: PathBuf, problem: String },
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Camera(#[from] CameraError),
    // Boxed: PLY errors carry the file, element and property, and are rare.
    #[error(transparent)]
    Ply(Box<stylos_splat::ply::PlyError>),
    #[error(transparent)]
    Splat(#[from] stylos_splat::scene::SceneError),
    #[error(transparent)]
    Output(#[from] stylos_fs::FsError),
    #[error("{0}")]
    Input(String),
}

impl From<stylos_splat::ply::PlyError> for SceneError {
    fn from(e: stylos_splat::ply::PlyError) -> Self {
        Self::Ply(Box::new(e))
    }
}

impl SceneError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn format(path: &std::path::Path, problem: impl Into<String>) -> Self {
        Self::Format {
            path: path.to_path_buf(),
            problem: problem.into(),
        }
    }
}

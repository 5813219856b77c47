use std::path::PathBuf;

use thiserror::Error;

/// Why a file or folder was not written (or a file not read). Every message names the path.
#[derive(Debug, Error)]
pub enum FsError {
    /// A target that could hold the user's own files (`.`, `..`, `/`, the home folder, ...).
    #[error("{path}: refusing to write there ({why}); name a new folder, for example stylos-out")]
    Reserved { path: PathBuf, why: String },
    #[error("{path} already exists (replace it with --overwrite, or choose another output folder)")]
    Exists { path: PathBuf },
    #[error(
        "{path} already exists and is not a Stylos-rs output (no run.json with \"generator\": \"stylos-rs\"), so it is never replaced; choose another output folder"
    )]
    NotOurs { path: PathBuf },
    #[error("cannot create {path}: {source}")]
    Create {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file over the size its reader accepts.
    #[error("{path}: {len} bytes, over the limit of {cap}")]
    TooLarge { path: PathBuf, len: u64, cap: u64 },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl FsError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn reserved(path: &std::path::Path, why: impl Into<String>) -> Self {
        Self::Reserved {
            path: path.to_path_buf(),
            why: why.into(),
        }
    }
}

pub type Result<T, E = FsError> = std::result::Result<T, E>;

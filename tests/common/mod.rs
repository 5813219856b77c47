//! Finding the external ground truth (`$STYLOS_REFERENCE`, default `../shared/reference`).
#![allow(dead_code)]
use std::path::{Path, PathBuf};

/// The folder `kind` under the reference root, or `None` (after one line saying why) when it is
/// absent; with `STYLOS_REQUIRE_REFERENCE=1` that is a failure instead (see `reference_path`).
pub fn reference_dir(kind: &str) -> Option<PathBuf> {
    let dir = stylos::nn::testing::reference_path(kind)?;
    let has_files = std::fs::read_dir(&dir)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    assert!(has_files, "the reference folder {} is empty", dir.display());
    Some(dir)
}

/// Every file in `dir` ending in `ext`, sorted.
pub fn files_with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == ext))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

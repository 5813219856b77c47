//! Finding the external ground truth (`$STYLOS_REFERENCE`, default `../shared/reference`).
#![allow(dead_code)]
use std::path::PathBuf;

/// The folder `kind` under the reference root, or `None` (after one line saying why) when the root
/// is absent. With `STYLOS_REQUIRE_REFERENCE=1` an absent or empty folder is a failure instead.
pub fn reference_dir(kind: &str) -> Option<PathBuf> {
    let root = std::env::var_os("STYLOS_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/reference"));
    let dir = root.join(kind);
    let required = std::env::var("STYLOS_REQUIRE_REFERENCE").is_ok_and(|v| v == "1");
    let has_files = std::fs::read_dir(&dir).map(|mut d| d.next().is_some()).unwrap_or(false);
    if !has_files {
        assert!(!required, "STYLOS_REQUIRE_REFERENCE=1 but {} is missing or empty", dir.display());
        println!("skipping: no reference data at {} (set STYLOS_REFERENCE)", dir.display());
        return None;
    }
    Some(dir)
}

/// Every file in `dir` ending in `ext`, sorted.
pub fn files_with_ext(dir: &std::path::Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == ext)).collect())
        .unwrap_or_default();
    v.sort();
    v
}

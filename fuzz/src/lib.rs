//! What the fuzz targets share: a scratch folder per process, and inputs split into parts.
use std::path::{Path, PathBuf};

/// Separates the parts of an input that become several files (for example `cameras.json`, a PNG
/// and an EXR of an RGB-D folder).
pub const SPLIT: &[u8] = b"--STYLOS-PART--";

/// The parts of `data` between [`SPLIT`]s (always `n`, the missing ones empty).
pub fn parts(data: &[u8], n: usize) -> Vec<&[u8]> {
    let mut out = Vec::with_capacity(n);
    let mut rest = data;
    while out.len() + 1 < n {
        match rest.windows(SPLIT.len()).position(|w| w == SPLIT) {
            Some(i) => {
                out.push(&rest[..i]);
                rest = &rest[i + SPLIT.len()..];
            }
            None => break,
        }
    }
    out.push(rest);
    out.resize(n, &[]);
    out
}

/// A folder of this process's own under the temporary folder, emptied on each call.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stylos-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// Writes `bytes` to `dir/name`, creating sub-folders.
pub fn put(dir: &Path, name: &str, bytes: &[u8]) {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).expect("a scratch sub-folder");
    }
    std::fs::write(path, bytes).expect("a scratch file");
}

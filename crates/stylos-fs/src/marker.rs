//! The mark of a Stylos-rs output folder: a `run.json` whose `"generator"` is `"stylos-rs"`.
//! Only a folder that carries it is ever replaced or written into by a later run.
use std::io::Read;
use std::path::Path;

/// The file that marks an output folder (and describes the run that wrote it).
pub const FILE: &str = "run.json";
/// The value of its `"generator"` field.
pub const GENERATOR: &str = "stylos-rs";
/// A marker larger than this is not ours (ours are a few kilobytes).
const MAX_MARKER_BYTES: u64 = 16 << 20;

/// The fields every marker starts with: the generator, the tool and its version.
pub fn fields(tool: &str) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    m.insert("generator".into(), GENERATOR.into());
    m.insert("tool".into(), tool.into());
    m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    m
}

/// Whether `folder` holds a `run.json` that says Stylos-rs wrote it.
pub fn is_ours(folder: &Path) -> bool {
    let Ok(file) = std::fs::File::open(folder.join(FILE)) else {
        return false;
    };
    let mut text = String::new();
    if file
        .take(MAX_MARKER_BYTES)
        .read_to_string(&mut text)
        .is_err()
    {
        return false;
    }
    serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("generator")?.as_str().map(|g| g == GENERATOR))
        .unwrap_or(false)
}

//! Saving exports: natively into the export folder (through a temporary name, then renamed), in the
//! browser as a download.

/// Saves `bytes` as `name` (which may contain one sub-folder, as `orbit/0001.png`).
#[cfg(not(target_arch = "wasm32"))]
pub fn save(dir: &str, name: &str, bytes: &[u8]) -> Result<(), String> {
    let path = std::path::Path::new(dir).join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    stylos::export::write_atomic(&path, bytes).map_err(|e| e.to_string())?;
    log::info!("wrote {}", path.display());
    Ok(())
}

/// Saves `bytes` as `name` (offered as a download; the folder is ignored).
#[cfg(target_arch = "wasm32")]
pub fn save(_dir: &str, name: &str, bytes: &[u8]) -> Result<(), String> {
    crate::web::download(&name.replace('/', "_"), bytes)
}

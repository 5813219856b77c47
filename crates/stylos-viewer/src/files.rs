//! Saving exports: natively into the export folder (through a temporary name, then renamed), in the
//! browser as a download.

/// Saves `bytes` as `name` (which may contain one sub-folder, as `orbit/0001.png`) in the export
/// folder `dir`. The folder must be new, empty or an earlier Stylos-rs export folder (its
/// `run.json` says so): `.`, the home folder or a folder of the user's are refused
/// (`stylos::fs::ExportFolder`).
#[cfg(not(target_arch = "wasm32"))]
pub fn save(dir: &str, name: &str, bytes: &[u8]) -> Result<(), String> {
    let dir = stylos::fs::ExportFolder::open(std::path::Path::new(dir), "stylos-viewer")
        .map_err(|e| e.to_string())?;
    let path = dir.join(name);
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

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    #[test]
    fn exports_go_only_into_a_folder_of_ours() {
        let root = std::env::temp_dir().join(format!("stylos-viewer-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let theirs = root.join("theirs");
        std::fs::create_dir_all(&theirs).unwrap();
        std::fs::write(theirs.join("keep.txt"), "mine").unwrap();
        let ours = root.join("exports");
        super::save(&ours.display().to_string(), "orbit/0000.png", b"png").unwrap();
        super::save(&ours.display().to_string(), "scene.ply", b"ply").unwrap();
        assert!(ours.join("orbit/0000.png").exists() && ours.join("run.json").exists());
        for refused in [".", "..", "/", theirs.to_str().unwrap()] {
            let e = super::save(refused, "scene.ply", b"ply").unwrap_err();
            assert!(
                e.contains("refusing") || e.contains("not a Stylos-rs output"),
                "{e}"
            );
        }
        assert_eq!(
            std::fs::read_to_string(theirs.join("keep.txt")).unwrap(),
            "mine"
        );
        assert!(!theirs.join("scene.ply").exists());
        std::fs::remove_dir_all(&root).ok();
    }
}

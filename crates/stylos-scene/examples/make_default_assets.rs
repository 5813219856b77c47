//! Writes the default scene and style images into `assets/` (run from anywhere):
//! `cargo run -p stylos-scene --example make_default_assets`.
use std::path::Path;

use stylos_scene::default_assets::{SCENE_NAME, STYLE_NAMES, scene_glb, style_images};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    stylos_fs::interrupt::install();
    let write = |rel: String, bytes: &[u8]| -> Result<(), Box<dyn std::error::Error>> {
        let path = assets.join(&rel);
        std::fs::create_dir_all(path.parent().unwrap_or(&assets))?;
        stylos_fs::write_atomic(&path, bytes)?;
        println!("wrote assets/{rel} ({} bytes)", bytes.len());
        Ok(())
    };
    write(format!("scenes/{SCENE_NAME}"), &scene_glb())?;
    for (name, bytes) in STYLE_NAMES.iter().zip(style_images()) {
        write(format!("styles/{name}"), &bytes)?;
    }
    Ok(())
}

//! glTF and GLB, with external URIs resolved in a model folder that holds one buffer and one
//! image, beside a file outside it that must never be read.
#![no_main]
use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fn folder() -> &'static PathBuf {
    static FOLDER: OnceLock<PathBuf> = OnceLock::new();
    FOLDER.get_or_init(|| {
        let root = stylos_fuzz::scratch("gltf");
        stylos_fuzz::put(&root, "outside.bin", &[7u8; 64]);
        let model = root.join("model");
        stylos_fuzz::put(&model, "buffer.bin", &[0u8; 256]);
        let tex = stylos_scene::Rgb8::new(2, 2, vec![200; 12]).expect("a 2×2 image");
        stylos_scene::rgbd::write_rgb(&model.join("tex.png"), &tex).expect("a PNG");
        model
    })
}

fuzz_target!(|data: &[u8]| {
    let _ = stylos_scene::gltf_scene::load_bytes(std::path::Path::new("fuzz.glb"), data, folder());
});

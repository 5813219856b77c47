//! EXR depth maps (`depth/<name>.exr` of RGB-D folders).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = stylos_scene::rgbd::read_depth_bytes(std::path::Path::new("depth.exr"), data);
});

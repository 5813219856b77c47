//! RGB-D folders: `cameras.json`, `rgb/0000.png` and `depth/0000.exr` from one input, read as
//! `render --content FOLDER` reads them; and `cameras.json` on its own.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let [cameras, rgb, depth] = stylos_fuzz::parts(data, 3)[..] else {
        unreachable!()
    };
    let _ = stylos_scene::cameras::parse(std::path::Path::new("cameras.json"), cameras);
    let dir = stylos_fuzz::scratch("rgbd");
    stylos_fuzz::put(&dir, "cameras.json", cameras);
    stylos_fuzz::put(&dir, "rgb/0000.png", rgb);
    if !depth.is_empty() {
        stylos_fuzz::put(&dir, "depth/0000.exr", depth);
    }
    let _ = stylos_scene::rgbd::read(&dir);
});

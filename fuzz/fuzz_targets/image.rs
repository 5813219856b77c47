//! Photos (EXIF orientation applied, then sized for the Stylos network) and style images (as the
//! style predictor takes them).
#![no_main]
use libfuzzer_sys::fuzz_target;
use stylos_model::default_style::RgbImage;
use stylos_scene::photos::{self, Fit};

fuzz_target!(|data: &[u8]| {
    if let Ok(photo) = photos::decode(std::path::Path::new("photo.jpg"), data) {
        // Sizing is part of loading a photo; small targets keep each run short.
        let _ = photos::fit(
            &photo,
            Fit::Crop {
                width: 28,
                height: 28,
            },
        );
    }
    if let Ok(style) = RgbImage::decode(data) {
        let _ = style.style_input();
    }
});

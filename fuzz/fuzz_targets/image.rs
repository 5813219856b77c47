//! Photos (EXIF orientation applied, then sized for the Stylos network) and style images (as the
//! style predictor takes them).
#![no_main]
use libfuzzer_sys::fuzz_target;
use stylos_model::default_style::RgbImage;
use stylos_scene::photos::{self, Fit};

/// Images whose header declares more pixels than this are skipped: decoding and sizing one near
/// the 64-Mpx cap is seconds of real work (a test covers the cap itself).
const MAX_FUZZED_PIXELS: u64 = 1 << 22;

fuzz_target!(|data: &[u8]| {
    let declared = image::ImageReader::new(std::io::Cursor::new(data))
        .with_guessed_format()
        .ok()
        .and_then(|r| r.into_dimensions().ok());
    if declared.is_some_and(|(w, h)| w as u64 * h as u64 > MAX_FUZZED_PIXELS) {
        return;
    }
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

//! Folders of unposed photos (JPEG or PNG) for the Stylos network: EXIF orientation applied, alpha
//! dropped to RGB, and the network's preprocessing (STYLOS-MODEL.md §1.1): the short side resized to
//! 448 with bicubic filtering and a centred 448×448 crop, or, keeping the aspect ratio, a size whose
//! sides are multiples of the 14-pixel patch.
use std::path::{Path, PathBuf};

use image::imageops::FilterType;

use crate::{ContentView, Result, Rgb8, SceneError};

pub mod exif;

/// The network's input side and patch size.
pub const SIDE: u32 = 448;
pub const PATCH: u32 = 14;
/// Photos whose long side is more than this many times the short one are refused (a capture's
/// photos are at most panoramas, 2:1).
pub const MAX_ASPECT: u64 = 16;
/// Photo files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Loads one photo upright (EXIF orientation applied) as 8-bit RGB.
pub fn load(path: &Path) -> Result<Rgb8> {
    decode(path, &stylos_fs::read_capped(path, MAX_FILE_BYTES)?)
}

/// Decodes one photo's bytes upright (EXIF orientation applied) as 8-bit RGB; images over
/// [`stylos_fs::MAX_IMAGE_PIXELS`] are refused from their header, before decoding. `path` names
/// the photo in messages.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Rgb8> {
    let rgb = stylos_fs::decode_image(bytes, true)
        .map_err(|e| SceneError::format(path, e.to_string()))?
        .to_rgb8();
    Rgb8::new(rgb.width(), rgb.height(), rgb.into_raw())
}

/// The photos of a folder (`.jpg`, `.jpeg`, `.png`, any case), in file-name order.
pub fn list(folder: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(folder).map_err(|e| SceneError::io(folder, e))?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.is_file()
                && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    matches!(e.to_ascii_lowercase().as_str(), "jpg" | "jpeg" | "png")
                })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(SceneError::format(
            folder,
            "no JPEG or PNG photos in the folder",
        ));
    }
    Ok(files)
}

/// How photos are sized for the network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Fit {
    /// Short side to 448 (bicubic), then the centred 448×448 crop: what the original code does.
    #[default]
    Square,
    /// Width 448 and the height that keeps the aspect ratio, rounded to a multiple of 14 (bicubic).
    Aspect,
    /// Scaled (bicubic) to cover `width × height`, then the centred crop of that size.
    Crop { width: u32, height: u32 },
}

/// A photo sized for the network. A photo so elongated that the intermediate image would exceed
/// [`stylos_fs::MAX_IMAGE_PIXELS`] is refused.
pub fn fit(img: &Rgb8, fit: Fit) -> Result<Rgb8> {
    let src = image::RgbImage::from_raw(img.width, img.height, img.data.clone())
        .ok_or_else(|| SceneError::Input("image size and data disagree".into()))?;
    let (long, short) = (img.width.max(img.height), img.width.min(img.height));
    if long as u64 > MAX_ASPECT * short as u64 {
        return Err(SceneError::Input(format!(
            "a {}×{} photo is too elongated to be sized for the network (at most {MAX_ASPECT}:1)",
            img.width, img.height
        )));
    }
    let resize = |w: u32, h: u32| {
        if w as u64 * h as u64 > stylos_fs::MAX_IMAGE_PIXELS {
            return Err(SceneError::Input(format!(
                "a {}×{} photo is too elongated to be sized for the network",
                img.width, img.height
            )));
        }
        Ok(image::imageops::resize(&src, w, h, FilterType::CatmullRom))
    };
    let out = match fit {
        Fit::Square => {
            // The long side as the original code computes it: int(long · 448 / short).
            let scale =
                |v: u32| ((v as u64 * SIDE as u64) / short as u64).min(u32::MAX as u64) as u32;
            let (w, h) = (scale(img.width).max(SIDE), scale(img.height).max(SIDE));
            let resized = resize(w, h)?;
            let (left, top) = ((w - SIDE) / 2, (h - SIDE) / 2);
            image::imageops::crop_imm(&resized, left, top, SIDE, SIDE).to_image()
        }
        Fit::Crop { width, height } => {
            if width == 0 || height == 0 {
                return Err(SceneError::Input(format!(
                    "photos cannot be fitted to {width}×{height}"
                )));
            }
            let scale = (width as f64 / img.width as f64).max(height as f64 / img.height as f64);
            let side = |v: u32, min: u32| ((v as f64 * scale).round() as u32).max(min);
            let (w, h) = (side(img.width, width), side(img.height, height));
            let resized = resize(w, h)?;
            let (left, top) = ((w - width) / 2, (h - height) / 2);
            image::imageops::crop_imm(&resized, left, top, width, height).to_image()
        }
        Fit::Aspect => {
            let h = ((img.height as f64 * SIDE as f64 / img.width as f64 / PATCH as f64).round()
                as u32)
                .max(1)
                * PATCH;
            resize(SIDE, h)?
        }
    };
    Rgb8::new(out.width(), out.height(), out.into_raw())
}

/// Every photo of a folder as a content view (no depth, no camera), sized with `fit`.
pub fn read_folder(folder: &Path, how: Fit) -> Result<Vec<ContentView>> {
    list(folder)?
        .iter()
        .map(|p| {
            Ok(ContentView {
                rgb: fit(&load(p)?, how)?,
                depth: None,
                camera: None,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> Rgb8 {
        let data = (0..w * h)
            .flat_map(|i| [(i % w) as u8, (i / w) as u8, 128])
            .collect();
        Rgb8::new(w, h, data).unwrap()
    }

    #[test]
    fn square_and_aspect_fits() {
        let s = fit(&gradient(200, 100), Fit::Square).unwrap();
        assert_eq!((s.width, s.height), (448, 448));
        let a = fit(&gradient(200, 100), Fit::Aspect).unwrap();
        assert_eq!((a.width, a.height), (448, 224));
        for (w, h) in [(224, 224), (112, 84), (14, 28)] {
            let c = fit(
                &gradient(200, 100),
                Fit::Crop {
                    width: w,
                    height: h,
                },
            )
            .unwrap();
            assert_eq!((c.width, c.height), (w, h));
        }
        assert!(
            fit(
                &gradient(20, 10),
                Fit::Crop {
                    width: 0,
                    height: 4
                }
            )
            .is_err()
        );
        let a = fit(&gradient(100, 301), Fit::Aspect).unwrap();
        assert_eq!((a.width, a.height % 14), (448, 0));
        // The centre crop of a wide image keeps its middle: the red channel (x) is centred.
        let mid = s.data[3 * (224 * 448 + 224)];
        assert!((90..=110).contains(&mid), "{mid}");
    }

    /// A JPEG with an EXIF APP1 segment whose orientation tag is `orientation`.
    fn jpeg_with_orientation(img: &Rgb8, orientation: u16) -> Vec<u8> {
        let rgb = image::RgbImage::from_raw(img.width, img.height, img.data.clone()).unwrap();
        let mut jpeg = Vec::new();
        rgb.write_to(
            &mut std::io::Cursor::new(&mut jpeg),
            image::ImageFormat::Jpeg,
        )
        .unwrap();
        super::exif::with_exif(&jpeg, &super::exif::orientation_tiff(orientation))
    }

    #[test]
    fn exif_orientation_is_applied() {
        let dir = std::env::temp_dir().join(format!("stylos-exif-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("rotated.jpg");
        // Orientation 6: the stored image is shown rotated 90° clockwise, so 40×30 reads as 30×40.
        std::fs::write(&path, jpeg_with_orientation(&gradient(40, 30), 6)).unwrap();
        let img = load(&path).unwrap();
        assert_eq!((img.width, img.height), (30, 40));
        std::fs::write(&path, jpeg_with_orientation(&gradient(40, 30), 1)).unwrap();
        let img = load(&path).unwrap();
        assert_eq!((img.width, img.height), (40, 30));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn folders_list_photos_and_refuse_empty_or_bad_ones() {
        let dir = std::env::temp_dir().join(format!("stylos-photos-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(list(&dir).is_err());
        let img = image::RgbImage::from_raw(40, 30, gradient(40, 30).data).unwrap();
        img.save(dir.join("b.PNG")).unwrap();
        img.save(dir.join("a.jpg")).unwrap();
        std::fs::write(dir.join("notes.txt"), "x").unwrap();
        let files = list(&dir).unwrap();
        assert_eq!(files.len(), 2);
        assert!(files[0].ends_with("a.jpg"));
        let views = read_folder(&dir, Fit::Aspect).unwrap();
        assert_eq!((views[1].width(), views[1].height()), (448, 336));
        std::fs::write(dir.join("c.png"), b"not a png").unwrap();
        let e = read_folder(&dir, Fit::Square).unwrap_err().to_string();
        assert!(
            e.contains("c.png") && e.contains("not a readable image"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}

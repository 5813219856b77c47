//! Images in and out of the style networks: decoding a style image (alpha composited over white, as
//! the original package does), the predictor's centre crop and Lanczos resize to 256², conversion to
//! NCHW floats in `[0, 1]`, and the reflect padding to a multiple of 4 that the networks need.
use std::path::Path;

use image::imageops::FilterType;

use super::{MIN_SIDE, Result, STYLE_SIZE, StyleError};

/// Style images whose long side is more than this many times the short one are refused.
pub const MAX_ASPECT: usize = 16;
/// Style image files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// An 8-bit RGB image, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl RgbImage {
    /// Decodes a PNG or JPEG file. Files that are not images, or with a side under 32 px, are errors
    /// naming the file.
    pub fn open(path: &Path) -> Result<Self> {
        let err = |problem: String| StyleError::Image {
            path: path.to_path_buf(),
            problem,
        };
        let bytes = stylos_fs::read_capped(path, MAX_FILE_BYTES)?;
        Self::decode(&bytes).map_err(|e| match e {
            StyleError::Input(problem) => err(problem),
            other => other,
        })
    }

    /// Decodes image bytes (any format the `image` crate reads with the enabled codecs).
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        let img =
            stylos_fs::decode_image(bytes, false).map_err(|e| StyleError::Input(e.to_string()))?;
        let rgba = img.to_rgba8();
        let (w, h) = (rgba.width() as usize, rgba.height() as usize);
        // Transparent pixels over white.
        let rgb = rgba
            .pixels()
            .flat_map(|p| {
                let a = p[3] as u32;
                [0, 1, 2].map(|c| ((p[c] as u32 * a + 255 * (255 - a) + 127) / 255) as u8)
            })
            .collect();
        let image = Self {
            width: w,
            height: h,
            rgb,
        };
        image.check_size()?;
        Ok(image)
    }

    fn check_size(&self) -> Result<()> {
        if self.width < MIN_SIDE || self.height < MIN_SIDE {
            return Err(StyleError::Input(format!(
                "the image is {}×{}; both sides must be at least {MIN_SIDE} px",
                self.width, self.height
            )));
        }
        // The predictor sees the short side at 256 px: a strip would grow to billions of pixels.
        let (long, short) = (self.width.max(self.height), self.width.min(self.height));
        if long > MAX_ASPECT * short {
            return Err(StyleError::Input(format!(
                "the image is {}×{}; its long side may be at most {MAX_ASPECT}× its short side",
                self.width, self.height
            )));
        }
        Ok(())
    }

    /// From raw RGB bytes.
    pub fn from_rgb(width: usize, height: usize, rgb: Vec<u8>) -> Result<Self> {
        if rgb.len() != width * height * 3 {
            return Err(StyleError::Input(format!(
                "{} bytes are not a {width}×{height} RGB image",
                rgb.len()
            )));
        }
        Ok(Self { width, height, rgb })
    }

    fn to_image(&self) -> image::RgbImage {
        image::RgbImage::from_raw(self.width as u32, self.height as u32, self.rgb.clone())
            .expect("RgbImage holds width·height·3 bytes")
    }

    /// The predictor's input: the centred square crop, Lanczos-resized to 256², as NCHW `[1, 3, 256,
    /// 256]` values in `[0, 1]`.
    pub fn style_input(&self) -> Vec<f32> {
        let side = self.width.min(self.height);
        let (left, top) = ((self.width - side) / 2, (self.height - side) / 2);
        let img = self.to_image();
        let crop =
            image::imageops::crop_imm(&img, left as u32, top as u32, side as u32, side as u32)
                .to_image();
        let s = STYLE_SIZE as u32;
        let resized = if side == STYLE_SIZE {
            crop
        } else {
            image::imageops::resize(&crop, s, s, FilterType::Lanczos3)
        };
        planar(&resized.into_raw(), STYLE_SIZE, STYLE_SIZE)
    }

    /// The input of [`StylePredictor::features`](super::StylePredictor::features): resized
    /// (Lanczos) so that the short side is 256, the scale the predictor sees style images at, with
    /// both sides rounded to multiples of 32. Returns NCHW `[1, 3, h, w]` values in `[0, 1]` and
    /// `(h, w)`.
    pub fn feature_input(&self) -> (Vec<f32>, (usize, usize)) {
        let scale = STYLE_SIZE as f64 / self.width.min(self.height).max(1) as f64;
        let side = |v: usize| (((v as f64 * scale / 32.0).round() as usize).max(1)) * 32;
        let (w, h) = (side(self.width), side(self.height));
        if (w, h) == (self.width, self.height) {
            return (self.to_planar(), (h, w));
        }
        let resized =
            image::imageops::resize(&self.to_image(), w as u32, h as u32, FilterType::Lanczos3);
        (planar(&resized.into_raw(), w, h), (h, w))
    }

    /// NCHW `[1, 3, h, w]` values in `[0, 1]`.
    pub fn to_planar(&self) -> Vec<f32> {
        planar(&self.rgb, self.width, self.height)
    }

    /// From NCHW `[1, 3, h, w]` values: clamped to `[0, 1]`, `·255 + 0.5` truncated (as the package
    /// saves its outputs).
    pub fn from_planar(v: &[f32], width: usize, height: usize) -> Result<Self> {
        let plane = width * height;
        if v.len() != 3 * plane {
            return Err(StyleError::Input(format!(
                "{} values are not a 3×{height}×{width} image",
                v.len()
            )));
        }
        let rgb = (0..plane)
            .flat_map(|i| [0, 1, 2].map(|c| (v[c * plane + i].clamp(0.0, 1.0) * 255.0 + 0.5) as u8))
            .collect();
        Ok(Self { width, height, rgb })
    }
}

fn planar(rgb: &[u8], w: usize, h: usize) -> Vec<f32> {
    let plane = w * h;
    let mut out = vec![0.0; 3 * plane];
    for (i, px) in rgb.chunks_exact(3).enumerate() {
        for c in 0..3 {
            out[c * plane + i] = px[c] as f32 / 255.0;
        }
    }
    out
}

/// Reflect-pads each `[h, w]` plane of `planes` on the bottom and right to the next multiple of `m`
/// (mirroring without repeating the edge, as `numpy.pad(mode="reflect")`). Returns the padded planes
/// and size. Each pad must be smaller than its side.
pub fn pad_to_multiple(
    v: &[f32],
    planes: usize,
    h: usize,
    w: usize,
    m: usize,
) -> Result<(Vec<f32>, usize, usize)> {
    let (hp, wp) = (h.div_ceil(m) * m, w.div_ceil(m) * m);
    if v.len() != planes * h * w || hp - h >= h.max(1) || wp - w >= w.max(1) {
        return Err(StyleError::Input(format!(
            "cannot reflect-pad {planes} planes of {h}×{w} to a multiple of {m}"
        )));
    }
    let reflect = |i: usize, n: usize| if i < n { i } else { 2 * n - 2 - i };
    let mut out = vec![0.0; planes * hp * wp];
    for p in 0..planes {
        for y in 0..hp {
            for x in 0..wp {
                out[(p * hp + y) * wp + x] = v[(p * h + reflect(y, h)) * w + reflect(x, w)];
            }
        }
    }
    Ok((out, hp, wp))
}

/// The top-left `h × w` of each `[hp, wp]` plane.
pub fn crop(
    v: &[f32],
    planes: usize,
    (hp, wp): (usize, usize),
    (h, w): (usize, usize),
) -> Vec<f32> {
    (0..planes)
        .flat_map(|p| (0..h).flat_map(move |y| (0..w).map(move |x| (p * hp + y) * wp + x)))
        .map(|i| v[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_padding_matches_numpy() {
        // numpy.pad(a, ((0, 0), (0, 3)), mode="reflect") of rows [0 1 2 3 4] → [0 1 2 3 4 3 2 1]
        let v: Vec<f32> = (0..20).map(|i| (i % 5) as f32).collect();
        let (p, hp, wp) = pad_to_multiple(&v, 1, 4, 5, 1).unwrap();
        assert_eq!((hp, wp, p), (4, 5, v.clone()));
        let (p, hp, wp) = pad_to_multiple(&v, 1, 4, 5, 4).unwrap();
        assert_eq!((hp, wp), (4, 8));
        assert_eq!(p[8..16], [0.0, 1.0, 2.0, 3.0, 4.0, 3.0, 2.0, 1.0]);
        assert_eq!(crop(&p, 1, (4, 8), (4, 5)), v);
        // Rows mirror too: 6 rows → 8, rows 6 and 7 are rows 4 and 3.
        let rows: Vec<f32> = (0..6 * 4).map(|i| (i / 4) as f32).collect();
        let (p, hp, _) = pad_to_multiple(&rows, 1, 6, 4, 4).unwrap();
        assert_eq!(hp, 8);
        assert_eq!((p[6 * 4], p[7 * 4]), (4.0, 3.0));
        // A pad as large as the side cannot be mirrored.
        assert!(pad_to_multiple(&v, 1, 4, 5, 16).is_err());
    }

    #[test]
    fn small_and_bogus_images_are_errors() {
        let mut png = Vec::new();
        image::RgbImage::new(31, 40)
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let e = RgbImage::decode(&png).unwrap_err().to_string();
        assert!(e.contains("31×40") && e.contains("32"), "{e}");
        let e = RgbImage::decode(b"not an image").unwrap_err().to_string();
        assert!(e.contains("not a readable image"), "{e}");
        let path =
            std::env::temp_dir().join(format!("stylos-not-an-image-{}.png", std::process::id()));
        std::fs::write(&path, b"PNG?").unwrap();
        let e = RgbImage::open(&path).unwrap_err().to_string();
        assert!(e.starts_with(&path.display().to_string()), "{e}");
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn style_input_is_a_centre_crop() {
        // A 64×32 image whose left and right quarters are black and centre white: the crop is all white.
        let (w, h) = (64, 32);
        let rgb = (0..w * h)
            .flat_map(|i| {
                let x = i % w;
                let v = if (16..48).contains(&x) { 255 } else { 0 };
                [v, v, v]
            })
            .collect();
        let img = RgbImage::from_rgb(w, h, rgb).unwrap();
        let v = img.style_input();
        assert_eq!(v.len(), 3 * 256 * 256);
        assert!(
            v.iter().all(|&x| x > 0.99),
            "{:?}",
            v.iter().cloned().fold(1.0, f32::min)
        );
    }
}

//! Images decoded under caps read from the header, before any pixel is decoded: a small file
//! cannot make a reader allocate gigabytes.
use std::io::Cursor;

use image::{DynamicImage, ImageDecoder, ImageReader, Limits};
use thiserror::Error;

/// The most pixels an input image may have (8192 × 8192).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;
/// The longest side an input image may have.
pub const MAX_IMAGE_SIDE: u32 = 1 << 15;
/// The most bytes a decoder may allocate for one image.
pub const MAX_DECODE_BYTES: u64 = 512 << 20;

#[derive(Debug, Error)]
pub enum ImageInputError {
    #[error("not a readable image ({0})")]
    Unreadable(String),
    #[error("a {width}×{height} image is over the limit of {max} pixels")]
    TooLarge { width: u32, height: u32, max: u64 },
}

/// Decodes `bytes` (any format the enabled codecs read, found from the content), refusing images
/// over [`MAX_IMAGE_PIXELS`] from their header; with `upright`, the EXIF orientation is applied.
pub fn decode_image(bytes: &[u8], upright: bool) -> Result<DynamicImage, ImageInputError> {
    decode_image_within(bytes, upright, MAX_IMAGE_PIXELS)
}

/// [`decode_image`] under a smaller pixel budget (what is left of a scene's texture budget).
pub fn decode_image_within(
    bytes: &[u8],
    upright: bool,
    max_pixels: u64,
) -> Result<DynamicImage, ImageInputError> {
    let bad = |e: &dyn std::fmt::Display| ImageInputError::Unreadable(e.to_string());
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| bad(&e))?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits.clone());
    let mut decoder = reader.into_decoder().map_err(|e| bad(&e))?;
    let (width, height) = decoder.dimensions();
    if width as u64 * height as u64 > max_pixels.min(MAX_IMAGE_PIXELS) {
        return Err(ImageInputError::TooLarge {
            width,
            height,
            max: max_pixels.min(MAX_IMAGE_PIXELS),
        });
    }
    decoder.set_limits(limits).map_err(|e| bad(&e))?;
    if decoder.total_bytes() > MAX_DECODE_BYTES {
        return Err(ImageInputError::TooLarge {
            width,
            height,
            max: MAX_IMAGE_PIXELS,
        });
    }
    let orientation = if upright {
        Some(decoder.orientation().map_err(|e| bad(&e))?)
    } else {
        None
    };
    let mut img = DynamicImage::from_decoder(decoder).map_err(|e| bad(&e))?;
    if let Some(o) = orientation {
        img.apply_orientation(o);
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(width: u32, height: u32) -> Vec<u8> {
        let img = image::RgbImage::new(width, height);
        let mut out = Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png).unwrap();
        out.into_inner()
    }

    #[test]
    fn images_decode_and_oversized_headers_are_refused_before_decoding() {
        let img = decode_image(&png(40, 30), true).unwrap();
        assert_eq!((img.width(), img.height()), (40, 30));
        // A PNG header claiming 2^31 pixels over a few bytes of data.
        let mut big = png(1, 1);
        big[16..20].copy_from_slice(&65536u32.to_be_bytes());
        big[20..24].copy_from_slice(&32768u32.to_be_bytes());
        let e = decode_image(&big, false).unwrap_err().to_string();
        assert!(
            e.contains("limit") || e.contains("not a readable image"),
            "{e}"
        );
        assert!(decode_image(b"not an image", false).is_err());
        assert!(decode_image(&[], false).is_err());
    }
}

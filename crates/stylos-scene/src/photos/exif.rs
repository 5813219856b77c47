//! EXIF blocks written into JPEG files: for tests and fuzz seeds of the photo reader, which must
//! apply a photo's orientation and survive a broken block.

/// A little-endian TIFF header with one IFD entry: Orientation (0x0112) = `orientation`.
pub fn orientation_tiff(orientation: u16) -> Vec<u8> {
    let mut tiff = b"II*\0".to_vec();
    tiff.extend(8u32.to_le_bytes());
    tiff.extend(1u16.to_le_bytes());
    tiff.extend(0x0112u16.to_le_bytes());
    tiff.extend(3u16.to_le_bytes());
    tiff.extend(1u32.to_le_bytes());
    tiff.extend(orientation.to_le_bytes());
    tiff.extend([0, 0]);
    tiff.extend(0u32.to_le_bytes());
    tiff
}

/// `jpeg` with an APP1 `Exif` segment holding `tiff`, right after the start-of-image marker.
pub fn with_exif(jpeg: &[u8], tiff: &[u8]) -> Vec<u8> {
    let mut app1 = b"Exif\0\0".to_vec();
    app1.extend(tiff);
    let mut out = jpeg[..2.min(jpeg.len())].to_vec();
    out.extend([0xFF, 0xE1]);
    out.extend(((app1.len() + 2) as u16).to_be_bytes());
    out.extend(app1);
    out.extend(jpeg.get(2..).unwrap_or_default());
    out
}

//! RGB-D folders: content views with depth and cameras on disk, written by Stylos-rs (to export the
//! views it rendered) and read from other tools' captures.
//!
//! ```text
//! <folder>/cameras.json         the cameras, named (see `crate::cameras`)
//! <folder>/rgb/<name>.png       8-bit RGB (PNG; JPEG is read too)
//! <folder>/depth/<name>.exr     optional: one f32 channel `Z`, distance along the camera's z axis
//!                               in scene units, 0 where there is no surface
//! ```
//!
//! Views are in the order of `cameras.json`. Writing goes to a temporary sibling
//! (`<folder>.partial-<pid>`, see `stylos_fs::OutputFolder`) renamed into place at the end, and never
//! replaces an existing folder.
use std::path::Path;

use exr::prelude::{
    FlatSamples, Image, ReadChannels, ReadLayers, SpecificChannels, Vec2, WritableImage,
};

use crate::{ContentView, Result, Rgb8, SceneError};

/// Depth maps larger than this many pixels are refused from their header, before decoding (as
/// images are).
pub const MAX_PIXELS: usize = stylos_fs::MAX_IMAGE_PIXELS as usize;
/// Image and depth files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Reads every view of an RGB-D folder.
pub fn read(folder: &Path) -> Result<Vec<ContentView>> {
    let cams = crate::cameras::read(&folder.join("cameras.json"))?;
    cams.into_iter()
        .map(|(name, camera)| {
            check_name(folder, &name)?;
            let rgb_path = ["png", "jpg", "jpeg"]
                .iter()
                .map(|e| folder.join("rgb").join(format!("{name}.{e}")))
                .find(|p| p.exists())
                .ok_or_else(|| {
                    SceneError::format(
                        folder,
                        format!("no image rgb/{name}.png for camera `{name}`"),
                    )
                })?;
            let rgb = read_rgb(&rgb_path)?;
            let depth_path = folder.join("depth").join(format!("{name}.exr"));
            let depth = if depth_path.exists() {
                let (w, h, d) = read_depth(&depth_path)?;
                if (w, h) != (rgb.width, rgb.height) {
                    return Err(SceneError::format(
                        &depth_path,
                        format!(
                            "depth is {w}×{h} but the image is {}×{}",
                            rgb.width, rgb.height
                        ),
                    ));
                }
                Some(d)
            } else {
                None
            };
            let view = ContentView {
                rgb,
                depth,
                camera: Some(camera),
            };
            view.validate()
                .map_err(|e| SceneError::format(folder, format!("view `{name}`: {e}")))?;
            Ok(view)
        })
        .collect()
}

/// Names are file stems inside the folder: no separators, no `..`.
fn check_name(folder: &Path, name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\', '\0'])
        && !name.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(SceneError::format(
            folder,
            format!("camera name `{name}` is not a plain file name"),
        ))
    }
}

/// Writes `views` (each with a camera) as a new folder, named 0000, 0001, ...
pub fn write(folder: &Path, views: &[ContentView]) -> Result<()> {
    let out = stylos_fs::OutputFolder::begin(folder, false)?;
    write_into(out.path(), views)?;
    Ok(out.commit()?)
}

fn write_into(dir: &Path, views: &[ContentView]) -> Result<()> {
    for sub in ["rgb", "depth"] {
        std::fs::create_dir_all(dir.join(sub)).map_err(|e| SceneError::io(dir, e))?;
    }
    let mut cams = Vec::new();
    for (i, v) in views.iter().enumerate() {
        v.validate()?;
        let name = format!("{i:04}");
        let camera = v
            .camera
            .ok_or_else(|| SceneError::Input(format!("view {i} has no camera")))?;
        write_rgb(&dir.join("rgb").join(format!("{name}.png")), &v.rgb)?;
        if let Some(d) = &v.depth {
            write_depth(
                &dir.join("depth").join(format!("{name}.exr")),
                v.width(),
                v.height(),
                d,
            )?;
        }
        cams.push((name, camera));
    }
    crate::cameras::write(&dir.join("cameras.json"), &cams)
}

/// Reads an 8-bit RGB image (PNG or JPEG; other bit depths are converted), under the pixel cap
/// of [`stylos_fs::decode_image`].
pub fn read_rgb(path: &Path) -> Result<Rgb8> {
    read_rgb_bytes(path, &stylos_fs::read_capped(path, MAX_FILE_BYTES)?)
}

/// [`read_rgb`] of bytes read elsewhere; `path` names the image in messages.
pub fn read_rgb_bytes(path: &Path, bytes: &[u8]) -> Result<Rgb8> {
    let img = stylos_fs::decode_image(bytes, false)
        .map_err(|e| SceneError::format(path, e.to_string()))?
        .to_rgb8();
    Rgb8::new(img.width(), img.height(), img.into_raw())
}

/// Writes an RGB image as PNG (temporary name, then renamed).
pub fn write_rgb(path: &Path, rgb: &Rgb8) -> Result<()> {
    let img = image::RgbImage::from_raw(rgb.width, rgb.height, rgb.data.clone())
        .ok_or_else(|| SceneError::Input("image size and data disagree".into()))?;
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| SceneError::format(path, e.to_string()))?;
    Ok(stylos_fs::write_atomic(path, png.get_ref())?)
}

/// Reads the `Z` channel of an EXR file (f32, f16 or u32 samples) as (width, height, values).
/// Non-finite or negative depths are errors.
pub fn read_depth(path: &Path) -> Result<(u32, u32, Vec<f32>)> {
    read_depth_bytes(path, &stylos_fs::read_capped(path, MAX_FILE_BYTES)?)
}

/// [`read_depth`] of bytes read elsewhere; `path` names the file in messages. Every layer's size
/// is checked against [`MAX_PIXELS`] from the header before any sample is decoded.
pub fn read_depth_bytes(path: &Path, bytes: &[u8]) -> Result<(u32, u32, Vec<f32>)> {
    let unreadable =
        |e: exr::error::Error| SceneError::format(path, format!("not a readable EXR file ({e})"));
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(unreadable)?;
    for header in meta.headers.iter() {
        let (w, h) = (header.layer_size.width(), header.layer_size.height());
        let pixels = w.saturating_mul(h);
        let samples = (pixels as u64).saturating_mul(header.channels.list.len() as u64);
        // Every chunk holds at least one pixel: a larger chunk count is a corrupt header (and
        // the reader would allocate an offset table of that many entries).
        let chunks_ok = header.chunk_count <= pixels;
        // The reader reserves one block's uncompressed size per chunk it reads: tiles declared
        // far larger than the image (found by fuzzing: 1.9 GB for a 748-byte file) are refused.
        let layer_bytes = pixels.saturating_mul(header.channels.bytes_per_pixel);
        let blocks_ok = header.max_block_byte_size() <= layer_bytes.max(1 << 20);
        if pixels == 0
            || pixels > MAX_PIXELS
            || samples > 4 * MAX_PIXELS as u64
            || !chunks_ok
            || !blocks_ok
        {
            return Err(SceneError::format(
                path,
                format!(
                    "a {w}×{h} depth map with {} channels in {} chunks of up to {} bytes (too large)",
                    header.channels.list.len(),
                    header.chunk_count,
                    header.max_block_byte_size()
                ),
            ));
        }
    }
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(unreadable)?;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let channel = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.eq("Z"))
        .ok_or_else(|| SceneError::format(path, "no `Z` channel"))?;
    let values: Vec<f32> = match &channel.sample_data {
        FlatSamples::F32(v) => v.clone(),
        FlatSamples::F16(v) => v.iter().map(|x| x.to_f32()).collect(),
        FlatSamples::U32(v) => v.iter().map(|&x| x as f32).collect(),
    };
    if values.len() != w * h {
        return Err(SceneError::format(
            path,
            "the `Z` channel does not cover the image",
        ));
    }
    if let Some(i) = values.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(SceneError::format(
            path,
            format!(
                "depth {} at pixel ({}, {}) (depths are finite and not negative)",
                values[i],
                i % w,
                i / w
            ),
        ));
    }
    Ok((w as u32, h as u32, values))
}

/// Writes depth as a one-channel (`Z`, f32) EXR file (temporary name, then renamed).
pub fn write_depth(path: &Path, width: u32, height: u32, depth: &[f32]) -> Result<()> {
    let w = width as usize;
    if depth.len() != w * height as usize {
        return Err(SceneError::Input(format!(
            "{} depth values for a {width}×{height} image",
            depth.len()
        )));
    }
    let pixels = SpecificChannels::build()
        .with_channel("Z")
        .with_pixel_fn(|p: Vec2<usize>| (depth[p.y() * w + p.x()],));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_channels((w, height as usize), pixels)
        .write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .map_err(|e| SceneError::format(path, e.to_string()))?;
    Ok(stylos_fs::write_atomic(path, bytes.get_ref())?)
}

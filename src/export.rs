//! What the CLI and the viewer export: orbit cameras around a stylized scene, and the orbit as an
//! animated GIF or a frame as PNG (encoded in memory, so the browser can offer them as downloads).
//!
//! Orbit cameras: a full ring when the content views surround the scene, otherwise a sweep back and
//! forth over the azimuths the content views cover (a room seen from one side is not shown from
//! behind its walls).
use stylos_scene::Rgb8;
use stylos_splat::bounds::SceneBounds;
use stylos_splat::camera::{Camera, Intrinsics};
use stylos_splat::scene::GaussianScene;
use stylos_splat::vec3::{cross, dot, normalize, sub};
use thiserror::Error;

/// A problem while exporting.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error("{0}")]
    Input(String),
    #[error("encoding {what}: {message}")]
    Encode { what: &'static str, message: String },
    #[error(transparent)]
    Output(#[from] stylos_fs::FsError),
}

/// Milliseconds each orbit frame shows in the GIF.
pub const GIF_FRAME_MS: u32 = 80;

/// `frames` orbit cameras of `w × h` (45° vertical field of view) around `scene`, at the content
/// cameras' mean elevation and distance, with `up` as the vertical.
pub fn orbit_cameras(
    scene: &GaussianScene,
    content: &[Camera],
    frames: usize,
    (w, h): (u32, u32),
    up: [f32; 3],
) -> Result<Vec<Camera>, ExportError> {
    let bounds = SceneBounds::of_points(&scene.means, 0.02)
        .ok_or_else(|| ExportError::Input("the scene is empty".into()))?;
    let c = bounds.center;
    let k = Intrinsics::from_fov(w, h, 45f32.to_radians());
    // Azimuth, elevation and distance of each content camera around the centre, in a basis with
    // `up` as the vertical.
    let u = normalize(up).ok_or_else(|| ExportError::Input("the up direction is zero".into()))?;
    let b1 = normalize(if u[0].abs() < 0.9 {
        cross([1.0, 0.0, 0.0], u)
    } else {
        cross(u, [0.0, 0.0, 1.0])
    })
    .ok_or_else(|| ExportError::Input("degenerate orbit basis".into()))?;
    let b2 = cross(u, b1);
    let polar: Vec<(f32, f32, f32)> = content
        .iter()
        .map(|cam| {
            let d = sub(cam.center(), c);
            let r = dot(d, d).sqrt();
            let az = dot(d, b2).atan2(dot(d, b1));
            (az, (dot(d, u) / r).asin(), r)
        })
        .collect();
    let (elev, dist) = if polar.is_empty() {
        (25f32.to_radians(), bounds.orbit_distance(&k))
    } else {
        let n = polar.len() as f32;
        (
            polar.iter().map(|p| p.1).sum::<f32>() / n,
            polar.iter().map(|p| p.2).sum::<f32>() / n,
        )
    };
    // The largest gap between sorted azimuths: a small covered arc means a sweep.
    let mut az: Vec<f32> = polar.iter().map(|p| p.0).collect();
    az.sort_by(f32::total_cmp);
    let (start, span) = if az.len() < 2 {
        (0.0, std::f32::consts::TAU)
    } else {
        let tau = std::f32::consts::TAU;
        let (gap, i) = (0..az.len())
            .map(|i| ((az[(i + 1) % az.len()] - az[i]).rem_euclid(tau), i))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        let start = az[(i + 1) % az.len()];
        if gap > 1.2 {
            (start, tau - gap)
        } else {
            (0.0, tau)
        }
    };
    let full = span >= std::f32::consts::TAU - 1e-3;
    (0..frames)
        .map(|f| {
            let t = f as f32 / frames.max(1) as f32;
            let a = if full {
                start + span * t
            } else {
                // Ping-pong: out and back along the arc.
                start + span * (1.0 - (2.0 * t - 1.0).abs())
            };
            let dir = [0, 1, 2]
                .map(|i| elev.cos() * (a.cos() * b1[i] + a.sin() * b2[i]) + elev.sin() * u[i]);
            let eye = [0, 1, 2].map(|i| c[i] + dist * dir[i]);
            Camera::look_at(k, eye, c, up).map_err(|e| ExportError::Input(e.to_string()))
        })
        .collect()
}

/// An animated GIF of `frames` (looping, [`GIF_FRAME_MS`] per frame).
pub fn encode_gif(frames: &[Rgb8]) -> Result<Vec<u8>, ExportError> {
    let err = |e: image::ImageError| ExportError::Encode {
        what: "the orbit GIF",
        message: e.to_string(),
    };
    let mut out = Vec::new();
    {
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(&mut out, 10);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(err)?;
        for f in frames {
            let rgba = image::RgbaImage::from_fn(f.width, f.height, |x, y| {
                let i = 3 * (y * f.width + x) as usize;
                image::Rgba([f.data[i], f.data[i + 1], f.data[i + 2], 255])
            });
            let delay = image::Delay::from_numer_denom_ms(GIF_FRAME_MS, 1);
            enc.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                .map_err(err)?;
        }
    }
    Ok(out)
}

/// A PNG of `rgb`.
pub fn encode_png(rgb: &Rgb8) -> Result<Vec<u8>, ExportError> {
    let img = image::RgbImage::from_raw(rgb.width, rgb.height, rgb.data.clone())
        .ok_or_else(|| ExportError::Input("image size and data disagree".into()))?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| ExportError::Encode {
            what: "a PNG",
            message: e.to_string(),
        })?;
    Ok(out.into_inner())
}

/// Writes `bytes` to `path` through a temporary name in the same folder, so that a failed or
/// interrupted write never leaves half a file (native only; see `stylos_fs`).
#[cfg(not(target_arch = "wasm32"))]
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), ExportError> {
    Ok(stylos_fs::write_atomic(path, bytes)?)
}

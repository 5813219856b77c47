//! Camera lists as JSON (`cameras.json`), in the OpenCV convention (x right, y down, z forward),
//! pixels as the unit of the intrinsics and world-to-camera extrinsics as a row-major 3×4 `[R | t]`:
//!
//! ```json
//! { "convention": "opencv", "cameras": [
//!   { "name": "0000", "width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240,
//!     "world_to_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 2]] } ] }
//! ```
use std::path::Path;

use serde::{Deserialize, Serialize};
use stylos_splat::camera::{Camera, Intrinsics};

use crate::{Result, SceneError};

#[derive(Serialize, Deserialize)]
struct File {
    convention: String,
    cameras: Vec<Entry>,
}

/// One camera of the file, with the name of its view.
#[derive(Serialize, Deserialize)]
struct Entry {
    name: String,
    width: u32,
    height: u32,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    world_to_camera: [[f32; 4]; 3],
}

/// Reads named cameras; every camera is checked to be a finite rigid transform with positive
/// focal lengths.
pub fn read(path: &Path) -> Result<Vec<(String, Camera)>> {
    parse(path, &stylos_fs::read_capped(path, MAX_FILE_BYTES)?)
}

/// `cameras.json` files larger than this are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// The most cameras a file may list.
pub const MAX_CAMERAS: usize = 4096;
/// The largest image side a camera may have.
pub const MAX_SIDE: u32 = 1 << 15;

/// [`read`] of bytes read elsewhere; `path` names the file in messages.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Vec<(String, Camera)>> {
    let file: File = serde_json::from_slice(bytes)
        .map_err(|e| SceneError::format(path, format!("not a cameras file ({e})")))?;
    if file.convention != "opencv" {
        return Err(SceneError::format(
            path,
            format!(
                "convention `{}` (only `opencv` is supported)",
                file.convention
            ),
        ));
    }
    if file.cameras.len() > MAX_CAMERAS {
        return Err(SceneError::format(
            path,
            format!("{} cameras (at most {MAX_CAMERAS})", file.cameras.len()),
        ));
    }
    file.cameras
        .into_iter()
        .map(|e| {
            let bad = |what: &str| SceneError::format(path, format!("camera `{}`: {what}", e.name));
            let finite = [e.fx, e.fy, e.cx, e.cy]
                .iter()
                .chain(e.world_to_camera.iter().flatten())
                .all(|v| v.is_finite());
            if !finite {
                return Err(bad("non-finite values"));
            }
            if !(e.fx > 0.0 && e.fy > 0.0) || e.width == 0 || e.height == 0 {
                return Err(bad("focal lengths and sizes must be positive"));
            }
            if e.width > MAX_SIDE || e.height > MAX_SIDE {
                return Err(bad(&format!(
                    "a {}×{} image (sides at most {MAX_SIDE})",
                    e.width, e.height
                )));
            }
            let m = e.world_to_camera;
            let r = [0, 1, 2].map(|i| [m[i][0], m[i][1], m[i][2]]);
            if !is_rotation(&r) {
                return Err(bad("world_to_camera is not a rotation plus translation"));
            }
            let k = Intrinsics {
                fx: e.fx,
                fy: e.fy,
                cx: e.cx,
                cy: e.cy,
                width: e.width,
                height: e.height,
            };
            let cam = Camera::from_rotation_translation(k, r, [m[0][3], m[1][3], m[2][3]]);
            Ok((e.name, cam))
        })
        .collect()
}

/// Writes named cameras (to a temporary file, then renamed).
pub fn write(path: &Path, cameras: &[(String, Camera)]) -> Result<()> {
    let file = File {
        convention: "opencv".into(),
        cameras: cameras
            .iter()
            .map(|(name, c)| {
                let k = c.intrinsics;
                let m = c.world_to_camera;
                Entry {
                    name: name.clone(),
                    width: k.width,
                    height: k.height,
                    fx: k.fx,
                    fy: k.fy,
                    cx: k.cx,
                    cy: k.cy,
                    world_to_camera: [m[0], m[1], m[2]],
                }
            })
            .collect(),
    };
    let text =
        serde_json::to_string_pretty(&file).map_err(|e| SceneError::format(path, e.to_string()))?;
    Ok(stylos_fs::write_atomic(path, text.as_bytes())?)
}
fn is_rotation(r: &[[f32; 3]; 3]) -> bool {
    let dot = |a: usize, b: usize| (0..3).map(|k| r[a][k] * r[b][k]).sum::<f32>();
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    (0..3).all(|a| (0..3).all(|b| (dot(a, b) - (a == b) as u8 as f32).abs() < 1e-3))
        && (det - 1.0).abs() < 1e-3
}

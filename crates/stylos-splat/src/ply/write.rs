//! Writing: the standard 3DGS layout, binary little endian, all float, atomically replaced.

use std::io::Write;
use std::path::Path;

use super::PlyError;
use super::vertex::normalize_quat;
use crate::scene::GaussianScene;

/// Opacities are clamped into [OPACITY_EPS, 1 − OPACITY_EPS] before the logit so that 0 and 1 stay
/// finite (they read back as 1e-6 and 1 − 1e-6).
pub const OPACITY_EPS: f64 = 1e-6;
/// Scales are clamped to at least this before the log, so that a zero scale stays finite.
pub const MIN_SCALE: f64 = 1e-12;

/// Writes `scene` to `path` atomically: into `.NAME.tmp-PID-N` in the same folder, then renamed over
/// `path`, so readers never see half a file. The temporary file is removed on any error or interrupt.
pub fn write_ply(path: impl AsRef<Path>, scene: &GaussianScene) -> Result<(), PlyError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    scene.validate().map_err(|source| PlyError::InvalidScene {
        file: file.clone(),
        source,
    })?;
    let write_err = |source| PlyError::Write {
        file: file.clone(),
        source,
    };
    // A temporary name beside `path`, synced before the rename (see `stylos_fs`).
    stylos_fs::write_atomic_with(path, |w| {
        encode_into(w, scene)?;
        w.flush()?;
        w.get_ref().sync_all()
    })
    .map_err(|e| match e {
        stylos_fs::FsError::Io { source, .. } => write_err(source),
        other => write_err(std::io::Error::other(other.to_string())),
    })
}

/// The PLY bytes of `scene` (for a browser download, for example).
pub fn encode_ply(scene: &GaussianScene) -> Result<Vec<u8>, crate::scene::SceneError> {
    scene.validate()?;
    let floats = 17 + 3 * (scene.coeffs_per_gaussian() - 1);
    let mut out = Vec::with_capacity(1024 + scene.len() * floats * 4);
    // Writing into a Vec cannot fail.
    let _ = encode_into(&mut out, scene);
    Ok(out)
}

/// Header and rows; `scene` must be valid.
fn encode_into<W: Write>(w: &mut W, scene: &GaussianScene) -> std::io::Result<()> {
    let k = scene.coeffs_per_gaussian();
    let rest = k - 1;
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n",
        scene.len()
    );
    let mut names: Vec<String> = [
        "x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2",
    ]
    .map(String::from)
    .to_vec();
    names.extend((0..3 * rest).map(|j| format!("f_rest_{j}")));
    names.extend(
        [
            "opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3",
        ]
        .map(String::from),
    );
    for n in &names {
        header.push_str(&format!("property float {n}\n"));
    }
    header.push_str("end_header\n");
    w.write_all(header.as_bytes())?;

    let mut row: Vec<f32> = Vec::with_capacity(names.len());
    let mut bytes: Vec<u8> = Vec::with_capacity(names.len() * 4);
    for i in 0..scene.len() {
        let sh = scene.sh_of(i);
        row.clear();
        row.extend_from_slice(&scene.means[i]);
        row.extend_from_slice(&[0.0; 3]);
        row.extend_from_slice(&sh[0]);
        // f_rest is channel-major: channel c, coefficient j at c·K + j.
        for c in 0..3 {
            row.extend(sh[1..].iter().map(|coeff| coeff[c]));
        }
        let o = (scene.opacities[i] as f64).clamp(OPACITY_EPS, 1.0 - OPACITY_EPS);
        row.push((o / (1.0 - o)).ln() as f32);
        row.extend(scene.scales[i].map(|s| (s as f64).max(MIN_SCALE).ln() as f32));
        row.extend(normalize_quat(scene.rotations[i].map(f64::from)).0);
        bytes.clear();
        bytes.extend(row.iter().flat_map(|v| v.to_le_bytes()));
        w.write_all(&bytes)?;
    }
    w.flush()
}

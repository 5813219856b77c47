//! Standard 3DGS PLY files, read and written.
//!
//! # Reading
//! - Formats: `binary_little_endian 1.0`, `binary_big_endian 1.0` and `ascii 1.0`.
//! - The `vertex` element's properties are taken in header order and may have any scalar type
//!   (`char` … `double`, or `int8` … `float64`); values are converted to f32.
//! - Required: `x y z`, `f_dc_0..2`, `opacity` (a logit; sigmoid applied), `scale_0..2` (log; exp
//!   applied), `rot_0..3` (w, x, y, z; normalised). Optional: `f_rest_*`, channel-major (channel c,
//!   coefficient j at `c·K + j`, `K = (degree+1)² − 1`); their count gives the SH degree (0, 9, 24,
//!   45 → 0..3; any other count is an error). `nx ny nz` and any other property are ignored; other
//!   elements (before or after `vertex`, with list properties too) are skipped. A list property in
//!   `vertex` is an error.
//! - **Zero quaternions** read as the identity rotation (what the reference 3DGS rotation formula
//!   gives for them), with one warning per file.
//! - **NaN / Inf policy**: by default a vertex with a NaN or infinite value, or one that overflows
//!   f32 once decoded (a `double` beyond f32, a log scale above ~88), fails the read with an error
//!   naming the vertex and property. [`NonFinitePolicy::Drop`] instead drops such vertices and
//!   logs one warning with their count.
//! - Every element count is checked against the bytes that follow the header before anything is
//!   allocated; data after the last element is an error (the counts do not match the data).
//!
//! # Writing
//! Binary little endian, all `float`: `x y z nx ny nz f_dc_0..2 f_rest_* opacity scale_0..2
//! rot_0..3` with zero normals, logit opacity (opacity clamped into [1e-6, 1 − 1e-6] first, so 0
//! and 1 stay finite), log scales (clamped to ≥ 1e-12 first) and normalised w, x, y, z quaternions.
//! Files are written atomically (temporary file in the same folder, then rename).
//!
//! Errors are [`PlyError`]s: one line, starting with the file's name.

mod error;
mod header;
mod read;
mod vertex;
mod write;

pub use error::PlyError;
pub use read::{read_ply, read_ply_bytes, read_ply_with};
pub use write::{MIN_SCALE, OPACITY_EPS, encode_ply, write_ply};

/// What to do with vertices holding NaN, infinite or f32-overflowing values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonFinitePolicy {
    /// Fail the read, naming the first such vertex and property.
    #[default]
    Reject,
    /// Leave such vertices out and log one warning with their count.
    Drop,
}

/// Options for [`read_ply_with`] and [`read_ply_bytes`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ReadOptions {
    pub non_finite: NonFinitePolicy,
}

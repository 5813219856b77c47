//! Weights from safetensors files (memory-mapped): f32, f16 and bf16 tensors by exact name, uploaded
//! as they are stored (halves stay packed two per word on the GPU) or widened to f32 on the CPU.
// Errors carry the file, tensor name and shapes a user needs; they are rare, so their size is fine.
#![allow(clippy::result_large_err)]
#[cfg(not(target_arch = "wasm32"))]
use std::fs::File;
use std::path::{Path, PathBuf};

use safetensors::{Dtype, SafeTensors, tensor::Metadata};
use stylos_gpu::{DType, GpuContext, GpuError, Tensor};
use thiserror::Error;

/// A problem with a weights file; every message names the file.
#[derive(Debug, Error)]
pub enum WeightsError {
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: not a valid safetensors file ({problem})")]
    Format { file: PathBuf, problem: String },
    #[error("{file}: no tensor named `{name}`")]
    Missing { file: PathBuf, name: String },
    #[error("{file}: tensor `{name}` has shape {got:?}, expected {expected:?}")]
    Shape {
        file: PathBuf,
        name: String,
        expected: Vec<usize>,
        got: Vec<usize>,
    },
    #[error("{file}: tensor `{name}` is {got}, expected {expected}")]
    DType {
        file: PathBuf,
        name: String,
        expected: String,
        got: String,
    },
    #[error("{file}: tensor `{name}` contains NaN or infinite values")]
    NonFinite { file: PathBuf, name: String },
    #[error("{file}: tensor `{name}`: {source}")]
    Gpu {
        file: PathBuf,
        name: String,
        #[source]
        source: GpuError,
    },
}

/// The bytes of a weights file: memory-mapped from disk, or owned (for example fetched in a browser).
enum Bytes {
    #[cfg(not(target_arch = "wasm32"))]
    Mapped(memmap2::Mmap),
    Owned(Vec<u8>),
}

impl std::ops::Deref for Bytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            #[cfg(not(target_arch = "wasm32"))]
            Bytes::Mapped(m) => m,
            Bytes::Owned(v) => v,
        }
    }
}

/// An open safetensors file.
pub struct WeightFile {
    path: PathBuf,
    map: Bytes,
    data_start: usize,
    metadata: Metadata,
}

impl std::fmt::Debug for WeightFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "WeightFile({})", self.path.display())
    }
}

/// The safetensors crate adds the last tensor's end to the header size without a check, so a
/// header whose offsets lie past the end of the file is refused here first. Headers it refuses on
/// its own (too short, too long, not JSON) are left to it.
fn check_offsets(file: &Path, bytes: &[u8]) -> Result<(), WeightsError> {
    const MAX_HEADER: u64 = 100_000_000;
    let Some(len) = bytes.get(..8) else {
        return Ok(());
    };
    let n = u64::from_le_bytes(len.try_into().expect("8 bytes"));
    if n > MAX_HEADER || n > bytes.len() as u64 - 8 {
        return Ok(());
    }
    let data_len = bytes.len() as u64 - 8 - n;
    let Ok(serde_json::Value::Object(tensors)) =
        serde_json::from_slice::<serde_json::Value>(&bytes[8..8 + n as usize])
    else {
        return Ok(());
    };
    for (name, t) in &tensors {
        let offsets = t.get("data_offsets").and_then(|o| o.as_array());
        for end in offsets.into_iter().flatten().filter_map(|o| o.as_u64()) {
            if end > data_len {
                return Err(format_err(
                    file,
                    format!("tensor `{name}` ends at byte {end} of a {data_len}-byte data section"),
                ));
            }
        }
    }
    Ok(())
}

fn format_err(file: &Path, e: impl std::fmt::Display) -> WeightsError {
    WeightsError::Format {
        file: file.to_path_buf(),
        problem: e.to_string(),
    }
}

impl WeightFile {
    /// Opens and validates the header (offsets, sizes, dtypes) without reading tensor data.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open(path: impl AsRef<Path>) -> Result<Self, WeightsError> {
        let path = path.as_ref().to_path_buf();
        let io = |source| WeightsError::Io {
            file: path.clone(),
            source,
        };
        let file = File::open(&path).map_err(io)?;
        // SAFETY: the map is read-only; a file truncated while open is outside what we defend against.
        let map = unsafe { memmap2::Mmap::map(&file) }.map_err(io)?;
        Self::from_bytes_inner(path, Bytes::Mapped(map))
    }

    /// Parses a whole file already in memory; `name` is used in error messages.
    pub fn from_bytes(name: impl Into<PathBuf>, bytes: Vec<u8>) -> Result<Self, WeightsError> {
        Self::from_bytes_inner(name.into(), Bytes::Owned(bytes))
    }

    fn from_bytes_inner(path: PathBuf, map: Bytes) -> Result<Self, WeightsError> {
        check_offsets(&path, &map)?;
        let (header_len, metadata) =
            SafeTensors::read_metadata(&map).map_err(|e| format_err(&path, e))?;
        Ok(Self {
            path,
            map,
            data_start: 8 + header_len,
            metadata,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Tensor names in file order.
    pub fn names(&self) -> Vec<String> {
        self.metadata.offset_keys()
    }

    /// The stored dtype and shape of `name`, if present.
    pub fn info(&self, name: &str) -> Option<(Dtype, &[usize])> {
        self.metadata
            .info(name)
            .map(|i| (i.dtype, i.shape.as_slice()))
    }

    fn raw(&self, name: &str) -> Result<(Dtype, Vec<usize>, &[u8]), WeightsError> {
        let info = self
            .metadata
            .info(name)
            .ok_or_else(|| WeightsError::Missing {
                file: self.path.clone(),
                name: name.to_string(),
            })?;
        let (a, b) = info.data_offsets;
        let bytes = self
            .map
            .get(self.data_start + a..self.data_start + b)
            .ok_or_else(|| {
                format_err(&self.path, format!("tensor `{name}` lies outside the file"))
            })?;
        Ok((info.dtype, info.shape.clone(), bytes))
    }

    fn dtype_err(&self, name: &str, expected: &str, got: Dtype) -> WeightsError {
        WeightsError::DType {
            file: self.path.clone(),
            name: name.into(),
            expected: expected.into(),
            got: format!("{got:?}"),
        }
    }

    fn check_shape(
        &self,
        name: &str,
        shape: &[usize],
        expected: Option<&[usize]>,
    ) -> Result<(), WeightsError> {
        match expected {
            Some(e) if e != shape => Err(WeightsError::Shape {
                file: self.path.clone(),
                name: name.into(),
                expected: e.to_vec(),
                got: shape.to_vec(),
            }),
            _ => Ok(()),
        }
    }

    /// A floating-point tensor widened to f32, with its shape. NaN or infinite values are an error.
    pub fn f32(
        &self,
        name: &str,
        expected_shape: Option<&[usize]>,
    ) -> Result<(Vec<usize>, Vec<f32>), WeightsError> {
        let (dtype, shape, bytes) = self.raw(name)?;
        self.check_shape(name, &shape, expected_shape)?;
        let halves = || {
            bytes
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]))
        };
        let values: Vec<f32> = match dtype {
            Dtype::F32 => bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
            Dtype::F16 => halves().map(|h| half::f16::from_bits(h).to_f32()).collect(),
            Dtype::BF16 => halves()
                .map(|h| half::bf16::from_bits(h).to_f32())
                .collect(),
            other => return Err(self.dtype_err(name, "F32, F16 or BF16", other)),
        };
        if values.iter().any(|v| !v.is_finite()) {
            return Err(WeightsError::NonFinite {
                file: self.path.clone(),
                name: name.into(),
            });
        }
        Ok((shape, values))
    }

    /// An I32 tensor (for example voxel keys in reference files).
    pub fn i32(&self, name: &str) -> Result<(Vec<usize>, Vec<i32>), WeightsError> {
        let (dtype, shape, bytes) = self.raw(name)?;
        if dtype != Dtype::I32 {
            return Err(self.dtype_err(name, "I32", dtype));
        }
        Ok((
            shape,
            bytes
                .chunks_exact(4)
                .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        ))
    }

    /// An I8 tensor (quantized weights stored with a separate scale), with its shape.
    pub fn i8(
        &self,
        name: &str,
        expected_shape: Option<&[usize]>,
    ) -> Result<(Vec<usize>, Vec<i8>), WeightsError> {
        let (dtype, shape, bytes) = self.raw(name)?;
        if dtype != Dtype::I8 {
            return Err(self.dtype_err(name, "I8", dtype));
        }
        self.check_shape(name, &shape, expected_shape)?;
        Ok((shape, bytes.iter().map(|&b| b as i8).collect()))
    }

    /// Uploads `name` as stored: F32 as f32, F16 and BF16 packed two per word (no f32 copy).
    pub fn upload(
        &self,
        ctx: &GpuContext,
        name: &str,
        expected_shape: Option<&[usize]>,
    ) -> Result<Tensor, WeightsError> {
        let (dtype, shape, bytes) = self.raw(name)?;
        self.check_shape(name, &shape, expected_shape)?;
        self.upload_bytes(ctx, name, dtype, &shape, bytes)
    }

    /// Uploads rows `rows` of the first axis of `name` as stored (for example the q, k or v rows of a
    /// fused projection).
    pub fn upload_rows(
        &self,
        ctx: &GpuContext,
        name: &str,
        rows: std::ops::Range<usize>,
    ) -> Result<Tensor, WeightsError> {
        let (dtype, shape, bytes) = self.raw(name)?;
        let n = shape.first().copied().unwrap_or(0);
        if rows.start >= rows.end || rows.end > n {
            return Err(WeightsError::Shape {
                file: self.path.clone(),
                name: name.into(),
                expected: vec![rows.end],
                got: shape,
            });
        }
        let row = bytes.len() / n;
        let mut sub = shape.clone();
        sub[0] = rows.len();
        self.upload_bytes(
            ctx,
            name,
            dtype,
            &sub,
            &bytes[rows.start * row..rows.end * row],
        )
    }

    fn upload_bytes(
        &self,
        ctx: &GpuContext,
        name: &str,
        dtype: Dtype,
        shape: &[usize],
        bytes: &[u8],
    ) -> Result<Tensor, WeightsError> {
        let shape = shape.to_vec();
        let gpu = |source| WeightsError::Gpu {
            file: self.path.clone(),
            name: name.into(),
            source,
        };
        match dtype {
            Dtype::F32 => {
                let values: Vec<f32> = bytes
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect();
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(WeightsError::NonFinite {
                        file: self.path.clone(),
                        name: name.into(),
                    });
                }
                Tensor::from_f32(ctx, &shape, &values).map_err(gpu)
            }
            Dtype::F16 | Dtype::BF16 => {
                let bits: Vec<u16> = bytes
                    .chunks_exact(2)
                    .map(|c| u16::from_le_bytes([c[0], c[1]]))
                    .collect();
                let exp_mask = if dtype == Dtype::F16 { 0x7c00 } else { 0x7f80 };
                if bits.iter().any(|&b| b & exp_mask == exp_mask) {
                    return Err(WeightsError::NonFinite {
                        file: self.path.clone(),
                        name: name.into(),
                    });
                }
                let kind = if dtype == Dtype::F16 {
                    DType::F16
                } else {
                    DType::BF16
                };
                Tensor::from_half_bits(ctx, &shape, &bits, kind).map_err(gpu)
            }
            other => Err(self.dtype_err(name, "F32, F16 or BF16", other)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A safetensors file from (name, dtype, shape, little-endian bytes) entries.
    fn write_file(path: &Path, entries: &[(&str, &str, Vec<usize>, Vec<u8>)]) {
        let mut header = String::from("{");
        let mut data = Vec::new();
        for (i, (name, dtype, shape, bytes)) in entries.iter().enumerate() {
            let start = data.len();
            data.extend_from_slice(bytes);
            if i > 0 {
                header.push(',');
            }
            header.push_str(&format!("{name:?}:{{\"dtype\":\"{dtype}\",\"shape\":{shape:?},\"data_offsets\":[{start},{}]}}", data.len()));
        }
        header.push('}');
        let mut out = (header.len() as u64).to_le_bytes().to_vec();
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(&data);
        std::fs::write(path, out).unwrap();
    }

    fn tmp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!(
            "stylos-weights-{}-{name}.safetensors",
            std::process::id()
        ))
    }

    #[test]
    fn reads_every_float_dtype_and_uploads_halves_packed() {
        let path = tmp("ok");
        let f32s: Vec<u8> = [1.0f32, -2.0, 0.5]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let bf16s: Vec<u8> = [1.0f32, -2.0, 0.5]
            .iter()
            .flat_map(|&v| half::bf16::from_f32(v).to_le_bytes())
            .collect();
        let f16s: Vec<u8> = [1.0f32, -2.0, 0.5]
            .iter()
            .flat_map(|&v| half::f16::from_f32(v).to_le_bytes())
            .collect();
        write_file(
            &path,
            &[
                ("a", "F32", vec![3], f32s),
                ("b", "BF16", vec![1, 3], bf16s),
                ("c", "F16", vec![3], f16s),
            ],
        );
        let w = WeightFile::open(&path).unwrap();
        assert_eq!(w.names(), vec!["a", "b", "c"]);
        for name in ["a", "b", "c"] {
            assert_eq!(w.f32(name, None).unwrap().1, vec![1.0, -2.0, 0.5]);
        }
        let ctx = crate::testing::test_ctx();
        let t = w.upload(&ctx, "b", Some(&[1, 3])).unwrap();
        assert_eq!(t.dtype(), DType::BF16);
        assert_eq!(t.to_f32_vec(&ctx).unwrap(), vec![1.0, -2.0, 0.5]);
        let err = w.upload(&ctx, "b", Some(&[3])).unwrap_err().to_string();
        assert!(
            err.contains("shape [1, 3], expected [3]") && err.contains("stylos-weights"),
            "{err}"
        );
        assert!(matches!(
            w.f32("zzz", None),
            Err(WeightsError::Missing { .. })
        ));
        std::fs::remove_file(path).ok();
    }

    #[test]
    fn bad_files_get_one_line_errors_naming_the_file() {
        let path = tmp("bad");
        let nan: Vec<u8> = [1.0f32, f32::NAN]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        write_file(
            &path,
            &[
                ("n", "F32", vec![2], nan),
                ("i", "I32", vec![1], 7i32.to_le_bytes().to_vec()),
            ],
        );
        let w = WeightFile::open(&path).unwrap();
        assert!(matches!(
            w.f32("n", None),
            Err(WeightsError::NonFinite { .. })
        ));
        assert!(matches!(w.f32("i", None), Err(WeightsError::DType { .. })));
        assert_eq!(w.i32("i").unwrap().1, vec![7]);
        // Truncated data, a garbage header, an empty file, a missing file.
        let bytes = std::fs::read(&path).unwrap();
        for contents in [
            &bytes[..bytes.len() - 3],
            b"\xff\xff\xff\xff\xff\xff\xff\x7fjunk".as_slice(),
            b"".as_slice(),
        ] {
            std::fs::write(&path, contents).unwrap();
            let err = WeightFile::open(&path).unwrap_err().to_string();
            assert!(
                err.contains(&*path.to_string_lossy()) && !err.contains('\n'),
                "{err}"
            );
        }
        std::fs::remove_file(&path).ok();
        assert!(matches!(
            WeightFile::open(&path),
            Err(WeightsError::Io { .. })
        ));
    }
}

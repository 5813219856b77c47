//! A Stylos checkpoint directory (`config.json` + `model.safetensors`, §9.2): its tensor table read
//! from the safetensors header alone (the 3.5 GB of data are not touched), the configuration it
//! resolves to, and a strict check of every tensor against that configuration's schema (the original
//! code loads non-strictly and silently keeps random weights; this does not).
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::config::{ConfigOnly, Shapes, StylosConfig};
use super::schema::schema;
use super::{Result, StylosError};

/// Every key of the state dict starts with this.
pub const PREFIX: &str = "encoder.";
/// Largest safetensors header accepted (the released one is about 200 KB).
const MAX_HEADER: u64 = 64 << 20;

/// One tensor of the header.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorEntry {
    pub dtype: String,
    pub shape: Vec<usize>,
    /// Byte range in the data section.
    pub offsets: (u64, u64),
}

/// The tensor table of a safetensors file, by full name.
#[derive(Clone, Debug)]
pub struct TensorTable {
    pub path: PathBuf,
    pub tensors: BTreeMap<String, TensorEntry>,
}

impl TensorTable {
    /// Reads only the header of `path`.
    pub fn open(path: &Path) -> Result<Self> {
        let io = |e: std::io::Error| StylosError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mut f = std::fs::File::open(path).map_err(io)?;
        let file_len = f.metadata().map_err(io)?.len();
        let mut len = [0u8; 8];
        f.read_exact(&mut len)
            .map_err(|_| header_error(path, "shorter than a safetensors header"))?;
        let n = u64::from_le_bytes(len);
        if n > MAX_HEADER || 8 + n > file_len {
            return Err(header_error(
                path,
                &format!("header of {n} bytes in a file of {file_len} bytes"),
            ));
        }
        let mut header = vec![0u8; n as usize];
        f.read_exact(&mut header).map_err(io)?;
        Self::from_header(path, &header, file_len - 8 - n)
    }

    /// From the JSON header of a file whose data section has `data_len` bytes.
    pub fn from_header(path: &Path, header: &[u8], data_len: u64) -> Result<Self> {
        let v: serde_json::Value = serde_json::from_slice(header)
            .map_err(|e| header_error(path, &format!("header is not JSON: {e}")))?;
        let obj = v
            .as_object()
            .ok_or_else(|| header_error(path, "header is not a JSON object"))?;
        let mut tensors = BTreeMap::new();
        for (name, t) in obj {
            // `__metadata__` maps names dropped as aliases of shared tensors to the kept ones.
            if name == "__metadata__" {
                continue;
            }
            let bad = |what: &str| header_error(path, &format!("tensor `{name}`: {what}"));
            let dtype = t
                .get("dtype")
                .and_then(|d| d.as_str())
                .ok_or_else(|| bad("no dtype"))?
                .to_string();
            let shape: Vec<usize> = t
                .get("shape")
                .and_then(|s| s.as_array())
                .and_then(|a| a.iter().map(|x| x.as_u64().map(|x| x as usize)).collect())
                .ok_or_else(|| bad("no shape"))?;
            let off: Vec<u64> = t
                .get("data_offsets")
                .and_then(|s| s.as_array())
                .and_then(|a| a.iter().map(|x| x.as_u64()).collect())
                .ok_or_else(|| bad("no data_offsets"))?;
            let &[start, end] = off.as_slice() else {
                return Err(bad("data_offsets is not [start, end]"));
            };
            let width = match dtype.as_str() {
                "F32" | "I32" | "U32" => 4,
                "BF16" | "F16" | "I16" => 2,
                "F64" | "I64" => 8,
                "U8" | "I8" | "BOOL" => 1,
                other => return Err(bad(&format!("unknown dtype {other}"))),
            };
            let bytes = shape
                .iter()
                .try_fold(width as u64, |a, &d| a.checked_mul(d as u64));
            if start > end || end > data_len || bytes != Some(end - start) {
                return Err(bad(&format!(
                    "bytes {start}..{end} do not hold {dtype} {shape:?} in a data section of \
                     {data_len} bytes"
                )));
            }
            tensors.insert(
                name.clone(),
                TensorEntry {
                    dtype,
                    shape,
                    offsets: (start, end),
                },
            );
        }
        Ok(Self {
            path: path.to_path_buf(),
            tensors,
        })
    }

    /// Shapes by name without the `encoder.` prefix (names without it are left out).
    pub fn shapes(&self) -> Shapes {
        self.tensors
            .iter()
            .filter_map(|(k, t)| Some((k.strip_prefix(PREFIX)?.to_string(), t.shape.clone())))
            .collect()
    }
}

fn header_error(path: &Path, problem: &str) -> StylosError {
    StylosError::Header {
        path: path.to_path_buf(),
        problem: problem.to_string(),
    }
}

/// Compares a tensor table with the schema of `cfg`: every expected tensor present with its shape
/// and a float dtype (F32, BF16 or F16), nothing else. The error lists what is missing, unexpected
/// or mis-shaped.
pub fn check(table: &TensorTable, cfg: &StylosConfig) -> Result<()> {
    let want = schema(cfg);
    let mut missing = Vec::new();
    let mut misshaped = Vec::new();
    for (name, (shape, _)) in &want {
        match table.tensors.get(&format!("{PREFIX}{name}")) {
            None => missing.push(format!("{PREFIX}{name}")),
            Some(t) if t.shape != *shape => misshaped.push(format!(
                "{PREFIX}{name} is {:?}, expected {shape:?}",
                t.shape
            )),
            Some(t) if !matches!(t.dtype.as_str(), "F32" | "BF16" | "F16") => {
                misshaped.push(format!("{PREFIX}{name} is {}, expected a float", t.dtype))
            }
            Some(_) => {}
        }
    }
    let unexpected: Vec<String> = table
        .tensors
        .keys()
        .filter(|k| {
            k.strip_prefix(PREFIX)
                .is_none_or(|name| !want.contains_key(name))
        })
        .cloned()
        .collect();
    if missing.is_empty() && unexpected.is_empty() && misshaped.is_empty() {
        return Ok(());
    }
    Err(StylosError::Mismatch {
        path: table.path.clone(),
        missing,
        unexpected,
        misshaped,
    })
}

/// A checkpoint directory: its configuration and tensor table, checked against each other.
#[derive(Debug)]
pub struct CheckpointInfo {
    pub dir: PathBuf,
    pub config: StylosConfig,
    pub table: TensorTable,
}

impl CheckpointInfo {
    /// Opens `dir` (`config.json` and `model.safetensors`; the reference cases' `weights.safetensors`
    /// also works), resolves the configuration and checks every tensor.
    pub fn open(dir: &Path) -> Result<Self> {
        let weights = ["model.safetensors", "weights.safetensors"]
            .iter()
            .map(|f| dir.join(f))
            .find(|p| p.is_file())
            .ok_or_else(|| {
                StylosError::Config(format!(
                    "{}: no model.safetensors (a Stylos checkpoint folder holds config.json and \
                     model.safetensors)",
                    dir.display()
                ))
            })?;
        let config_path = dir.join("config.json");
        let only = match std::fs::read_to_string(&config_path) {
            Ok(text) => ConfigOnly::from_json(&text).map_err(|e| match e {
                StylosError::Config(m) => {
                    StylosError::Config(format!("{}: {m}", config_path.display()))
                }
                other => other,
            })?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                log::warn!(
                    "{}: not found; using the released model's taps and voxel size",
                    config_path.display()
                );
                ConfigOnly::default()
            }
            Err(e) => {
                return Err(StylosError::Io {
                    path: config_path,
                    source: e,
                });
            }
        };
        let table = TensorTable::open(&weights)?;
        let config = StylosConfig::resolve(&table.shapes(), &only)
            .map_err(|e| StylosError::Config(format!("{}: {e}", weights.display())))?;
        check(&table, &config)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            config,
            table,
        })
    }
}

use thiserror::Error;

use crate::scene::SceneError;

/// Everything that can go wrong reading or writing a PLY file. Every message is one line that
/// starts with the file's name.
#[derive(Debug, Error)]
pub enum PlyError {
    #[error("{file}: cannot read: {source}")]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: cannot write: {source}")]
    Write {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: cannot write: {source}")]
    InvalidScene {
        file: String,
        #[source]
        source: SceneError,
    },
    #[error("{file}: not a PLY file (the first line is not `ply`)")]
    NotPly { file: String },
    #[error("{file}: truncated PLY header (the file ends before `end_header`)")]
    TruncatedHeader { file: String },
    #[error("{file}: PLY header is longer than {limit} bytes (no `end_header` found)")]
    HeaderTooLong { file: String, limit: u64 },
    #[error("{file}: header line {line} is not UTF-8 text")]
    NonUtf8Header { file: String, line: usize },
    #[error("{file}: header line {line}: {message}")]
    BadHeader {
        file: String,
        line: usize,
        message: String,
    },
    #[error(
        "{file}: unsupported PLY format `{format}` (supported: ascii, binary_little_endian and binary_big_endian, version 1.0)"
    )]
    UnsupportedFormat { file: String, format: String },
    #[error("{file}: no `vertex` element in the header")]
    NoVertexElement { file: String },
    #[error("{file}: missing required vertex properties: {names}")]
    MissingProperties { file: String, names: String },
    #[error(
        "{file}: vertex property `{name}` is a list; 3DGS vertices have scalar properties only"
    )]
    ListInVertex { file: String, name: String },
    #[error("{file}: {message}")]
    ShRest { file: String, message: String },
    #[error(
        "{file}: element `{element}` claims {count} rows, so the data needs at least {needed} bytes, but only {available} bytes follow the header (truncated file or wrong count)"
    )]
    CountTooLarge {
        file: String,
        element: String,
        count: u64,
        needed: u128,
        available: u64,
    },
    #[error(
        "{file}: truncated data: element `{element}` has {count} rows but the file ends in row {row}"
    )]
    TruncatedData {
        file: String,
        element: String,
        count: u64,
        row: u64,
    },
    #[error("{file}: element `{element}` row {row}: negative list length {length}")]
    BadListLength {
        file: String,
        element: String,
        row: u64,
        length: i64,
    },
    #[error("{file}: {detail} after the last element (element counts do not match the data)")]
    TrailingData { file: String, detail: String },
    #[error("{file}: line {line}: {message}")]
    BadAscii {
        file: String,
        line: u64,
        message: String,
    },
    /// A NaN, an infinity, or a value that overflows f32 once decoded (see `NonFinitePolicy`).
    #[error("{file}: vertex {vertex}: `{property}` = {value} {problem}")]
    BadValue {
        file: String,
        vertex: u64,
        property: String,
        value: f64,
        problem: &'static str,
    },
}

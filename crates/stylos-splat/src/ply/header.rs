//! The PLY header: format, elements and their properties, in file order.

use std::io::{BufRead, Read};

use super::PlyError;

/// Headers longer than this are rejected (real 3DGS headers are a few hundred bytes to a few KiB).
pub(crate) const HEADER_LIMIT: u64 = 1 << 20;
/// Elements a header may declare (3DGS files have one or two).
pub(crate) const MAX_ELEMENTS: usize = 256;
/// Properties an element may declare (degree-3 3DGS vertices have 62).
pub(crate) const MAX_PROPERTIES: usize = 1024;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Format {
    Ascii,
    BinaryLe,
    BinaryBe,
}

/// A scalar property type, under either of its PLY names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    pub(crate) fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }

    /// Decodes one value; `bytes` holds exactly `self.size()` bytes.
    pub(crate) fn decode(self, bytes: &[u8], big_endian: bool) -> f64 {
        let mut b = [0u8; 8];
        let n = self.size();
        b[..n].copy_from_slice(&bytes[..n]);
        if big_endian {
            b[..n].reverse();
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Self::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Self::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Self::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Self::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Self::F64 => f64::from_le_bytes(b),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
pub(crate) struct Property {
    pub name: String,
    pub kind: Kind,
}

#[derive(Clone, Debug)]
pub(crate) struct Element {
    pub name: String,
    pub count: u64,
    pub props: Vec<Property>,
}

impl Element {
    /// Bytes per row in a binary file when no property is a list.
    pub fn fixed_row_size(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(s.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }

    /// The fewest bytes one row can take: binary (lists empty) or ASCII ("0 " per value, one
    /// line per row).
    pub fn min_row_bytes(&self, format: Format) -> u64 {
        match format {
            Format::Ascii => (2 * self.props.len() as u64).max(1),
            _ => self
                .props
                .iter()
                .map(|p| match p.kind {
                    Kind::Scalar(s) => s.size() as u64,
                    Kind::List { count, .. } => count.size() as u64,
                })
                .sum(),
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) struct Header {
    pub format: Format,
    pub elements: Vec<Element>,
    /// Header lines, so that ASCII data errors can name file lines.
    pub lines: u64,
    /// Header bytes, up to and including the `end_header` line break.
    pub bytes: u64,
}

/// Reads the header and leaves `r` at the first data byte.
pub(crate) fn read_header<R: BufRead>(r: &mut R, file: &str) -> Result<Header, PlyError> {
    let bad = |line: usize, message: String| PlyError::BadHeader {
        file: file.to_string(),
        line,
        message,
    };
    let mut consumed = 0u64;
    let mut line_no = 0usize;
    let mut buf = Vec::new();
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        buf.clear();
        let n = r
            .by_ref()
            .take(HEADER_LIMIT - consumed)
            .read_until(b'\n', &mut buf)
            .map_err(|source| PlyError::Read {
                file: file.to_string(),
                source,
            })?;
        consumed += n as u64;
        line_no += 1;
        let complete = buf.last() == Some(&b'\n');
        let text = trim_eol(&buf);
        if line_no == 1 {
            if text != b"ply" {
                return Err(PlyError::NotPly {
                    file: file.to_string(),
                });
            }
            continue;
        }
        if !complete && text != b"end_header" {
            return Err(if consumed >= HEADER_LIMIT {
                PlyError::HeaderTooLong {
                    file: file.to_string(),
                    limit: HEADER_LIMIT,
                }
            } else {
                PlyError::TruncatedHeader {
                    file: file.to_string(),
                }
            });
        }
        let text = std::str::from_utf8(text).map_err(|_| PlyError::NonUtf8Header {
            file: file.to_string(),
            line: line_no,
        })?;
        let tokens: Vec<&str> = text.split_ascii_whitespace().collect();
        match tokens.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["end_header"] => {
                let format = format.ok_or_else(|| bad(line_no, "no `format` line".into()))?;
                return Ok(Header {
                    format,
                    elements,
                    lines: line_no as u64,
                    bytes: consumed,
                });
            }
            ["format", name, version] => {
                if format.is_some() {
                    return Err(bad(line_no, "second `format` line".into()));
                }
                let f = match *name {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::BinaryLe,
                    "binary_big_endian" => Format::BinaryBe,
                    _ => return Err(unsupported(file, text)),
                };
                if *version != "1.0" {
                    return Err(unsupported(file, text));
                }
                format = Some(f);
            }
            ["format", ..] => return Err(unsupported(file, text)),
            ["element", name, count] => {
                let count = count
                    .parse::<u64>()
                    .map_err(|_| bad(line_no, format!("bad element count `{count}`")))?;
                if elements.len() >= MAX_ELEMENTS {
                    return Err(bad(line_no, format!("more than {MAX_ELEMENTS} elements")));
                }
                if elements.iter().any(|e| e.name == *name) {
                    return Err(bad(line_no, format!("second element named `{name}`")));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", rest @ ..] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad(line_no, "property before any element".into()))?;
                let scalar = |t: &str| {
                    Scalar::parse(t)
                        .ok_or_else(|| bad(line_no, format!("unknown property type `{t}`")))
                };
                let (kind, name) = match rest {
                    [ty, name] => (Kind::Scalar(scalar(ty)?), *name),
                    ["list", count, item, name] => {
                        let count = scalar(count)?;
                        if !count.is_integer() {
                            return Err(bad(line_no, "list count type must be an integer".into()));
                        }
                        (
                            Kind::List {
                                count,
                                item: scalar(item)?,
                            },
                            *name,
                        )
                    }
                    _ => return Err(bad(line_no, format!("malformed property line `{text}`"))),
                };
                if element.props.len() >= MAX_PROPERTIES {
                    return Err(bad(
                        line_no,
                        format!(
                            "more than {MAX_PROPERTIES} properties in element `{}`",
                            element.name
                        ),
                    ));
                }
                if element.props.iter().any(|p| p.name == name) {
                    return Err(bad(
                        line_no,
                        format!("second property `{name}` in element `{}`", element.name),
                    ));
                }
                element.props.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            [keyword, ..] => return Err(bad(line_no, format!("unknown keyword `{keyword}`"))),
        }
    }
}

fn unsupported(file: &str, line: &str) -> PlyError {
    PlyError::UnsupportedFormat {
        file: file.to_string(),
        format: line.trim_start_matches("format").trim().to_string(),
    }
}

fn trim_eol(line: &[u8]) -> &[u8] {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    line.strip_suffix(b"\r").unwrap_or(line)
}

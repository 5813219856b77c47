//! Reading: header, a size check of every element against the file length (before anything is
//! allocated), then the rows, binary or ASCII, with other elements skipped.

use std::io::{BufRead, Read};
use std::path::Path;

use super::header::{Element, Format, Header, Kind, read_header};
use super::vertex::{SceneBuilder, VertexLayout};
use super::{PlyError, ReadOptions};
use crate::scene::GaussianScene;

/// Reads a 3DGS PLY file with the default options (NaN/Inf values rejected).
pub fn read_ply(path: impl AsRef<Path>) -> Result<GaussianScene, PlyError> {
    read_ply_with(path, &ReadOptions::default())
}

/// Reads a 3DGS PLY file.
pub fn read_ply_with(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<GaussianScene, PlyError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let io_err = |source| PlyError::Read {
        file: file.clone(),
        source,
    };
    let f = std::fs::File::open(path).map_err(io_err)?;
    let len = f.metadata().map_err(io_err)?.len();
    parse(
        std::io::BufReader::with_capacity(1 << 16, f),
        len,
        &file,
        options,
    )
}

/// Parses PLY bytes already in memory (a browser upload, for example); `name` labels errors.
pub fn read_ply_bytes(
    bytes: &[u8],
    name: &str,
    options: &ReadOptions,
) -> Result<GaussianScene, PlyError> {
    parse(bytes, bytes.len() as u64, name, options)
}

/// The reader and where it stands, so that errors can say which row ran short.
struct Body<'a, R> {
    r: R,
    file: &'a str,
    /// Bytes left after the position of `r`.
    left: u64,
    /// File line of the last line read (ASCII).
    line: u64,
}

fn parse<R: BufRead>(
    mut r: R,
    len: u64,
    file: &str,
    options: &ReadOptions,
) -> Result<GaussianScene, PlyError> {
    let header = read_header(&mut r, file)?;
    let vi = header
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| PlyError::NoVertexElement { file: file.into() })?;
    let layout = VertexLayout::new(&header.elements[vi], file)?;
    let available = len.saturating_sub(header.bytes);
    check_sizes(&header, available, file)?;
    let vertex = &header.elements[vi];
    // Safe to reserve: the size check bounds the count by the file length.
    let mut builder = SceneBuilder::new(&layout, file, options.non_finite, vertex.count as usize);
    let mut body = Body {
        r,
        file,
        left: available,
        line: header.lines,
    };
    for (i, element) in header.elements.iter().enumerate() {
        match (header.format, i == vi) {
            (Format::Ascii, true) => body.ascii_vertices(element, &layout, &mut builder)?,
            (Format::Ascii, false) => body.ascii_skip(element)?,
            (format, true) => {
                body.binary_vertices(element, &layout, format == Format::BinaryBe, &mut builder)?
            }
            (format, false) => body.binary_skip(element, format == Format::BinaryBe)?,
        }
    }
    match header.format {
        Format::Ascii => body.ascii_end()?,
        _ if body.left > 0 => {
            return Err(PlyError::TrailingData {
                file: file.into(),
                detail: format!("{} bytes", body.left),
            });
        }
        _ => {}
    }
    Ok(builder.finish())
}

/// Rejects headers whose element counts cannot fit in the bytes that follow.
fn check_sizes(header: &Header, available: u64, file: &str) -> Result<(), PlyError> {
    let mut needed: u128 = 0;
    for e in &header.elements {
        needed += e.count as u128 * e.min_row_bytes(header.format) as u128;
        // The last ASCII row may lack its line break.
        let slack = (header.format == Format::Ascii) as u128;
        if needed > available as u128 + slack {
            return Err(PlyError::CountTooLarge {
                file: file.into(),
                element: e.name.clone(),
                count: e.count,
                needed,
                available,
            });
        }
    }
    Ok(())
}

impl<R: BufRead> Body<'_, R> {
    fn truncated(&self, e: &Element, row: u64) -> PlyError {
        PlyError::TruncatedData {
            file: self.file.into(),
            element: e.name.clone(),
            count: e.count,
            row,
        }
    }

    fn io(&self, source: std::io::Error) -> PlyError {
        PlyError::Read {
            file: self.file.into(),
            source,
        }
    }

    /// Fills `buf` as far as the data goes; returns the bytes read.
    fn fill(&mut self, buf: &mut [u8]) -> Result<usize, PlyError> {
        let mut got = 0;
        while got < buf.len() {
            match self.r.read(&mut buf[got..]) {
                Ok(0) => break,
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.io(e)),
            }
        }
        self.left = self.left.saturating_sub(got as u64);
        Ok(got)
    }

    fn binary_vertices(
        &mut self,
        e: &Element,
        layout: &VertexLayout,
        big_endian: bool,
        out: &mut SceneBuilder,
    ) -> Result<(), PlyError> {
        let size = layout.record_size.max(1);
        let chunk_rows = ((1usize << 20) / size).max(1) as u64;
        let mut buf = vec![0u8; chunk_rows.min(e.count) as usize * layout.record_size];
        let mut values = vec![0f64; layout.slots()];
        let mut row = 0u64;
        while row < e.count {
            let rows = chunk_rows.min(e.count - row);
            let bytes = &mut buf[..rows as usize * layout.record_size];
            let got = self.fill(bytes)?;
            if got < bytes.len() {
                return Err(self.truncated(e, row + (got / size) as u64));
            }
            for record in buf[..rows as usize * layout.record_size].chunks_exact(size) {
                let mut at = 0;
                for &(ty, slot) in &layout.fields {
                    if let Some(slot) = slot {
                        values[slot] = ty.decode(&record[at..], big_endian);
                    }
                    at += ty.size();
                }
                out.push(row, &values)?;
                row += 1;
            }
        }
        Ok(())
    }

    fn skip_bytes(&mut self, n: u64) -> Result<u64, PlyError> {
        let copied = std::io::copy(&mut self.r.by_ref().take(n), &mut std::io::sink()).map_err(
            |source| PlyError::Read {
                file: self.file.into(),
                source,
            },
        )?;
        self.left = self.left.saturating_sub(copied);
        Ok(copied)
    }

    /// Skips an element that is not `vertex`, reading list lengths row by row where needed.
    fn binary_skip(&mut self, e: &Element, big_endian: bool) -> Result<(), PlyError> {
        if let Some(size) = e.fixed_row_size() {
            let want = e.count * size as u64;
            let got = self.skip_bytes(want)?;
            if got < want {
                return Err(self.truncated(e, got / size.max(1) as u64));
            }
            return Ok(());
        }
        let mut word = [0u8; 8];
        for row in 0..e.count {
            for p in &e.props {
                let (n, item) = match p.kind {
                    Kind::Scalar(s) => (1, s.size() as u64),
                    Kind::List { count, item } => {
                        let w = &mut word[..count.size()];
                        if self.fill(w)? < w.len() {
                            return Err(self.truncated(e, row));
                        }
                        let n = count.decode(w, big_endian);
                        if n < 0.0 {
                            return Err(PlyError::BadListLength {
                                file: self.file.into(),
                                element: e.name.clone(),
                                row,
                                length: n as i64,
                            });
                        }
                        (n as u64, item.size() as u64)
                    }
                };
                if self.skip_bytes(n * item)? < n * item {
                    return Err(self.truncated(e, row));
                }
            }
        }
        Ok(())
    }

    /// The next non-blank line, or `None` at the end of the data.
    fn next_line(&mut self, buf: &mut Vec<u8>) -> Result<Option<()>, PlyError> {
        loop {
            buf.clear();
            let n = self.r.read_until(b'\n', buf).map_err(|e| self.io(e))?;
            if n == 0 {
                return Ok(None);
            }
            self.left = self.left.saturating_sub(n as u64);
            self.line += 1;
            if buf.iter().any(|b| !b.is_ascii_whitespace()) {
                return Ok(Some(()));
            }
        }
    }

    fn bad_ascii(&self, message: String) -> PlyError {
        PlyError::BadAscii {
            file: self.file.into(),
            line: self.line,
            message,
        }
    }

    fn ascii_vertices(
        &mut self,
        e: &Element,
        layout: &VertexLayout,
        out: &mut SceneBuilder,
    ) -> Result<(), PlyError> {
        let mut buf = Vec::new();
        let mut values = vec![0f64; layout.slots()];
        for row in 0..e.count {
            if self.next_line(&mut buf)?.is_none() {
                return Err(self.truncated(e, row));
            }
            let text =
                std::str::from_utf8(&buf).map_err(|_| self.bad_ascii("not UTF-8 text".into()))?;
            let mut tokens = text.split_ascii_whitespace();
            for (i, &(_, slot)) in layout.fields.iter().enumerate() {
                let Some(token) = tokens.next() else {
                    return Err(self.bad_ascii(format!(
                        "expected {} values for a vertex, found {i}",
                        layout.fields.len()
                    )));
                };
                if let Some(slot) = slot {
                    values[slot] = token.parse::<f64>().map_err(|_| {
                        self.bad_ascii(format!("bad number `{token}` for `{}`", e.props[i].name))
                    })?;
                }
            }
            if tokens.next().is_some() {
                return Err(self.bad_ascii(format!(
                    "more than the {} values of a vertex",
                    layout.fields.len()
                )));
            }
            out.push(row, &values)?;
        }
        Ok(())
    }

    /// ASCII rows are one per line, so skipping an element is skipping lines.
    fn ascii_skip(&mut self, e: &Element) -> Result<(), PlyError> {
        let mut buf = Vec::new();
        for row in 0..e.count {
            if self.next_line(&mut buf)?.is_none() {
                return Err(self.truncated(e, row));
            }
        }
        Ok(())
    }

    fn ascii_end(&mut self) -> Result<(), PlyError> {
        let mut buf = Vec::new();
        if self.next_line(&mut buf)?.is_some() {
            return Err(PlyError::TrailingData {
                file: self.file.into(),
                detail: format!("line {}: data", self.line),
            });
        }
        Ok(())
    }
}

//! Files written under a temporary name beside their target, then renamed into place.
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{FsError, Result};
use crate::interrupt::{self, Tracked};

/// Writes `bytes` to `path` atomically: a reader sees the old file or the whole new one, and a
/// failed or interrupted write leaves no file behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the contents written by `fill` into a buffered temporary file
/// (`.NAME.tmp-PID-N` in the same folder).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let (tmp, file, tracked) = create_temp_file(path)?;
    let written = (|| {
        let mut w = BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(FsError::io(path, e));
    }
    drop(tracked);
    Ok(())
}

/// A new, registered temporary file beside `path`.
fn create_temp_file(path: &Path) -> Result<(PathBuf, std::fs::File, Tracked)> {
    let name = path
        .file_name()
        .ok_or_else(|| FsError::reserved(path, "not a file name"))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    for n in 0..1000 {
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
        let tmp = parent.join(tmp_name);
        let mut file = None;
        let created = interrupt::lock().create(&tmp, || {
            file = Some(
                std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&tmp)?,
            );
            Ok(())
        });
        match created {
            Ok(tracked) => return Ok((tmp, file.expect("created"), tracked)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(FsError::io(path, e)),
        }
    }
    Err(FsError::io(
        path,
        std::io::Error::other("no free temporary name beside it"),
    ))
}

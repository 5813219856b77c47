//! Whole files read under a size cap checked before reading, so a huge (or endless) file is
//! refused instead of filling memory.
use std::io::Read;
use std::path::Path;

use crate::error::{FsError, Result};

/// Reads all of `path`, refusing a file larger than `cap` bytes before reading it.
pub fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| FsError::io(path, e))?;
    let len = file.metadata().map_err(|e| FsError::io(path, e))?.len();
    if len > cap {
        return Err(FsError::TooLarge {
            path: path.to_path_buf(),
            len,
            cap,
        });
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // `take`: a file that grows while it is read still stops at the cap.
    file.take(cap)
        .read_to_end(&mut bytes)
        .map_err(|e| FsError::io(path, e))?;
    Ok(bytes)
}

//! Whole output folders: built under a unique temporary sibling and renamed into place, replacing
//! only a folder that a previous Stylos-rs run wrote.
use std::path::{Path, PathBuf};

use crate::error::{FsError, Result};
use crate::interrupt::{self, Tracked};
use crate::marker;
use crate::target::check_target;

/// What is at an output path now.
enum Existing {
    Nothing,
    /// A previous Stylos-rs output, or an empty folder: nothing of the user's can be lost.
    Replaceable,
}

/// Refuses `path` unless it is new, or (with `overwrite`) a folder that may be replaced.
fn inspect(path: &Path, overwrite: bool) -> Result<Existing> {
    check_target(path)?;
    match std::fs::symlink_metadata(path) {
        // (Under a file, creating the folder fails with a clear message.)
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
            ) =>
        {
            Ok(Existing::Nothing)
        }
        Err(e) => Err(FsError::io(path, e)),
        Ok(m) if m.file_type().is_symlink() => {
            Err(FsError::reserved(path, "it is a symbolic link"))
        }
        Ok(m) if !m.is_dir() => Err(FsError::reserved(path, "it is a file, not a folder")),
        Ok(_) if !(is_empty_folder(path) || marker::is_ours(path)) => Err(FsError::NotOurs {
            path: path.to_path_buf(),
        }),
        Ok(_) if !overwrite => Err(FsError::Exists {
            path: path.to_path_buf(),
        }),
        Ok(_) => Ok(Existing::Replaceable),
    }
}

fn is_empty_folder(path: &Path) -> bool {
    std::fs::read_dir(path).is_ok_and(|mut d| d.next().is_none())
}

/// Makes `<parent>/<name>.<tag>-<pid>[-n]`, a sibling of `path` that did not exist, by `create`
/// (which must fail with `AlreadyExists` on a taken name); returns its path.
fn unique_sibling(
    path: &Path,
    tag: &str,
    create: impl Fn(&Path) -> std::io::Result<()>,
) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| FsError::reserved(path, "not a folder name"))?;
    for n in 0..1000 {
        let mut sibling = name.to_os_string();
        sibling.push(format!(".{tag}-{}", std::process::id()));
        if n > 0 {
            sibling.push(format!("-{n}"));
        }
        let candidate = path.with_file_name(sibling);
        match create(&candidate) {
            Ok(()) => return Ok(candidate),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(FsError::io(&candidate, e)),
        }
    }
    Err(FsError::io(
        path,
        std::io::Error::other("no free temporary name beside it"),
    ))
}

/// Renames `from` to `to` unless `to` exists (rename itself would replace an empty folder).
fn rename_to_new(from: &Path, to: &Path) -> std::io::Result<()> {
    if std::fs::symlink_metadata(to).is_ok() {
        return Err(std::io::ErrorKind::AlreadyExists.into());
    }
    std::fs::rename(from, to)
}

/// An output folder being written: everything goes into [`OutputFolder::path`] (a temporary
/// sibling), and [`OutputFolder::commit`] renames it into place. Dropped uncommitted, or
/// interrupted, the temporary folder is removed and the target is as it was.
#[derive(Debug)]
pub struct OutputFolder {
    target: PathBuf,
    temp: PathBuf,
    tracked: Option<Tracked>,
}

impl OutputFolder {
    /// Checks `target` (see [`check_target`]; an existing folder needs `overwrite` and must be a
    /// previous Stylos-rs output or empty) and creates the temporary folder beside it.
    pub fn begin(target: &Path, overwrite: bool) -> Result<Self> {
        inspect(target, overwrite)?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(parent).map_err(|source| FsError::Create {
            path: parent.to_path_buf(),
            source,
        })?;
        // Created and registered under the lock, so an interrupt removes it only once it is ours.
        let mut registry = interrupt::lock();
        let temp = unique_sibling(target, "partial", |p| std::fs::create_dir(p))?;
        let tracked = registry.add(&temp);
        drop(registry);
        Ok(Self {
            target: target.to_path_buf(),
            temp,
            tracked: Some(tracked),
        })
    }

    /// Where the files go until [`OutputFolder::commit`].
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the finished folder into place. An existing target (checked again now) is moved
    /// aside first and removed only once the new folder is in place; if that fails, it is put back.
    pub fn commit(mut self) -> Result<()> {
        let existing = inspect(&self.target, true)?;
        // Under the lock an interrupt waits until the new folder is in place (or the old one is
        // back), so it can never leave the target missing.
        let mut registry = interrupt::lock();
        let aside = match existing {
            Existing::Nothing => None,
            Existing::Replaceable => Some(unique_sibling(&self.target, "old", |p| {
                rename_to_new(&self.target, p)
            })?),
        };
        if let Err(e) = std::fs::rename(&self.temp, &self.target) {
            if let Some(aside) = &aside
                && let Err(back) = std::fs::rename(aside, &self.target)
            {
                log::error!(
                    "{} could not be put back from {}: {back}",
                    self.target.display(),
                    aside.display()
                );
            }
            return Err(FsError::io(&self.target, e));
        }
        if let Some(t) = self.tracked.take() {
            registry.release(t);
        }
        // The replaced output is removed now; interrupted, the handler finishes the job.
        let aside = aside.map(|a| {
            let tracked = registry.add(&a);
            (a, tracked)
        });
        drop(registry);
        if let Some((aside, _tracked)) = aside
            && let Err(e) = std::fs::remove_dir_all(&aside)
        {
            log::warn!("the replaced output {} stays: {e}", aside.display());
        }
        Ok(())
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        if self.tracked.is_some() {
            let _ = std::fs::remove_dir_all(&self.temp);
        }
    }
}

/// A folder that exports go into file by file (the viewer's export folder): created with a marker
/// when new, used when it carries the marker (or is empty), refused otherwise.
#[derive(Debug)]
pub struct ExportFolder;

impl ExportFolder {
    /// Makes `folder` ready for exports by `tool` and returns it.
    pub fn open(folder: &Path, tool: &str) -> Result<PathBuf> {
        if let Existing::Replaceable = inspect(folder, true)?
            && marker::is_ours(folder)
        {
            return Ok(folder.to_path_buf());
        }
        std::fs::create_dir_all(folder).map_err(|e| FsError::io(folder, e))?;
        let mark = serde_json::Value::Object(marker::fields(tool));
        let text = serde_json::to_string_pretty(&mark).expect("a JSON map serializes");
        crate::write_atomic(&folder.join(marker::FILE), text.as_bytes())?;
        Ok(folder.to_path_buf())
    }
}

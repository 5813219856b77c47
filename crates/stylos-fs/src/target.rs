//! Which output paths are refused outright: those that name, or hold, folders of the user's own.
use std::path::{Component, Path, PathBuf};

use crate::error::{FsError, Result};

/// Refuses an output path that is empty, ends in `.`, `..` or `/`, or resolves to the filesystem
/// root, the home folder, or the current folder or one above it (or above the home folder).
/// Returns the path resolved to an absolute one (symbolic links in its existing part resolved).
pub fn check_target(path: &Path) -> Result<PathBuf> {
    match path.components().next_back() {
        None => return Err(FsError::reserved(path, "an empty path")),
        Some(Component::Normal(_)) => {}
        Some(Component::CurDir) => return Err(FsError::reserved(path, "the current folder")),
        Some(Component::ParentDir) => {
            return Err(FsError::reserved(path, "a path ending in `..`"));
        }
        Some(Component::RootDir | Component::Prefix(_)) => {
            return Err(FsError::reserved(path, "the filesystem root"));
        }
    }
    let resolved = resolve(path)?;
    if resolved.parent().is_none() {
        return Err(FsError::reserved(path, "the filesystem root"));
    }
    if let Some(home) = home_folder() {
        if home == resolved {
            return Err(FsError::reserved(path, "your home folder"));
        }
        if home.starts_with(&resolved) {
            return Err(FsError::reserved(
                path,
                "a folder that holds your home folder",
            ));
        }
    }
    if let Ok(cwd) = std::env::current_dir().and_then(|d| d.canonicalize())
        && cwd.starts_with(&resolved)
    {
        return Err(FsError::reserved(
            path,
            "the current folder or one that holds it",
        ));
    }
    Ok(resolved)
}

/// `path` made absolute with every `..` applied to the real folder before it (symbolic links
/// resolved), and its longest existing prefix canonicalized.
fn resolve(path: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(path).map_err(|e| FsError::io(path, e))?;
    let mut lexical = PathBuf::new();
    for part in abs.components() {
        match part {
            Component::ParentDir => {
                lexical = lexical.canonicalize().unwrap_or(lexical);
                lexical.pop();
            }
            Component::CurDir => {}
            other => lexical.push(other),
        }
    }
    let mut existing = lexical.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(base) = existing.canonicalize() {
            return Ok(rest.iter().rev().fold(base, |p, name| p.join(name)));
        }
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name);
                existing = parent;
            }
            _ => return Ok(lexical),
        }
    }
}

fn home_folder() -> Option<PathBuf> {
    let var = if cfg!(windows) { "USERPROFILE" } else { "HOME" };
    let home = std::env::var_os(var).filter(|h| !h.is_empty())?;
    PathBuf::from(home).canonicalize().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_user_folders_are_refused() {
        for p in ["", ".", "..", "/", "./", "a/..", "../..", "/.."] {
            let e = check_target(Path::new(p)).expect_err(p);
            assert!(matches!(e, FsError::Reserved { .. }), "{p}: {e}");
        }
        let cwd = std::env::current_dir().unwrap();
        for p in [cwd.clone(), cwd.parent().unwrap().to_path_buf()] {
            assert!(check_target(&p).is_err(), "{}", p.display());
        }
        if let Some(home) = home_folder() {
            assert!(check_target(&home).is_err());
        }
    }

    #[test]
    fn new_folders_are_accepted_and_resolved() {
        let cwd = std::env::current_dir().unwrap().canonicalize().unwrap();
        assert_eq!(
            check_target(Path::new("some-out")).unwrap(),
            cwd.join("some-out")
        );
        assert_eq!(
            check_target(Path::new("missing/../other-out")).unwrap(),
            cwd.join("other-out")
        );
    }
}

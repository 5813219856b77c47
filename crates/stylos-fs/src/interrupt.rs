//! Cleanup on Ctrl-C: the temporary files and folders this crate makes are registered while they
//! exist, and the handler [`install`]ed by a binary removes them and exits with status 130.
//!
//! The registry lock is held while a temporary path is created and while a finished folder is
//! renamed into place, so the handler never sees a path half-registered or a rename half-done: it
//! waits for them, then removes what is still temporary. Earlier outputs are never touched.
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The exit status after an interruption (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: i32 = 130;

#[derive(Default)]
pub(crate) struct Registry {
    next: u64,
    paths: Vec<(u64, PathBuf)>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    paths: Vec::new(),
});

pub(crate) fn lock() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|p| p.into_inner())
}

/// A registered temporary path; dropping it only unregisters (removal is the owner's job).
#[derive(Debug)]
pub(crate) struct Tracked {
    id: u64,
}

impl Registry {
    /// Runs `create` (which makes `path`) and registers `path` if it succeeded.
    pub(crate) fn create(
        &mut self,
        path: &Path,
        create: impl FnOnce() -> std::io::Result<()>,
    ) -> std::io::Result<Tracked> {
        create()?;
        Ok(self.add(path))
    }

    pub(crate) fn add(&mut self, path: &Path) -> Tracked {
        self.next += 1;
        self.paths.push((self.next, path.to_path_buf()));
        Tracked { id: self.next }
    }

    /// Unregisters `tracked` while the lock is held (dropping it would lock again).
    pub(crate) fn release(&mut self, tracked: Tracked) {
        self.forget(tracked.id);
        std::mem::forget(tracked);
    }

    fn forget(&mut self, id: u64) {
        self.paths.retain(|(i, _)| *i != id);
    }
}

impl Drop for Tracked {
    fn drop(&mut self) {
        lock().forget(self.id);
    }
}

/// Removes every registered temporary path (deepest first), returning what was removed.
#[cfg(not(target_arch = "wasm32"))]
fn remove_all(registry: &mut Registry) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    for (_, path) in registry.paths.drain(..).rev() {
        let gone = match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => {
                // A writer thread may add a file while the folder is being removed: try again.
                (0..3).any(|_| std::fs::remove_dir_all(&path).is_ok())
            }
            Ok(_) => std::fs::remove_file(&path).is_ok(),
            Err(_) => false,
        };
        if gone {
            removed.push(path);
        }
    }
    removed
}

/// Installs the Ctrl-C / SIGTERM / SIGHUP handler: it removes every temporary path still
/// registered, says so on stderr and exits with [`EXIT_INTERRUPTED`]. Call once, at the start of a
/// binary; later calls do nothing.
#[cfg(not(target_arch = "wasm32"))]
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let result = ctrlc::set_handler(|| {
            let mut registry = lock();
            let removed = remove_all(&mut registry);
            match removed.len() {
                0 => eprintln!("interrupted"),
                _ => eprintln!(
                    "interrupted; removed the unfinished {}",
                    removed
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
            std::process::exit(EXIT_INTERRUPTED);
        });
        if let Err(e) = result {
            log::warn!("no Ctrl-C handler ({e}); an interrupted run may leave temporary files");
        }
    });
}

/// In the browser nothing is written to disk, so there is nothing to clean up.
#[cfg(target_arch = "wasm32")]
pub fn install() {}

/// The temporary paths registered now (for tests).
pub fn pending() -> Vec<PathBuf> {
    lock().paths.iter().map(|(_, p)| p.clone()).collect()
}

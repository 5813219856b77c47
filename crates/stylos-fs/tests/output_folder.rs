//! Output folders and atomic files in a scratch folder with sentinel files: nothing of the user's
//! is ever removed, and only Stylos-rs outputs are replaced.
use std::path::{Path, PathBuf};

use stylos_fs::{ExportFolder, FsError, OutputFolder, marker, write_atomic};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stylos-fs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sentinel(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("keep-me.txt");
    std::fs::write(&p, "user data").unwrap();
    p
}

fn ours(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let mark = serde_json::Value::Object(marker::fields("test"));
    std::fs::write(dir.join(marker::FILE), mark.to_string()).unwrap();
}

/// Names left beside `dir`'s entries that look temporary.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".old-") || n.contains(".tmp-"))
        .collect()
}

#[test]
fn a_new_folder_is_built_aside_and_renamed_into_place() {
    let dir = scratch("new");
    let out = dir.join("out");
    let f = OutputFolder::begin(&out, false).unwrap();
    assert_ne!(f.path(), out.as_path());
    assert!(
        f.path()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("out.partial-")
    );
    std::fs::write(f.path().join("a.txt"), "a").unwrap();
    assert!(!out.exists());
    f.commit().unwrap();
    assert_eq!(std::fs::read_to_string(out.join("a.txt")).unwrap(), "a");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_folder_dropped_uncommitted_leaves_nothing() {
    let dir = scratch("drop");
    let out = dir.join("out");
    let f = OutputFolder::begin(&out, false).unwrap();
    let temp = f.path().to_path_buf();
    std::fs::write(temp.join("a.txt"), "a").unwrap();
    assert!(stylos_fs::interrupt::pending().contains(&temp));
    drop(f);
    assert!(!temp.exists() && !out.exists());
    assert!(!stylos_fs::interrupt::pending().contains(&temp));
}

#[test]
fn folders_of_the_user_are_never_replaced() {
    let dir = scratch("user");
    let user = dir.join("photos");
    let keep = sentinel(&user);
    for overwrite in [false, true] {
        let e = OutputFolder::begin(&user, overwrite).unwrap_err();
        assert!(matches!(e, FsError::NotOurs { .. }), "{e}");
        assert!(e.to_string().contains("photos"), "{e}");
    }
    // A file, and a symbolic link to the user's folder.
    let file = dir.join("notes.txt");
    std::fs::write(&file, "n").unwrap();
    assert!(matches!(
        OutputFolder::begin(&file, true).unwrap_err(),
        FsError::Reserved { .. }
    ));
    #[cfg(unix)]
    {
        let link = dir.join("link");
        std::os::unix::fs::symlink(&user, &link).unwrap();
        assert!(OutputFolder::begin(&link, true).is_err());
    }
    assert!(keep.exists() && file.exists());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_previous_output_is_replaced_only_with_overwrite() {
    let dir = scratch("replace");
    let out = dir.join("out");
    ours(&out);
    std::fs::write(out.join("old.txt"), "old").unwrap();
    let e = OutputFolder::begin(&out, false).unwrap_err();
    assert!(matches!(e, FsError::Exists { .. }), "{e}");
    let f = OutputFolder::begin(&out, true).unwrap();
    std::fs::write(f.path().join("new.txt"), "new").unwrap();
    // Until the commit the previous output is untouched.
    assert!(out.join("old.txt").exists());
    f.commit().unwrap();
    assert!(out.join("new.txt").exists() && !out.join("old.txt").exists());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_folder_that_became_the_users_before_the_commit_is_kept() {
    let dir = scratch("race");
    let out = dir.join("out");
    ours(&out);
    let f = OutputFolder::begin(&out, true).unwrap();
    std::fs::remove_file(out.join(marker::FILE)).unwrap();
    let keep = sentinel(&out);
    assert!(matches!(f.commit().unwrap_err(), FsError::NotOurs { .. }));
    assert!(keep.exists());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_marker_must_say_stylos_rs() {
    let dir = scratch("marker");
    for (text, expected) in [
        (r#"{"generator": "stylos-rs"}"#, true),
        (r#"{"generator": "other"}"#, false),
        (r#"{"args": "x"}"#, false),
        ("not json", false),
    ] {
        std::fs::write(dir.join(marker::FILE), text).unwrap();
        assert_eq!(marker::is_ours(&dir), expected, "{text}");
    }
}

#[test]
fn export_folders_are_marked_and_foreign_ones_refused() {
    let dir = scratch("export");
    let exports = dir.join("exports");
    ExportFolder::open(&exports, "viewer").unwrap();
    assert!(marker::is_ours(&exports));
    write_atomic(&exports.join("view.png"), b"png").unwrap();
    ExportFolder::open(&exports, "viewer").unwrap();
    assert!(exports.join("view.png").exists());
    let user = dir.join("mine");
    let keep = sentinel(&user);
    assert!(ExportFolder::open(&user, "viewer").is_err());
    assert!(keep.exists() && !user.join(marker::FILE).exists());
    // An empty folder is taken (and marked).
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    ExportFolder::open(&empty, "viewer").unwrap();
    assert!(marker::is_ours(&empty));
}

#[test]
fn atomic_files_replace_whole_and_leave_no_temporary() {
    let dir = scratch("atomic");
    let p = dir.join("scene.ply");
    write_atomic(&p, b"one").unwrap();
    write_atomic(&p, b"two").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"two");
    // A failing writer leaves the old file and no temporary.
    let e = stylos_fs::write_atomic_with(&p, |w| {
        use std::io::Write;
        w.write_all(b"half")?;
        Err(std::io::Error::other("disk full"))
    })
    .unwrap_err();
    assert!(e.to_string().contains("scene.ply"), "{e}");
    assert_eq!(std::fs::read(&p).unwrap(), b"two");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // A folder cannot be written over.
    assert!(write_atomic(&dir, b"x").is_err());
}

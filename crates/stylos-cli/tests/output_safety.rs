//! `render` never loses a user's files: refused output folders, replacement of its own outputs
//! only, Ctrl-C mid-run, and byte-identical outputs from two identical runs.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A small run: two views of 64², two orbit frames.
const SMALL: [&str; 6] = ["--views", "2", "--size", "64x64", "--frames", "2"];

fn render(cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_render"));
    c.current_dir(cwd)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("stylos-safety-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&p).ok();
    std::fs::create_dir_all(&p).unwrap();
    p
}

/// A file and a sub-folder with a file, each holding its own path.
fn sentinels(dir: &Path) -> Vec<PathBuf> {
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let files = vec![dir.join("keep.txt"), dir.join("sub").join("keep.txt")];
    for f in &files {
        std::fs::write(f, f.display().to_string()).unwrap();
    }
    files
}

fn assert_kept(files: &[PathBuf]) {
    for f in files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(text, f.display().to_string(), "{} changed", f.display());
    }
}

/// Entries of `dir` whose names say they are temporary.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial") || n.contains(".old-") || n.contains(".tmp-"))
        .collect()
}

/// stderr without the driver's and the logger's own lines.
fn messages(out: &Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(str::to_string)
        .collect()
}

#[test]
fn refused_output_folders_lose_nothing_and_fail_in_one_line_before_the_gpu() {
    let root = scratch("refused");
    let home = root.join("home");
    let work = home.join("work");
    let mut kept = sentinels(&root);
    kept.extend(sentinels(&home));
    kept.extend(sentinels(&work));
    // A folder of the user's, not marked as a Stylos-rs output.
    let theirs = work.join("renders");
    kept.extend(sentinels(&theirs));
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--out".into(), ".".into()], "current folder"),
        (vec!["--out".into(), "..".into()], "`..`"),
        (
            vec!["--out".into(), home.display().to_string()],
            "home folder",
        ),
        (vec!["--out".into(), "/".into()], "filesystem root"),
        (
            vec!["--out".into(), root.display().to_string()],
            "holds your home folder",
        ),
        (
            vec!["--out".into(), "renders".into()],
            "not a Stylos-rs output",
        ),
        (
            vec!["--out".into(), "renders".into(), "--overwrite".into()],
            "not a Stylos-rs output",
        ),
        (
            vec!["--out".into(), "keep.txt".into(), "--overwrite".into()],
            "not a folder",
        ),
        (
            vec!["--out".into(), ".".into(), "--overwrite".into()],
            "current folder",
        ),
        (
            vec!["--out".into(), "..".into(), "--overwrite".into()],
            "`..`",
        ),
        (
            vec!["--builtin-style".into(), "26".into()],
            "26 is not in 0..26",
        ),
        (vec!["--size".into(), "250x250".into()], "multiples of 4"),
    ];
    for (args, expected) in cases {
        let t = Instant::now();
        let out = render(&work)
            .args(&args)
            .env("HOME", &home)
            .output()
            .unwrap();
        let elapsed = t.elapsed();
        let lines = messages(&out);
        let code = out.status.code();
        assert!(
            matches!(code, Some(1) | Some(2)),
            "{args:?}: exit {code:?}, {lines:?}"
        );
        assert_eq!(lines.len(), 1, "{args:?}: not one line: {lines:?}");
        assert!(lines[0].starts_with("error: "), "{args:?}: {lines:?}");
        assert!(lines[0].contains(expected), "{args:?}: {lines:?}");
        assert!(
            elapsed < Duration::from_secs(1),
            "{args:?}: took {elapsed:?} to refuse"
        );
        assert_kept(&kept);
        for dir in [&root, &home, &work] {
            assert!(temporaries(dir).is_empty(), "{:?}", temporaries(dir));
        }
    }
    std::fs::remove_dir_all(&root).ok();
}

/// The files of an output folder (relative path → bytes), without `run.json` (it holds times).
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else if p.file_name().unwrap() != "run.json" {
                let rel = p.strip_prefix(base).unwrap().display().to_string();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

#[test]
fn two_runs_give_byte_identical_outputs_and_overwrite_replaces_only_our_own() {
    let root = scratch("repro");
    let kept = sentinels(&root);
    let run = |out: &str, extra: &[&str]| {
        let o = render(&root)
            .args(SMALL)
            .args(["--out", out])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{out}: {:?}", messages(&o));
    };
    run("a", &[]);
    run("b", &[]);
    let (a, b) = (contents(&root.join("a")), contents(&root.join("b")));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    for f in [
        "scene.ply",
        "orbit.gif",
        "sheet.png",
        "frames/0000.png",
        "frames/0001.exr",
    ] {
        assert!(names.contains(&f), "{f} missing from {names:?}");
    }
    assert_eq!(a.len(), b.len());
    for ((na, da), (nb, db)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(da == db, "{na} differs between two identical runs");
    }
    // A previous output is replaced with --overwrite (and only with it).
    let again = render(&root)
        .args(SMALL)
        .args(["--out", "a"])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(1));
    assert!(messages(&again)[0].contains("already exists"));
    std::fs::write(root.join("a").join("stale.txt"), "from before").unwrap();
    run("a", &["--overwrite", "--builtin-style", "3"]);
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("a/run.json")).unwrap()).unwrap();
    assert_eq!(run_json["generator"], "stylos-rs");
    assert_eq!(run_json["args"]["builtin_style"], 3);
    assert_eq!(run_json["args"]["size"], "64x64");
    assert!(!root.join("a/stale.txt").exists());
    assert_kept(&kept);
    assert!(temporaries(&root).is_empty(), "{:?}", temporaries(&root));
    std::fs::remove_dir_all(&root).ok();
}

#[cfg(unix)]
#[test]
fn ctrl_c_mid_run_removes_the_unfinished_folder_and_keeps_the_previous_output() {
    let root = scratch("sigint");
    let kept = sentinels(&root);
    // A previous output, to be replaced by the interrupted run.
    let out = root.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let marker = r#"{"generator": "stylos-rs", "note": "the earlier run"}"#;
    std::fs::write(out.join("run.json"), marker).unwrap();
    std::fs::write(out.join("scene.ply"), "the earlier scene").unwrap();
    let mut child = render(&root)
        .args([
            "--views",
            "4",
            "--size",
            "128x128",
            "--out",
            "out",
            "--overwrite",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the temporary folder exists (the run takes seconds from there).
    let t = Instant::now();
    while !std::fs::read_dir(&root).unwrap().any(|e| {
        e.unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".partial-")
    }) {
        assert!(t.elapsed() < Duration::from_secs(60), "no temporary folder");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(temporaries(&root).is_empty(), "{:?}", temporaries(&root));
    assert_eq!(
        std::fs::read_to_string(out.join("run.json")).unwrap(),
        marker
    );
    assert_eq!(
        std::fs::read_to_string(out.join("scene.ply")).unwrap(),
        "the earlier scene"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 2);
    assert_kept(&kept);
    std::fs::remove_dir_all(&root).ok();
}

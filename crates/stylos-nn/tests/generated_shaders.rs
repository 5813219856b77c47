//! The generated conv kernels (`conv2d_row9*.wgsl`, `conv2d_3x3_subgroup.wgsl`, the `*_texture.wgsl` and
//! `*_fused.wgsl` kernels, the CPU-adapter 1x1 kernels) are what their generators in `tools/` write, so an edit to a generator or to `conv2d_3x3.wgsl` cannot leave a
//! stale copy behind. Needs `python3` (skipped with a line without it).
use std::process::Command;

#[test]
fn generated_kernels_are_up_to_date() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("python3 is not installed; skipping the generated-shader check");
        return;
    }
    let tools = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tools");
    // In order: the texture kernels are made from the subgroup ones.
    for script in [
        "gen_conv_wide_row.py",
        "gen_conv3x3_subgroup.py",
        "gen_conv_texture.py",
        "gen_conv1x1.py",
    ] {
        let out = Command::new("python3")
            .arg(format!("{tools}/{script}"))
            .arg("--check")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{script}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

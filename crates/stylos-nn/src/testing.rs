//! Helpers shared by the tests and benchmarks: a device, random data, tolerant comparison.
use rand::{Rng, SeedableRng, rngs::StdRng};
use stylos_gpu::{GpuContext, GpuOptions};

/// The adapter the tests run on (lavapipe in CI).
pub fn test_ctx() -> GpuContext {
    GpuContext::new(&GpuOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Whether this adapter takes the texture kernels (CPU adapters with 8-lane subgroups).
pub fn takes_texture_kernels(ctx: &GpuContext) -> bool {
    ctx.is_cpu() && ctx.caps.subgroups && ctx.caps.subgroup_min_size >= 8
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Uniform values in [-scale, scale].
pub fn random_vec(rng: &mut StdRng, n: usize, scale: f32) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-scale..=scale)).collect()
}

/// Panics with the worst element when `|got - want| > atol + rtol * |want|` anywhere.
pub fn assert_close(got: &[f32], want: &[f32], atol: f32, rtol: f32, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let mut worst: Option<(usize, f32)> = None;
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        let excess = (g - w).abs() - (atol + rtol * w.abs());
        // Written so that NaN counts as a failure.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let fails = !(excess <= 0.0);
        if fails && worst.is_none_or(|(_, e)| excess > e || excess.is_nan()) {
            worst = Some((i, excess));
        }
    }
    if let Some((i, _)) = worst {
        panic!(
            "{what}: element {i} is {} but the reference is {} (atol {atol}, rtol {rtol})",
            got[i], want[i]
        );
    }
}

/// Largest absolute difference.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// The reference file `rel` under `$STYLOS_REFERENCE` (default: `shared/reference` beside the
/// workspace), or `None` after one line saying it is absent. With `STYLOS_REQUIRE_REFERENCE=1` an
/// absent file is a failure instead.
pub fn reference_path(rel: &str) -> Option<std::path::PathBuf> {
    let root = std::env::var_os("STYLOS_REFERENCE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/reference"
            ))
        });
    let path = root.join(rel);
    if path.exists() {
        return Some(path);
    }
    assert!(
        !std::env::var("STYLOS_REQUIRE_REFERENCE").is_ok_and(|v| v == "1"),
        "STYLOS_REQUIRE_REFERENCE=1 but {} is missing",
        path.display()
    );
    println!(
        "skipping: no reference data at {} (set STYLOS_REFERENCE)",
        path.display()
    );
    None
}

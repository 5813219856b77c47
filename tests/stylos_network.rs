//! The Stylos network facade on a tiny reference checkpoint: too large a run is refused up front
//! with a message that says what to change.
use stylos::gpu::{GpuContext, GpuOptions};
use stylos::pipeline::network::StylosNetwork;

#[test]
fn runs_that_cannot_fit_are_refused_before_they_start() {
    let Some(case) = stylos::nn::testing::reference_path("stylos/tiny-global") else {
        return;
    };
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let net = StylosNetwork::open(&ctx, &case).unwrap();
    assert!(net.check_fits(&ctx, 2, (448, 448)).is_ok());
    let e = net
        .check_fits(&ctx, 5000, (448, 448))
        .unwrap_err()
        .to_string();
    assert!(e.contains("5000 views") && e.contains("use at most"), "{e}");
    let e = net
        .check_fits(&ctx, 1, (14 * 400, 14 * 400))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("smaller photos") || e.contains("use at most"),
        "{e}"
    );
    assert!(net.weight_bytes > 0);
}

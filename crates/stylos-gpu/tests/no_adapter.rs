//! With no Vulkan driver visible and only Vulkan allowed, opening a device is a clear error, not a panic.
//! (Its own test binary, so the environment change cannot reach other tests.)
use stylos_gpu::{GpuContext, GpuError, GpuOptions};

#[test]
fn no_adapter_is_a_clear_error() {
    // SAFETY: this test binary has a single test, so no other thread reads the environment.
    unsafe {
        std::env::set_var("VK_ICD_FILENAMES", "/nonexistent/icd.json");
        std::env::set_var("VK_DRIVER_FILES", "/nonexistent/icd.json");
    }
    let options = GpuOptions {
        backends: Some(stylos_gpu::wgpu::Backends::VULKAN),
        ..Default::default()
    };
    let err = match GpuContext::new(&options) {
        Ok(ctx) => panic!("expected no adapter, got {}", ctx.describe()),
        Err(e) => e,
    };
    assert!(matches!(err, GpuError::NoAdapter { .. }), "{err:?}");
    let message = err.to_string();
    assert!(!message.contains('\n'), "one line: {message}");
    assert!(
        message.contains("apt-get install mesa-vulkan-drivers"),
        "{message}"
    );
    assert!(message.contains("Vulkan"), "{message}");
}

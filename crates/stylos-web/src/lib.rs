//! The web demo's wasm module: `start(canvasId)` runs the viewer in that canvas (see `www/`).
//! Everything runs in the browser on WebGPU; nothing is sent anywhere.
#[cfg(target_arch = "wasm32")]
pub use stylos_viewer::web::start;

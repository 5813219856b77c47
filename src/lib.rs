pub use stylos_gpu;
pub use stylos_nn;

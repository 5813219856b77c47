//! The networks of Stylos-rs, built on the WGSL ops of `stylos-nn`.
//!
//! * [`default_style`]: the small pretrained style networks shipped inside the project (Ghiasi et al.
//!   2017 arbitrary-image stylization, Dumoulin et al. 2017 26-style network), so that stylization
//!   works on a fresh machine without the paper's 3.5 GB checkpoint.
//! * [`stylos`]: the paper's model (configuration, checkpoint schema and loading so far).
pub mod default_style;
pub mod stylos;

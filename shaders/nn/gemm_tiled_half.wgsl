// stylos-nn: GEMM, tiled kernel, half weights. out = act(x·Wᵀ + bias) + res; x [batch, m, k], W [n, k].
//!include nn/gemm/tiled.part.wgsl
//!include nn/gemm/w_half.part.wgsl
//!include nn/gemm/io.part.wgsl
//!include nn/gemm/epilogue.part.wgsl
//!include nn/common/activation.wgsl

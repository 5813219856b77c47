// stylos-nn: GEMM, subgroup kernel, f32 weights. out = act(x·Wᵀ + bias) + res; x [batch, m, k], W [n, k].
//!include nn/gemm/subgroup.part.wgsl
//!include nn/gemm/w_f32.part.wgsl
//!include nn/gemm/io.part.wgsl
//!include nn/gemm/epilogue.part.wgsl
//!include nn/common/activation.wgsl

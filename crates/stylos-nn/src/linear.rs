//! GEMM / linear layer: `out = act(x·Wᵀ + bias) + residual`, W stored as f32, f16 or bf16.
#[cfg(test)]
use stylos_gpu::GpuContext;
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::{activation::Activation, params::Params};

/// Which kernel runs the product. `Auto` picks the fastest one the adapter supports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GemmKernel {
    #[default]
    Auto,
    /// Portable register-blocked kernel (k a multiple of 4).
    Tiled,
    /// 8-lane subgroup kernel (lavapipe and other 8-wide adapters; k a multiple of 4).
    Subgroup,
    /// One output per invocation; any k.
    AnyK,
}

/// Optional parts of a linear layer.
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearOptions<'a> {
    /// `[n]`, added before the activation.
    pub bias: Option<&'a Tensor>,
    pub activation: Activation,
    /// Same shape as the output, added after the activation.
    pub residual: Option<&'a Tensor>,
    pub kernel: GemmKernel,
}

/// `x [.., m, k] · W [n, k]ᵀ` (one W for all rows), or `x [b, m, k] · W [b, n, k]ᵀ` per batch.
/// Output `[.., m, n]`.
pub fn linear(b: &mut Batch, x: &Tensor, w: &Tensor, opts: LinearOptions) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "linear input")?;
    if !matches!(w.dtype(), DType::F32 | DType::F16 | DType::BF16) {
        return Err(GpuError::DType(format!(
            "linear weights must be f32, f16 or bf16, got {:?}",
            w.dtype()
        )));
    }
    let xs = x.shape();
    let ws = w.shape();
    if xs.is_empty() || !(ws.len() == 2 || ws.len() == 3) {
        return Err(GpuError::Shape(format!(
            "linear: x {xs:?}, W {ws:?} (W must be [n, k] or [batch, n, k])"
        )));
    }
    let k = xs[xs.len() - 1];
    let (n, wk) = (ws[ws.len() - 2], ws[ws.len() - 1]);
    if wk != k || k == 0 || n == 0 {
        return Err(GpuError::Shape(format!(
            "linear: x {xs:?} has k = {k} but W {ws:?} has k = {wk}"
        )));
    }
    let (batches, m, w_batch_stride) = if ws.len() == 3 {
        if xs.len() != 3 || xs[0] != ws[0] {
            return Err(GpuError::Shape(format!(
                "batched linear: x {xs:?} must be [{}, m, {k}]",
                ws[0]
            )));
        }
        (ws[0], xs[1], n * k)
    } else {
        (1, x.numel() / k, 0)
    };
    let mut out_shape = xs.to_vec();
    *out_shape.last_mut().expect("x has a last dimension") = n;
    let ctx = b.ctx();
    if let Some(bias) = opts.bias {
        bias.expect_dtype(DType::F32, "linear bias")?;
        if bias.numel() != n {
            return Err(GpuError::Shape(format!(
                "linear bias has {} values, expected {n}",
                bias.numel()
            )));
        }
    }
    if let Some(r) = opts.residual {
        r.expect_dtype(DType::F32, "linear residual")?;
        if r.shape() != out_shape.as_slice() {
            return Err(GpuError::Shape(format!(
                "linear residual {:?} must match the output {out_shape:?}",
                r.shape()
            )));
        }
    }
    let out = Tensor::zeros(ctx, &out_shape, DType::F32)?;
    if m == 0 {
        return Ok(out);
    }
    let placeholder = ctx.placeholder();
    let bias = opts.bias.unwrap_or(&placeholder);
    let residual = opts.residual.unwrap_or(&placeholder);
    let params = Params::new()
        .u(m)
        .u(n)
        .u(k)
        .u(opts.activation.code() as usize)
        .u(opts.bias.is_some() as usize)
        .u(opts.residual.is_some() as usize)
        .u(w_batch_stride)
        .u(0);

    const SMALL_OUTPUT: usize = 8192;
    const SMALL_WORK: usize = 1 << 22;
    let eight_wide =
        ctx.caps.subgroups && ctx.caps.subgroup_min_size == 8 && ctx.caps.subgroup_max_size == 8;
    let kernel = match opts.kernel {
        GemmKernel::Auto if !k.is_multiple_of(4) => GemmKernel::AnyK,
        // Small products (style heads): one invocation per output beats a tile mostly empty (the
        // subgroup kernel's 32 × 512 tile costs 0.27 ms on lavapipe for [1, 100] × [100, 32], one per
        // output 0.11 ms). Long dot products still want the tiles: [1, 2048] × [2048, 8192] takes
        // 43 ms one per output, 24 ms on the subgroup kernel.
        GemmKernel::Auto
            if m * n * batches <= SMALL_OUTPUT && m * n * k * batches <= SMALL_WORK =>
        {
            GemmKernel::AnyK
        }
        GemmKernel::Auto if eight_wide => GemmKernel::Subgroup,
        GemmKernel::Auto => GemmKernel::Tiled,
        GemmKernel::Subgroup if !eight_wide => {
            return Err(GpuError::Shape(
                "the subgroup GEMM kernel needs 8-lane subgroups".into(),
            ));
        }
        GemmKernel::Tiled | GemmKernel::Subgroup if !k.is_multiple_of(4) => {
            return Err(GpuError::Shape(format!(
                "vector GEMM kernels need k % 4 == 0, got k = {k}"
            )));
        }
        other => other,
    };
    let half_kind = [("HALF_KIND", w.dtype().weight_code() as f64)];
    let suffix = if w.dtype() == DType::F32 {
        "f32"
    } else {
        "half"
    };
    let constants: &[(&str, f64)] = if w.dtype() == DType::F32 {
        &[]
    } else {
        &half_kind
    };
    let (file, entry, grid) = match kernel {
        GemmKernel::Tiled => (
            format!("nn/gemm_tiled_{suffix}.wgsl"),
            "gemm_tiled",
            tile_grid(n, m, batches, 64, 64)?,
        ),
        GemmKernel::Subgroup => (
            format!("nn/gemm_subgroup_{suffix}.wgsl"),
            "gemm_subgroup",
            tile_grid(n, m, batches, 32, 512)?,
        ),
        _ => {
            let g = Grid::cover((m * n) as u64, 64);
            (
                "nn/gemm_any_k.wgsl".to_string(),
                "gemm_any_k",
                Grid([g.0[0], g.0[1], batches as u32]),
            )
        }
    };
    let constants: Vec<(&str, f64)> = if kernel == GemmKernel::AnyK {
        vec![("WDTYPE", w.dtype().weight_code() as f64)]
    } else {
        constants.to_vec()
    };
    let k = ctx.kernel(&file, entry, &constants)?;
    b.dispatch(&k, params.bytes(), &[x, w, bias, residual, &out], grid)?;
    Ok(out)
}

fn tile_grid(n: usize, m: usize, batches: usize, tile_m: usize, tile_n: usize) -> Result<Grid> {
    let (gx, gy) = (n.div_ceil(tile_n), m.div_ceil(tile_m));
    let max = stylos_gpu::wgpu::Limits::default().max_compute_workgroups_per_dimension as usize;
    if gx > max || gy > max || batches > max {
        return Err(GpuError::Shape(format!(
            "GEMM of {m}×{n} in {batches} batches needs more workgroups than one dispatch allows"
        )));
    }
    Ok(Grid::xyz(gx as u32, gy as u32, batches as u32))
}

/// CPU reference (f64 accumulation).
pub mod cpu {
    use crate::activation::Activation;

    /// `x [batches·m, k]`, `w [n, k]` or `[batches, n, k]` (`w_batched`), output `[batches·m, n]`.
    #[allow(clippy::too_many_arguments)]
    pub fn linear(
        x: &[f32],
        w: &[f32],
        bias: Option<&[f32]>,
        residual: Option<&[f32]>,
        act: Activation,
        batches: usize,
        m: usize,
        n: usize,
        k: usize,
        w_batched: bool,
    ) -> Vec<f32> {
        let mut out = vec![0.0; batches * m * n];
        for bt in 0..batches {
            let wb = if w_batched {
                &w[bt * n * k..(bt + 1) * n * k]
            } else {
                w
            };
            for i in 0..m {
                let xr = &x[(bt * m + i) * k..(bt * m + i + 1) * k];
                for j in 0..n {
                    let wr = &wb[j * k..(j + 1) * k];
                    let mut acc: f64 = xr.iter().zip(wr).map(|(&a, &b)| a as f64 * b as f64).sum();
                    if let Some(b) = bias {
                        acc += b[j] as f64;
                    }
                    let o = (bt * m + i) * n + j;
                    let mut v = act.apply(acc as f32);
                    if let Some(r) = residual {
                        v += r[o];
                    }
                    out[o] = v;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    fn round_to(data: &[f32], dtype: DType) -> Vec<f32> {
        data.iter()
            .map(|&v| match dtype {
                DType::F16 => half::f16::from_f32(v).to_f32(),
                DType::BF16 => half::bf16::from_f32(v).to_f32(),
                _ => v,
            })
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn check(
        ctx: &GpuContext,
        kernel: GemmKernel,
        dtype: DType,
        m: usize,
        n: usize,
        k: usize,
        batches: usize,
        w_batched: bool,
        seed: u64,
    ) {
        if kernel == GemmKernel::Subgroup
            && !(ctx.caps.subgroups
                && ctx.caps.subgroup_min_size == 8
                && ctx.caps.subgroup_max_size == 8)
        {
            return;
        }
        let mut r = rng(seed);
        let x = random_vec(&mut r, batches * m * k, 1.0);
        let nw = if w_batched { batches * n * k } else { n * k };
        let w = random_vec(&mut r, nw, 1.0);
        let bias = random_vec(&mut r, n, 1.0);
        let res = random_vec(&mut r, batches * m * n, 1.0);
        let tx = Tensor::from_f32(ctx, &[batches, m, k], &x).unwrap();
        let wshape: Vec<usize> = if w_batched {
            vec![batches, n, k]
        } else {
            vec![n, k]
        };
        let tw = Tensor::from_f32_as(ctx, &wshape, &w, dtype).unwrap();
        let tb = Tensor::from_f32(ctx, &[n], &bias).unwrap();
        let tr = Tensor::from_f32(ctx, &[batches, m, n], &res).unwrap();
        let mut batch = Batch::new(ctx);
        let plain = linear(
            &mut batch,
            &tx,
            &tw,
            LinearOptions {
                kernel,
                ..Default::default()
            },
        )
        .unwrap();
        let opts = LinearOptions {
            bias: Some(&tb),
            activation: Activation::Gelu,
            residual: Some(&tr),
            kernel,
        };
        let fused = linear(&mut batch, &tx, &tw, opts).unwrap();
        batch.submit().unwrap();
        let got = ctx.read_all(&[&plain, &fused]).unwrap();
        let wr = round_to(&w, dtype);
        let want_plain = cpu::linear(
            &x,
            &wr,
            None,
            None,
            Activation::None,
            batches,
            m,
            n,
            k,
            w_batched,
        );
        let want_fused = cpu::linear(
            &x,
            &wr,
            Some(&bias),
            Some(&res),
            Activation::Gelu,
            batches,
            m,
            n,
            k,
            w_batched,
        );
        let tol = 1e-5 * (k as f32).sqrt() * 4.0;
        let what = format!(
            "{kernel:?} {dtype:?} m={m} n={n} k={k} batches={batches} w_batched={w_batched}"
        );
        assert_close(&got[0], &want_plain, tol, 1e-5, &what);
        assert_close(&got[1], &want_fused, tol, 1e-5, &format!("{what} fused"));
    }

    const SHAPES: [(usize, usize, usize); 6] = [
        (1, 1, 4),
        (1, 7, 12),
        (33, 65, 20),
        (64, 64, 64),
        (70, 31, 132),
        (5, 130, 8),
    ];

    #[test]
    fn tiled_kernel_matches_cpu() {
        let ctx = test_ctx();
        for (i, &(m, n, k)) in SHAPES.iter().enumerate() {
            for dtype in [DType::F32, DType::F16, DType::BF16] {
                check(&ctx, GemmKernel::Tiled, dtype, m, n, k, 1, false, i as u64);
            }
        }
        check(&ctx, GemmKernel::Tiled, DType::F32, 9, 10, 16, 3, true, 99);
        check(
            &ctx,
            GemmKernel::Tiled,
            DType::BF16,
            9,
            10,
            16,
            2,
            false,
            98,
        );
    }

    #[test]
    fn subgroup_kernel_matches_cpu() {
        let ctx = test_ctx();
        for (i, &(m, n, k)) in SHAPES.iter().enumerate() {
            for dtype in [DType::F32, DType::F16, DType::BF16] {
                check(
                    &ctx,
                    GemmKernel::Subgroup,
                    dtype,
                    m,
                    n,
                    k,
                    1,
                    false,
                    10 + i as u64,
                );
            }
        }
        check(
            &ctx,
            GemmKernel::Subgroup,
            DType::F32,
            40,
            33,
            16,
            3,
            true,
            97,
        );
    }

    #[test]
    fn any_k_kernel_matches_cpu() {
        let ctx = test_ctx();
        for (i, &(m, n, k)) in [(1, 1, 1), (3, 5, 7), (17, 9, 33), (2, 3, 4)]
            .iter()
            .enumerate()
        {
            for dtype in [DType::F32, DType::F16, DType::BF16] {
                check(
                    &ctx,
                    GemmKernel::AnyK,
                    dtype,
                    m,
                    n,
                    k,
                    1,
                    false,
                    20 + i as u64,
                );
                check(
                    &ctx,
                    GemmKernel::Auto,
                    dtype,
                    m,
                    n,
                    k,
                    2,
                    true,
                    30 + i as u64,
                );
            }
        }
    }

    #[test]
    fn bad_shapes_are_errors() {
        let ctx = test_ctx();
        let x = Tensor::zeros(&ctx, &[2, 8], DType::F32).unwrap();
        let w = Tensor::zeros(&ctx, &[3, 7], DType::F32).unwrap();
        let mut batch = Batch::new(&ctx);
        assert!(matches!(
            linear(&mut batch, &x, &w, LinearOptions::default()),
            Err(GpuError::Shape(_))
        ));
        let w = Tensor::zeros(&ctx, &[3, 8], DType::F32).unwrap();
        let bias = Tensor::zeros(&ctx, &[4], DType::F32).unwrap();
        let opts = LinearOptions {
            bias: Some(&bias),
            ..Default::default()
        };
        assert!(linear(&mut batch, &x, &w, opts).is_err());
        let wi = Tensor::zeros(&ctx, &[3, 8], DType::U32).unwrap();
        assert!(matches!(
            linear(&mut batch, &x, &wi, LinearOptions::default()),
            Err(GpuError::DType(_))
        ));
    }
}

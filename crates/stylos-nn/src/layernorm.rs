//! LayerNorm over the last dimension, with or without affine parameters; also the per-head
//! LayerNorm of attention queries and keys (the same op over the head dimension).
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::params::Params;

/// `(x − mean) / √(var + eps) · weight + bias` over the last dimension of `x`.
/// `affine` is `Some((weight, bias))`, each of the last dimension's size.
pub fn layer_norm(
    b: &mut Batch,
    x: &Tensor,
    affine: Option<(&Tensor, &Tensor)>,
    eps: f32,
) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "layer_norm input")?;
    let c = *x
        .shape()
        .last()
        .ok_or_else(|| GpuError::Shape("layer_norm of a scalar".into()))?;
    if c == 0 {
        return Err(GpuError::Shape(format!(
            "layer_norm over an empty last dimension: {:?}",
            x.shape()
        )));
    }
    if let Some((w, bias)) = affine {
        for (t, name) in [(w, "weight"), (bias, "bias")] {
            t.expect_dtype(DType::F32, "layer_norm parameters")?;
            if t.numel() != c {
                return Err(GpuError::Shape(format!(
                    "layer_norm {name} has {} values, expected {c}",
                    t.numel()
                )));
            }
        }
    }
    let ctx = b.ctx();
    let out = Tensor::zeros(ctx, x.shape(), DType::F32)?;
    let rows = x.numel() / c;
    let placeholder = ctx.placeholder();
    let (w, bias) = affine.unwrap_or((&placeholder, &placeholder));
    let k = ctx.kernel("nn/layernorm.wgsl", "layer_norm", &[])?;
    let params = Params::new()
        .u(rows)
        .u(c)
        .f(eps)
        .u(affine.is_some() as usize);
    b.dispatch(
        &k,
        params.bytes(),
        &[x, w, bias, &out],
        Grid::cover(rows as u64, 64),
    )?;
    Ok(out)
}

/// Per-head LayerNorm of queries or keys: `x [.., heads, head_dim]` normalised over `head_dim`
/// with one `weight`/`bias` of `head_dim` values shared by all heads.
pub fn head_norm(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: &Tensor,
    eps: f32,
) -> Result<Tensor> {
    layer_norm(b, x, Some((weight, bias)), eps)
}

/// CPU reference (f64 statistics).
pub mod cpu {
    pub fn layer_norm(x: &[f32], c: usize, affine: Option<(&[f32], &[f32])>, eps: f32) -> Vec<f32> {
        let mut out = Vec::with_capacity(x.len());
        for row in x.chunks(c) {
            let mean = row.iter().map(|&v| v as f64).sum::<f64>() / c as f64;
            let var = row.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / c as f64;
            let inv = 1.0 / (var + eps as f64).sqrt();
            for (i, &v) in row.iter().enumerate() {
                let mut y = (v as f64 - mean) * inv;
                if let Some((w, b)) = affine {
                    y = y * w[i] as f64 + b[i] as f64;
                }
                out.push(y as f32);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    #[test]
    fn layer_norm_matches_cpu() {
        let ctx = test_ctx();
        let mut r = rng(5);
        for (rows, c) in [(1usize, 1usize), (1, 7), (3, 64), (65, 33), (130, 1024)] {
            let mut x = random_vec(&mut r, rows * c, 3.0);
            // A large offset in one row: the two-pass variance must stay accurate.
            for v in x.iter_mut().take(c) {
                *v += 100.0;
            }
            let w = random_vec(&mut r, c, 1.0);
            let bias = random_vec(&mut r, c, 1.0);
            let tx = Tensor::from_f32(&ctx, &[rows, c], &x).unwrap();
            let tw = Tensor::from_f32(&ctx, &[c], &w).unwrap();
            let tb = Tensor::from_f32(&ctx, &[c], &bias).unwrap();
            let mut batch = Batch::new(&ctx);
            let plain = layer_norm(&mut batch, &tx, None, 1e-6).unwrap();
            let affine = layer_norm(&mut batch, &tx, Some((&tw, &tb)), 1e-5).unwrap();
            batch.submit().unwrap();
            let got = ctx.read_all(&[&plain, &affine]).unwrap();
            assert_close(
                &got[0],
                &cpu::layer_norm(&x, c, None, 1e-6),
                2e-5,
                1e-5,
                &format!("plain {rows}x{c}"),
            );
            assert_close(
                &got[1],
                &cpu::layer_norm(&x, c, Some((&w, &bias)), 1e-5),
                2e-5,
                1e-5,
                &format!("affine {rows}x{c}"),
            );
        }
    }

    #[test]
    fn head_norm_normalises_each_head() {
        let ctx = test_ctx();
        let mut r = rng(6);
        let (tokens, heads, d) = (5usize, 3usize, 16usize);
        let x = random_vec(&mut r, tokens * heads * d, 2.0);
        let w = random_vec(&mut r, d, 1.0);
        let bias = random_vec(&mut r, d, 1.0);
        let tx = Tensor::from_f32(&ctx, &[tokens, heads, d], &x).unwrap();
        let tw = Tensor::from_f32(&ctx, &[d], &w).unwrap();
        let tb = Tensor::from_f32(&ctx, &[d], &bias).unwrap();
        let mut batch = Batch::new(&ctx);
        let y = head_norm(&mut batch, &tx, &tw, &tb, 1e-5).unwrap();
        batch.submit().unwrap();
        let got = y.to_f32_vec(&ctx).unwrap();
        assert_close(
            &got,
            &cpu::layer_norm(&x, d, Some((&w, &bias)), 1e-5),
            2e-5,
            1e-5,
            "head norm",
        );
        let wrong = Tensor::zeros(&ctx, &[d + 1], DType::F32).unwrap();
        assert!(head_norm(&mut Batch::new(&ctx), &tx, &wrong, &tb, 1e-5).is_err());
    }
}

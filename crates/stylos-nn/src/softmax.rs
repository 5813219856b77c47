//! Numerically stable softmax over the last dimension.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::params::Params;

pub fn softmax(b: &mut Batch, x: &Tensor) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "softmax input")?;
    let c = *x
        .shape()
        .last()
        .ok_or_else(|| GpuError::Shape("softmax of a scalar".into()))?;
    if c == 0 {
        return Err(GpuError::Shape(format!(
            "softmax over an empty last dimension: {:?}",
            x.shape()
        )));
    }
    let out = Tensor::zeros(b.ctx(), x.shape(), DType::F32)?;
    let rows = x.numel() / c;
    let k = b.ctx().kernel("nn/softmax.wgsl", "softmax", &[])?;
    b.dispatch(
        &k,
        Params::new().u(rows).u(c).bytes(),
        &[x, &out],
        Grid::cover(rows as u64, 64),
    )?;
    Ok(out)
}

/// CPU reference (f64).
pub mod cpu {
    pub fn softmax(x: &[f32], c: usize) -> Vec<f32> {
        let mut out = Vec::with_capacity(x.len());
        for row in x.chunks(c) {
            let m = row.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v as f64));
            let e: Vec<f64> = row.iter().map(|&v| (v as f64 - m).exp()).collect();
            let s: f64 = e.iter().sum();
            out.extend(e.iter().map(|v| (v / s) as f32));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    #[test]
    fn softmax_matches_cpu_and_survives_large_logits() {
        let ctx = test_ctx();
        let mut r = rng(8);
        for (rows, c) in [(1usize, 1usize), (2, 5), (67, 129), (3, 4096)] {
            let mut x = random_vec(&mut r, rows * c, 10.0);
            // Logits far beyond exp's range: only a max-subtracted softmax stays finite.
            x[0] = 500.0;
            let tx = Tensor::from_f32(&ctx, &[rows, c], &x).unwrap();
            let mut batch = Batch::new(&ctx);
            let y = softmax(&mut batch, &tx).unwrap();
            batch.submit().unwrap();
            let got = y.to_f32_vec(&ctx).unwrap();
            assert!(got.iter().all(|v| v.is_finite()));
            assert_close(
                &got,
                &cpu::softmax(&x, c),
                1e-6,
                1e-5,
                &format!("{rows}x{c}"),
            );
        }
    }
}

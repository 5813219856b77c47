//! Pointwise activation and broadcast add / multiply.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::{activation::Activation, params::Params};

/// `act(x)` elementwise.
pub fn activate(b: &mut Batch, x: &Tensor, act: Activation) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "activation input")?;
    let out = Tensor::zeros(b.ctx(), x.shape(), DType::F32)?;
    let k = b.ctx().kernel(
        "nn/elementwise.wgsl",
        "unary",
        &crate::conv2d::act_constant(act),
    )?;
    let n = x.numel();
    b.dispatch(
        &k,
        Params::new().u(n).u(act.code() as usize).u(0).bytes(),
        &[x, &out],
        Grid::cover(n as u64, 256),
    )?;
    Ok(out)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add = 0,
    Mul = 1,
}

/// `a op b`, where `b` has the shape of a trailing part of `a` (or all of it) and repeats.
pub fn binary(b: &mut Batch, a: &Tensor, rhs: &Tensor, op: BinaryOp) -> Result<Tensor> {
    a.expect_dtype(DType::F32, "left operand")?;
    rhs.expect_dtype(DType::F32, "right operand")?;
    let (sa, sb) = (a.shape(), rhs.shape());
    if sb.len() > sa.len() || sa[sa.len() - sb.len()..] != *sb {
        return Err(GpuError::Shape(format!(
            "cannot broadcast {sb:?} over {sa:?}"
        )));
    }
    let out = Tensor::zeros(b.ctx(), sa, DType::F32)?;
    let k = b.ctx().kernel("nn/binary.wgsl", "binary", &[])?;
    let n = a.numel();
    let params = Params::new().u(n).u(op as usize).u(rhs.numel().max(1));
    b.dispatch(
        &k,
        params.bytes(),
        &[a, rhs, &out],
        Grid::cover(n as u64, 256),
    )?;
    Ok(out)
}

pub fn add(b: &mut Batch, a: &Tensor, rhs: &Tensor) -> Result<Tensor> {
    binary(b, a, rhs, BinaryOp::Add)
}

pub fn mul(b: &mut Batch, a: &Tensor, rhs: &Tensor) -> Result<Tensor> {
    binary(b, a, rhs, BinaryOp::Mul)
}

/// CPU references.
pub mod cpu {
    use super::BinaryOp;
    use crate::activation::Activation;

    pub fn activate(x: &[f32], act: Activation) -> Vec<f32> {
        x.iter().map(|&v| act.apply(v)).collect()
    }

    pub fn binary(a: &[f32], b: &[f32], op: BinaryOp) -> Vec<f32> {
        a.iter()
            .enumerate()
            .map(|(i, &x)| {
                let y = b[i % b.len()];
                match op {
                    BinaryOp::Add => x + y,
                    BinaryOp::Mul => x * y,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::*;

    const ALL: [Activation; 8] = [
        Activation::None,
        Activation::Relu,
        Activation::Relu6,
        Activation::Gelu,
        Activation::Silu,
        Activation::Sigmoid,
        Activation::Softplus,
        Activation::Exp,
    ];

    #[test]
    fn activations_match_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(1);
        for n in [1usize, 7, 256, 1001] {
            let mut x = random_vec(&mut r, n, 8.0);
            x[0] = 0.0;
            let t = Tensor::from_f32(&ctx, &[n], &x).unwrap();
            let mut batch = Batch::new(&ctx);
            let outs: Vec<Tensor> = ALL
                .iter()
                .map(|&a| activate(&mut batch, &t, a).unwrap())
                .collect();
            batch.submit().unwrap();
            let got = ctx.read_all(&outs.iter().collect::<Vec<_>>()).unwrap();
            for (act, g) in ALL.iter().zip(&got) {
                // Exp grows to e^8: relative tolerance; GELU's erf approximation: see `gelu_error_is_small`.
                assert_close(
                    g,
                    &cpu::activate(&x, *act),
                    1e-6,
                    2e-6,
                    &format!("{act:?} n={n}"),
                );
            }
        }
    }

    /// The WGSL erf approximation's effect on GELU over [-10, 10], in absolute terms.
    #[test]
    fn gelu_error_is_small() {
        let ctx = test_ctx();
        let x: Vec<f32> = (0..=20_000).map(|i| -10.0 + i as f32 * 1e-3).collect();
        let t = Tensor::from_f32(&ctx, &[x.len()], &x).unwrap();
        let mut batch = Batch::new(&ctx);
        let y = activate(&mut batch, &t, Activation::Gelu).unwrap();
        batch.submit().unwrap();
        let got = y.to_f32_vec(&ctx).unwrap();
        let err = max_abs_diff(&got, &cpu::activate(&x, Activation::Gelu));
        assert!(err < 1e-6, "GELU max abs error {err}");
    }

    #[test]
    fn add_and_mul_broadcast_trailing_operands() {
        let ctx = test_ctx();
        let mut r = rng(2);
        for (sa, sb) in [
            (vec![5usize], vec![5usize]),
            (vec![3, 4, 5], vec![4, 5]),
            (vec![2, 7], vec![7]),
            (vec![1], vec![1]),
        ] {
            let na: usize = sa.iter().product();
            let nb: usize = sb.iter().product();
            let (a, bv) = (random_vec(&mut r, na, 2.0), random_vec(&mut r, nb, 2.0));
            let ta = Tensor::from_f32(&ctx, &sa, &a).unwrap();
            let tb = Tensor::from_f32(&ctx, &sb, &bv).unwrap();
            let mut batch = Batch::new(&ctx);
            let s = add(&mut batch, &ta, &tb).unwrap();
            let m = mul(&mut batch, &ta, &tb).unwrap();
            batch.submit().unwrap();
            let got = ctx.read_all(&[&s, &m]).unwrap();
            assert_close(
                &got[0],
                &cpu::binary(&a, &bv, BinaryOp::Add),
                0.0,
                0.0,
                "add",
            );
            assert_close(
                &got[1],
                &cpu::binary(&a, &bv, BinaryOp::Mul),
                0.0,
                0.0,
                "mul",
            );
        }
        let ta = Tensor::from_f32(&ctx, &[2, 3], &[0.0; 6]).unwrap();
        let tb = Tensor::from_f32(&ctx, &[2], &[0.0; 2]).unwrap();
        assert!(add(&mut Batch::new(&ctx), &ta, &tb).is_err());
    }
}

//! Ops chained in one batch, submitted once and read back once, against the CPU references chained the
//! same way: a pre-norm MLP block (LayerNorm → Linear+GELU → Linear + residual) with bf16 weights.
use stylos::nn::{
    Activation, Batch, DType, Tensor, layernorm,
    linear::{self, LinearOptions},
    testing::{assert_close, random_vec, rng, test_ctx},
};

fn bf16_round(v: &[f32]) -> Vec<f32> {
    v.iter()
        .map(|&x| half::bf16::from_f32(x).to_f32())
        .collect()
}

#[test]
fn mlp_block_in_one_submission_matches_cpu() {
    let ctx = test_ctx();
    let mut r = rng(42);
    let (tokens, dim, hidden) = (37usize, 64usize, 256usize);
    let x = random_vec(&mut r, tokens * dim, 1.0);
    let (ln_w, ln_b) = (random_vec(&mut r, dim, 1.0), random_vec(&mut r, dim, 0.1));
    let w1 = random_vec(&mut r, hidden * dim, 0.2);
    let b1 = random_vec(&mut r, hidden, 0.1);
    let w2 = random_vec(&mut r, dim * hidden, 0.1);
    let b2 = random_vec(&mut r, dim, 0.1);

    let up = |shape: &[usize], v: &[f32]| Tensor::from_f32(&ctx, shape, v).unwrap();
    let tx = up(&[tokens, dim], &x);
    let (tlw, tlb) = (up(&[dim], &ln_w), up(&[dim], &ln_b));
    let tw1 = Tensor::from_f32_as(&ctx, &[hidden, dim], &w1, DType::BF16).unwrap();
    let tw2 = Tensor::from_f32_as(&ctx, &[dim, hidden], &w2, DType::BF16).unwrap();
    let (tb1, tb2) = (up(&[hidden], &b1), up(&[dim], &b2));

    let mut batch = Batch::new(&ctx);
    let h = layernorm::layer_norm(&mut batch, &tx, Some((&tlw, &tlb)), 1e-5).unwrap();
    let opts1 = LinearOptions {
        bias: Some(&tb1),
        activation: Activation::Gelu,
        ..Default::default()
    };
    let h = linear::linear(&mut batch, &h, &tw1, opts1).unwrap();
    let opts2 = LinearOptions {
        bias: Some(&tb2),
        residual: Some(&tx),
        ..Default::default()
    };
    let y = linear::linear(&mut batch, &h, &tw2, opts2).unwrap();
    assert_eq!(batch.len(), 3);
    batch.submit().unwrap();
    let got = y.to_f32_vec(&ctx).unwrap();

    let h = layernorm::cpu::layer_norm(&x, dim, Some((&ln_w, &ln_b)), 1e-5);
    let h = linear::cpu::linear(
        &h,
        &bf16_round(&w1),
        Some(&b1),
        None,
        Activation::Gelu,
        1,
        tokens,
        hidden,
        dim,
        false,
    );
    let want = linear::cpu::linear(
        &h,
        &bf16_round(&w2),
        Some(&b2),
        Some(&x),
        Activation::None,
        1,
        tokens,
        dim,
        hidden,
        false,
    );
    assert_close(&got, &want, 1e-4, 1e-4, "MLP block");
}

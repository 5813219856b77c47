//! 2D rotary position embedding as in VGGT (`RotaryPositionEmbedding2D(frequency=100)`).
//!
//! For x `[B, H, L, D]` and positions `[B, L, 2]` holding (y, x): the first half of each head row
//! (D/2 features) is rotated with y, the second half with x. Within a half of size d, pair
//! (i, i + d/2) turns by the angle `pos · 100^(−2i/d)` (i < d/2; the angle table is duplicated, the
//! rotate-half convention `[x1, x2] → [x1·cos − x2·sin, x2·cos + x1·sin]`). Angles and cos/sin are in
//! f32, as in the original.
//!
//! Positions are `I32` (what the reference stores: integer patch coordinates) or `F32`.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::{
    attention::{Heads, Layout, View},
    params::Params,
};

/// The frequency base.
pub const ROPE_BASE: f32 = 100.0;
/// Largest head dim (the frequency table lives in the uniform block: D/4 ≤ 64 entries).
pub const MAX_ROPE_HEAD_DIM: usize = 256;

/// Inverse frequencies of one half of size `d`: `1 / 100^(2k/d)` for k < d/2, in f32 as the original
/// computes them (`arange(0, d, 2).float() / d`, then `1.0 / base ** exponents`).
pub fn inv_freq(d: usize) -> Vec<f32> {
    (0..d / 2)
        .map(|k| 1.0 / ROPE_BASE.powf((2 * k) as f32 / d as f32))
        .collect()
}

/// RoPE of x `[B, H, L, D]` or `[B·H, L, D]` with positions `[B, L, 2]`; the output has x's shape.
pub fn rope2d(b: &mut Batch, x: &Tensor, pos: &Tensor) -> Result<Tensor> {
    let out = rope2d_heads(b, Heads::new(x), pos, Layout::HeadMajor)?;
    out.reshape(x.shape())
}

/// RoPE of any [`Heads`] view (for example the q or k slot of a fused qkv projection), written
/// head-major `[B, H, L, D]` or token-major `[B, L, H, D]`.
pub fn rope2d_heads(b: &mut Batch, x: Heads, pos: &Tensor, out_layout: Layout) -> Result<Tensor> {
    let batch = pos.shape().first().copied().unwrap_or(0);
    let view = x.view("rope input")?.split_batch(batch, "rope input")?;
    rope2d_view(b, x.tensor, view, pos, out_layout)
}

pub(crate) fn rope2d_view(
    b: &mut Batch,
    x: &Tensor,
    v: View,
    pos: &Tensor,
    out_layout: Layout,
) -> Result<Tensor> {
    if pos.shape() != [v.batch, v.tokens, 2] {
        return Err(GpuError::Shape(format!(
            "rope positions {:?} must be [{}, {}, 2] for input {:?}",
            pos.shape(),
            v.batch,
            v.tokens,
            x.shape()
        )));
    }
    let pos_f32 = match pos.dtype() {
        DType::I32 => 0,
        DType::F32 => 1,
        other => {
            return Err(GpuError::DType(format!(
                "rope positions must be I32 or F32, got {other:?}"
            )));
        }
    };
    let d = v.dim;
    if !d.is_multiple_of(4) || d > MAX_ROPE_HEAD_DIM {
        return Err(GpuError::Shape(format!(
            "rope head dim {d} must be a multiple of 4 up to {MAX_ROPE_HEAD_DIM}"
        )));
    }
    let (bsz, h, l) = (v.batch, v.heads, v.tokens);
    let (shape, o) = match out_layout {
        Layout::HeadMajor => (vec![bsz, h, l, d], [0, h * l * d, l * d, d]),
        Layout::TokenMajor => (vec![bsz, l, h, d], [0, l * h * d, d, h * d]),
        Layout::Packed { .. } => {
            return Err(GpuError::Shape(
                "rope output is head-major or token-major, not packed".into(),
            ));
        }
    };
    let out = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let pairs = bsz * h * l * d / 2;
    let mut params = Params::new().u(pairs).u(h).u(l).u(d / 4);
    for s in v.strides.into_iter().chain(o) {
        params = params.u(s);
    }
    params = params.u(pos_f32).u(0).u(0).u(0);
    let mut table = inv_freq(d / 2);
    table.resize(64, 0.0);
    for f in table {
        params = params.f(f);
    }
    let k = b.ctx().kernel("nn/rope.wgsl", "rope2d", &[])?;
    b.dispatch(
        &k,
        params.bytes(),
        &[x, pos, &out],
        Grid::cover(pairs as u64, 256),
    )?;
    Ok(out)
}

/// CPU reference.
pub mod cpu {
    use super::inv_freq;

    /// RoPE of head-major x `[batch, heads, tokens, dim]` with positions `[batch, tokens, 2]`, in f32
    /// like the original.
    pub fn rope2d(
        x: &[f32],
        batch: usize,
        heads: usize,
        tokens: usize,
        dim: usize,
        pos: &[f32],
    ) -> Vec<f32> {
        let (half, quarter) = (dim / 2, dim / 4);
        // quarter = half / 2 frequencies.
        let freqs = inv_freq(half);
        let mut out = x.to_vec();
        for b in 0..batch {
            for h in 0..heads {
                for l in 0..tokens {
                    let row = ((b * heads + h) * tokens + l) * dim;
                    for side in 0..2 {
                        let t = pos[(b * tokens + l) * 2 + side];
                        for (i, &f) in freqs.iter().enumerate() {
                            let angle = t * f;
                            let (s, c) = angle.sin_cos();
                            let e1 = row + side * half + i;
                            let e2 = e1 + quarter;
                            out[e1] = x[e1] * c - x[e2] * s;
                            out[e2] = x[e2] * c + x[e1] * s;
                        }
                    }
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
    use rand::Rng;
    use stylos_gpu::GpuError;

    fn run(x: &Tensor, pos: &Tensor, ctx: &stylos_gpu::GpuContext) -> Vec<f32> {
        let mut b = Batch::new(ctx);
        let out = rope2d(&mut b, x, pos).unwrap();
        b.submit().unwrap();
        assert_eq!(out.shape(), x.shape());
        out.to_f32_vec(ctx).unwrap()
    }

    #[test]
    fn inverse_frequencies_follow_base_100() {
        let f = inv_freq(32);
        assert_eq!(f.len(), 16);
        assert_eq!(f[0], 1.0);
        assert!((f[1] - 100f64.powf(-2.0 / 32.0) as f32).abs() < 1e-7);
        assert!((f[15] - 100f64.powf(-30.0 / 32.0) as f32).abs() < 1e-8);
    }

    #[test]
    fn rope_matches_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(21);
        for (b, h, l, d) in [
            (1, 1, 1, 4),
            (2, 3, 7, 16),
            (1, 2, 33, 64),
            (1, 1, 5, 256),
            (2, 1, 9, 12),
        ] {
            let x = random_vec(&mut r, b * h * l * d, 2.0);
            let tx = Tensor::from_f32(&ctx, &[b, h, l, d], &x).unwrap();
            // Integer positions as the model has them (grid coordinates up to 37 and (0, 0)).
            let ipos: Vec<i32> = (0..b * l * 2).map(|_| r.random_range(0..38)).collect();
            let tp = Tensor::from_i32(&ctx, &[b, l, 2], &ipos).unwrap();
            let fpos: Vec<f32> = ipos.iter().map(|&p| p as f32).collect();
            let want = cpu::rope2d(&x, b, h, l, d, &fpos);
            let what = format!("i32 positions, shape {:?}", [b, h, l, d]);
            assert_close(&run(&tx, &tp, &ctx), &want, 2e-6, 2e-6, &what);
            // Fractional and negative f32 positions.
            let fpos: Vec<f32> = (0..b * l * 2).map(|_| r.random_range(-5.0..40.0)).collect();
            let tp = Tensor::from_f32(&ctx, &[b, l, 2], &fpos).unwrap();
            let want = cpu::rope2d(&x, b, h, l, d, &fpos);
            let what = format!("f32 positions, shape {:?}", [b, h, l, d]);
            assert_close(&run(&tx, &tp, &ctx), &want, 2e-6, 2e-6, &what);
        }
    }

    #[test]
    fn rope_reads_flattened_heads_and_strided_views() {
        let ctx = test_ctx();
        let mut r = rng(22);
        let (b, h, l, d) = (2, 3, 11, 32);
        let x = random_vec(&mut r, b * h * l * d, 1.0);
        let ipos: Vec<i32> = (0..b * l * 2).map(|_| r.random_range(0..20)).collect();
        let fpos: Vec<f32> = ipos.iter().map(|&p| p as f32).collect();
        let tp = Tensor::from_i32(&ctx, &[b, l, 2], &ipos).unwrap();
        let want = cpu::rope2d(&x, b, h, l, d, &fpos);
        // [B·H, L, D]: the heads are split by the positions' batch.
        let flat = Tensor::from_f32(&ctx, &[b * h, l, d], &x).unwrap();
        assert_close(&run(&flat, &tp, &ctx), &want, 2e-6, 2e-6, "[B·H, L, D]");

        // Slot 1 of a fused [B, L, 3, H, D] projection, written token-major [B, L, H, D].
        let mut packed = random_vec(&mut r, b * l * 3 * h * d, 1.0);
        for bb in 0..b {
            for hh in 0..h {
                for ll in 0..l {
                    let src = ((bb * h + hh) * l + ll) * d;
                    let dst = (((bb * l + ll) * 3 + 1) * h + hh) * d;
                    packed[dst..dst + d].copy_from_slice(&x[src..src + d]);
                }
            }
        }
        let tpk = Tensor::from_f32(&ctx, &[b, l, 3, h, d], &packed).unwrap();
        let mut batch = Batch::new(&ctx);
        let out =
            rope2d_heads(&mut batch, Heads::packed(&tpk, 1), &tp, Layout::TokenMajor).unwrap();
        batch.submit().unwrap();
        assert_eq!(out.shape(), [b, l, h, d]);
        let got = out.to_f32_vec(&ctx).unwrap();
        let mut got_hm = vec![0.0; got.len()];
        for bb in 0..b {
            for hh in 0..h {
                for ll in 0..l {
                    let src = ((bb * l + ll) * h + hh) * d;
                    let dst = ((bb * h + hh) * l + ll) * d;
                    got_hm[dst..dst + d].copy_from_slice(&got[src..src + d]);
                }
            }
        }
        assert_close(&got_hm, &want, 2e-6, 2e-6, "packed slot → token-major");
    }

    #[test]
    fn bad_rope_inputs_are_refused() {
        let ctx = test_ctx();
        let z = |shape: &[usize]| Tensor::zeros(&ctx, shape, DType::F32).unwrap();
        let mut b = Batch::new(&ctx);
        let pos = Tensor::from_i32(&ctx, &[1, 3, 2], &[0; 6]).unwrap();
        for x in [z(&[1, 1, 3, 6]), z(&[1, 1, 3, 260]), z(&[1, 1, 4, 8])] {
            assert!(
                matches!(rope2d(&mut b, &x, &pos), Err(GpuError::Shape(_))),
                "{:?}",
                x.shape()
            );
        }
        // Three batches of positions cannot split two flattened heads.
        let pos3 = Tensor::from_i32(&ctx, &[3, 3, 2], &[0; 18]).unwrap();
        assert!(rope2d(&mut b, &z(&[2, 3, 8]), &pos3).is_err());
        let upos = Tensor::from_u32(&ctx, &[1, 3, 2], &[0; 6]).unwrap();
        assert!(matches!(
            rope2d(&mut b, &z(&[1, 1, 3, 8]), &upos),
            Err(GpuError::DType(_))
        ));
    }

    /// The original module's outputs (`ops.safetensors`, section (b) of the reference README).
    #[test]
    fn rope_matches_the_reference_goldens() {
        let Some(path) = crate::testing::reference_path("stylos/ops.safetensors") else {
            return;
        };
        let file = crate::weights::WeightFile::open(&path).unwrap();
        let ctx = test_ctx();
        for (q, pos, out) in [
            ("rope.q", "rope.pos", "rope.out"),
            ("rope.grid_4x6_q", "rope.grid_4x6_pos", "rope.grid_4x6_out"),
        ] {
            let (qs, qv) = file.f32(q, None).unwrap();
            let (ps, pv) = file.i32(pos).unwrap();
            let (os, ov) = file.f32(out, None).unwrap();
            assert_eq!(qs, os);
            let tq = Tensor::from_f32(&ctx, &qs, &qv).unwrap();
            let tp = Tensor::from_i32(&ctx, &ps, &pv).unwrap();
            let got = run(&tq, &tp, &ctx);
            let scale = ov.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            let err = max_abs_diff(&got, &ov);
            println!("{out}: max |GPU − golden| {err:.1e} (max |golden| {scale:.2})");
            // float32 noise of the original is about 7e-7 at position 36 (README).
            assert!(
                err <= 1e-5 * scale.max(1.0),
                "{out}: max |ours − golden| = {err}"
            );
            // The CPU reference agrees as well.
            let (b, h, l, d) = (qs[0], qs[1], qs[2], qs[3]);
            let fpos: Vec<f32> = pv.iter().map(|&p| p as f32).collect();
            let cpu = cpu::rope2d(&qv, b, h, l, d, &fpos);
            let err = max_abs_diff(&cpu, &ov);
            assert!(
                err <= 1e-5 * scale.max(1.0),
                "{out} (CPU): max |ours − golden| = {err}"
            );
        }
    }
}

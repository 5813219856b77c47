//! Transposed 2-D convolution whose kernel equals its stride and has no padding, as PyTorch's
//! `ConvTranspose2d(C_in, C_out, k, stride=k)` (the DPT heads' upsampling with k = 4 and k = 2).
//!
//! Every input pixel then spreads over its own k×k output block, so each kernel tap is an independent
//! 1×1 convolution whose outputs land on a stride-k lattice. The kernel computes 16 output channels of
//! one tap × 8 input pixels per invocation, reading the input as vec4s.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::{
    activation::Activation,
    conv2d::{PackLayout, PadMode, Padding, pack_strided, pad_images, work_groups},
    params::Params,
};

/// Output channels per invocation (the WGSL is written for this value).
const M: usize = 16;
/// Input pixels per invocation.
const P: usize = 8;

/// `act(conv_transpose(x, weight) + bias)`. `x` is `[N, C_in, H, W]`, `weight` `[C_in, C_out, k, k]`,
/// `bias` `[C_out]`; the result is `[N, C_out, k·H, k·W]`.
pub fn conv_transpose2d(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    act: Activation,
) -> Result<Tensor> {
    let limit = b.ctx().max_binding_bytes();
    conv_transpose_impl(b, x, weight, bias, act, limit)
}

fn conv_transpose_impl(
    b: &mut Batch,
    x: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    act: Activation,
    chunk_limit: u64,
) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "conv_transpose2d input")?;
    weight.expect_dtype(DType::F32, "conv_transpose2d weight")?;
    let (&[n, cin, h, w], &[wcin, cout, kh, kw]) = (x.shape(), weight.shape()) else {
        return Err(GpuError::Shape(format!(
            "conv_transpose2d needs an NCHW input and [C_in, C_out, k, k] weights, got {:?} and {:?}",
            x.shape(),
            weight.shape()
        )));
    };
    if wcin != cin || kh != kw || kh == 0 || cin == 0 || cout == 0 || h == 0 || w == 0 {
        return Err(GpuError::Shape(format!(
            "conv_transpose2d cannot take input {:?} and weights {:?}",
            x.shape(),
            weight.shape()
        )));
    }
    if let Some(bias) = bias {
        bias.expect_dtype(DType::F32, "conv_transpose2d bias")?;
        if bias.shape() != [cout] {
            return Err(GpuError::Shape(format!(
                "conv_transpose2d bias must be [{cout}], got {:?}",
                bias.shape()
            )));
        }
    }
    let k = kh;
    let ctx = b.ctx();
    let out = Tensor::zeros(ctx, &[n, cout, h * k, w * k], DType::F32)?;
    if n == 0 {
        return Ok(out);
    }
    let taps = k * k;
    let layout = PackLayout {
        groups: taps,
        cout_g: cout,
        cin_g: cin,
        taps: 1,
        g_stride: 1,
        co_stride: taps,
        ci_stride: cout * taps,
    };
    let packed = pack_strided(b, weight, &layout, M, 0)?;
    let ncob = cout.div_ceil(M);
    let nblk = taps * ncob;

    // Planes must be whole vec4s: when h·w is not a multiple of 4, read a copy with each row padded to
    // a multiple of 4 (chunked over the batch so that it fits a binding).
    let direct = (h * w).is_multiple_of(4);
    let wr = if direct { w } else { w.next_multiple_of(4) };
    let per_image = (cin * h * wr * 4) as u64;
    let limit = chunk_limit.min(ctx.max_binding_bytes());
    if !direct && per_image > limit {
        return Err(GpuError::BindingTooLarge {
            what: format!("conv_transpose2d row-padded image [{cin}, {h}, {wr}]"),
            bytes: per_image,
            limit,
        });
    }
    let chunk = if direct {
        n
    } else {
        ((limit / per_image) as usize).min(n)
    };
    let padded = if direct {
        None
    } else {
        Some(Tensor::zeros(ctx, &[chunk, cin, h, wr], DType::F32)?)
    };
    let kernel = ctx.kernel(
        "nn/conv_transpose.wgsl",
        "conv_transpose",
        &crate::conv2d::act_constant(act),
    )?;
    let placeholder = ctx.placeholder();
    let bias_t = bias.unwrap_or(&placeholder);
    let plane = h * wr;
    let items = plane.div_ceil(P);
    let mut n0 = 0;
    while n0 < n {
        let nc = chunk.min(n - n0);
        let input = match &padded {
            Some(p) => {
                pad_images(b, x, None, p, n0, nc, Padding::default(), PadMode::Zero)?;
                p
            }
            None => x,
        };
        let params = Params::new()
            .u(cin)
            .u(cout)
            .u(w)
            .u(wr)
            .u(plane / 4)
            .u(items)
            .u(ncob)
            .u(nblk)
            .u(nc)
            .u(n0)
            .u(k)
            .u(h * k)
            .u(w * k)
            .u(bias.is_some() as usize)
            .u(act.code() as usize)
            .u(plane);
        b.dispatch(
            &kernel,
            params.bytes(),
            &[input, &packed, bias_t, &out],
            Grid::linear(work_groups(nc, items, nblk)),
        )?;
        n0 += nc;
    }
    Ok(out)
}

/// CPU reference.
pub mod cpu {
    use crate::activation::Activation;

    /// `x` is `[n, cin, h, w]`, `w` is `[cin, cout, k, k]`; returns `[n, cout, k·h, k·w]`.
    pub fn conv_transpose2d(
        x: &[f32],
        [n, cin, h, wd]: [usize; 4],
        w: &[f32],
        [_, cout, k, _]: [usize; 4],
        bias: Option<&[f32]>,
        act: Activation,
    ) -> Vec<f32> {
        let (ho, wo) = (h * k, wd * k);
        let mut out = vec![0.0; n * cout * ho * wo];
        for b in 0..n {
            for co in 0..cout {
                for oy in 0..ho {
                    for ox in 0..wo {
                        let (y, ky, xx, kx) = (oy / k, oy % k, ox / k, ox % k);
                        let mut acc = bias.map_or(0.0, |b| b[co] as f64);
                        for ci in 0..cin {
                            let xv = x[((b * cin + ci) * h + y) * wd + xx] as f64;
                            let wv = w[((ci * cout + co) * k + ky) * k + kx] as f64;
                            acc += xv * wv;
                        }
                        out[((b * cout + co) * ho + oy) * wo + ox] = act.apply(acc as f32);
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

    #[test]
    fn conv_transpose_matches_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(11);
        // (x shape, cout, k, bias, activation, binding limit)
        type Case = ([usize; 4], usize, usize, bool, Activation, Option<u64>);
        let cases: Vec<Case> = vec![
            ([1, 1, 1, 1], 1, 1, false, Activation::None, None),
            ([1, 3, 2, 2], 5, 2, true, Activation::None, None),
            ([2, 16, 4, 6], 17, 4, true, Activation::Relu, None),
            ([1, 7, 3, 5], 3, 2, true, Activation::None, None),
            ([2, 5, 5, 3], 33, 3, false, Activation::Silu, None),
            ([1, 20, 8, 8], 16, 4, true, Activation::None, None),
            // Rows padded to 4, in chunks of two images.
            (
                [5, 3, 3, 3],
                4,
                2,
                true,
                Activation::None,
                Some(2 * 3 * 3 * 4 * 4 + 5),
            ),
        ];
        let mut batch = Batch::new(&ctx);
        let mut pending = Vec::new();
        for (xs, cout, k, has_bias, act, limit) in &cases {
            let ws = [xs[1], *cout, *k, *k];
            let xv = random_vec(&mut r, xs.iter().product(), 1.0);
            let wv = random_vec(&mut r, ws.iter().product(), 0.5);
            let bv = random_vec(&mut r, *cout, 1.0);
            let xt = Tensor::from_f32(&ctx, xs, &xv).unwrap();
            let wt = Tensor::from_f32(&ctx, &ws, &wv).unwrap();
            let bt = Tensor::from_f32(&ctx, &[*cout], &bv).unwrap();
            let lim = limit.unwrap_or(ctx.max_binding_bytes());
            let bias = has_bias.then_some(&bt);
            let y = conv_transpose_impl(&mut batch, &xt, &wt, bias, *act, lim).unwrap();
            assert_eq!(y.shape(), [xs[0], *cout, xs[2] * k, xs[3] * k]);
            let b = has_bias.then_some(&bv[..]);
            let want = cpu::conv_transpose2d(&xv, *xs, &wv, ws, b, *act);
            pending.push((y, want, format!("x {xs:?} cout {cout} k {k}")));
        }
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|(y, _, _)| y).collect();
        let got = ctx.read_all(&outs).unwrap();
        for (g, (_, want, what)) in got.iter().zip(&pending) {
            assert_close(g, want, 1e-4, 1e-4, what);
        }
    }

    #[test]
    fn conv_transpose_rejects_bad_shapes() {
        let ctx = test_ctx();
        let t = |s: &[usize]| Tensor::zeros(&ctx, s, DType::F32).unwrap();
        let mut b = Batch::new(&ctx);
        let x = t(&[1, 4, 3, 3]);
        let none = Activation::None;
        assert!(conv_transpose2d(&mut b, &x, &t(&[3, 2, 2, 2]), None, none).is_err());
        assert!(conv_transpose2d(&mut b, &x, &t(&[4, 2, 2, 3]), None, none).is_err());
        assert!(conv_transpose2d(&mut b, &x, &t(&[4, 2, 2, 2]), Some(&t(&[3])), none).is_err());
        assert!(conv_transpose2d(&mut b, &t(&[4, 3, 3]), &t(&[4, 2, 2, 2]), None, none).is_err());
    }
}

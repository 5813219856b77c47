//! Concatenation and slicing along the channel axis (dim 1) of `[N, C, ...]` tensors of 32-bit
//! elements.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::params::Params;

/// Words (or vec4s) each workgroup copies.
const CHUNK: usize = 1024;

fn check_dtype(t: &Tensor, what: &str) -> Result<()> {
    match t.dtype() {
        DType::F32 | DType::U32 | DType::I32 => Ok(()),
        d => Err(GpuError::DType(format!(
            "{what}: channel copies need 32-bit elements, got {d:?}"
        ))),
    }
}

/// Records a copy of channels `src_c0..src_c0 + count` of `src` into channels `dst_c0..` of `dst`.
fn copy_channels(
    b: &mut Batch,
    src: &Tensor,
    src_c0: usize,
    dst: &Tensor,
    dst_c0: usize,
    count: usize,
) -> Result<()> {
    let (n, hw) = (src.dim(0), src.shape()[2..].iter().product::<usize>());
    // Planes of whole vec4s copy 4 words per load and store (lavapipe does both lane by lane).
    let vec4 = hw.is_multiple_of(4);
    let hw = if vec4 { hw / 4 } else { hw };
    let blk = count * hw;
    if n == 0 || blk == 0 {
        return Ok(());
    }
    let chunks = blk.div_ceil(CHUNK);
    let params = Params::new()
        .u(blk)
        .u(chunks)
        .u(n)
        .u(src.dim(1))
        .u(src_c0)
        .u(dst.dim(1))
        .u(dst_c0)
        .u(hw);
    let k = if vec4 {
        b.ctx().kernel("nn/channels4.wgsl", "copy_channels4", &[])?
    } else {
        b.ctx().kernel("nn/channels.wgsl", "copy_channels", &[])?
    };
    b.dispatch(
        &k,
        params.bytes(),
        &[src, dst],
        Grid::linear((n * chunks) as u64),
    )
}

/// Concatenates `inputs` (at least one, all `[N, C_i, ...]` with the same other axes and dtype) along
/// the channel axis.
pub fn concat_channels(b: &mut Batch, inputs: &[&Tensor]) -> Result<Tensor> {
    let Some(first) = inputs.first() else {
        return Err(GpuError::Shape(
            "channel concatenation needs at least one input".into(),
        ));
    };
    let s0 = first.shape();
    if s0.len() < 2 {
        return Err(GpuError::Shape(format!(
            "channel concatenation needs [N, C, ...] tensors, got {s0:?}"
        )));
    }
    let mut channels = 0;
    for t in inputs {
        check_dtype(t, "channel concatenation")?;
        let s = t.shape();
        if s.len() != s0.len() || s[0] != s0[0] || s[2..] != s0[2..] || t.dtype() != first.dtype() {
            return Err(GpuError::Shape(format!(
                "cannot concatenate {s:?} {:?} with {s0:?} {:?} along channels",
                t.dtype(),
                first.dtype()
            )));
        }
        channels += s[1];
    }
    let mut shape = s0.to_vec();
    shape[1] = channels;
    let out = Tensor::zeros(b.ctx(), &shape, first.dtype())?;
    let mut c0 = 0;
    for t in inputs {
        copy_channels(b, t, 0, &out, c0, t.dim(1))?;
        c0 += t.dim(1);
    }
    Ok(out)
}

/// Channels `c0..c1` of `x` `[N, C, ...]`.
pub fn slice_channels(b: &mut Batch, x: &Tensor, c0: usize, c1: usize) -> Result<Tensor> {
    check_dtype(x, "channel slice")?;
    let s = x.shape();
    if s.len() < 2 || c0 > c1 || c1 > s[1] {
        return Err(GpuError::Shape(format!(
            "cannot slice channels {c0}..{c1} of {s:?}"
        )));
    }
    let mut shape = s.to_vec();
    shape[1] = c1 - c0;
    let out = Tensor::zeros(b.ctx(), &shape, x.dtype())?;
    copy_channels(b, x, c0, &out, 0, c1 - c0)?;
    Ok(out)
}

/// `[B, C, R]` from `x` `[B, R, C]` (32-bit elements; a 2-D `[R, C]` gives `[C, R]`): token rows to
/// channel planes and back.
pub fn transpose_last2(b: &mut Batch, x: &Tensor) -> Result<Tensor> {
    check_dtype(x, "transpose")?;
    let s = x.shape();
    let (bt, r, c) = match *s {
        [r, c] => (1, r, c),
        [bt, r, c] => (bt, r, c),
        _ => {
            return Err(GpuError::Shape(format!(
                "transpose of the last two axes needs [B, R, C] or [R, C], got {s:?}"
            )));
        }
    };
    let mut shape = s.to_vec();
    let n = shape.len();
    shape.swap(n - 2, n - 1);
    let out = Tensor::zeros(b.ctx(), &shape, x.dtype())?;
    if bt * r * c == 0 {
        return Ok(out);
    }
    let (tr, tc) = (r.div_ceil(16), c.div_ceil(16));
    let params = Params::new().u(bt).u(r).u(c).u(tr).u(tc).u(0).u(0).u(0);
    let k = b.ctx().kernel("nn/transpose.wgsl", "transpose", &[])?;
    b.dispatch(
        &k,
        params.bytes(),
        &[x, &out],
        Grid::linear((bt * tr * tc) as u64),
    )?;
    Ok(out)
}

/// CPU references.
pub mod cpu {
    /// `[b, c, r]` from `[b, r, c]`.
    pub fn transpose_last2(x: &[f32], b: usize, r: usize, c: usize) -> Vec<f32> {
        let mut out = vec![0.0; x.len()];
        for n in 0..b {
            for i in 0..r {
                for j in 0..c {
                    out[(n * c + j) * r + i] = x[(n * r + i) * c + j];
                }
            }
        }
        out
    }

    /// Concatenates tensors `[n, c_i, ...]` along the channels.
    pub fn concat_channels(inputs: &[&[f32]], n: usize) -> Vec<f32> {
        let mut out = Vec::new();
        for img in 0..n {
            for data in inputs {
                let blk = data.len() / n;
                out.extend_from_slice(&data[img * blk..(img + 1) * blk]);
            }
        }
        out
    }

    pub fn slice_channels(x: &[f32], n: usize, c: usize, c0: usize, c1: usize) -> Vec<f32> {
        let hw = x.len() / (n * c);
        (0..n)
            .flat_map(|img| x[(img * c + c0) * hw..(img * c + c1) * hw].iter().copied())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_matches_the_cpu_reference() {
        let ctx = crate::testing::test_ctx();
        let mut r = crate::testing::rng(61);
        for shape in [
            vec![1usize, 1, 1],
            vec![2, 17, 33],
            vec![3, 64, 16],
            vec![40, 5],
        ] {
            let x = crate::testing::random_vec(&mut r, shape.iter().product(), 1.0);
            let t = Tensor::from_f32(&ctx, &shape, &x).unwrap();
            let mut b = Batch::new(&ctx);
            let y = transpose_last2(&mut b, &t).unwrap();
            b.submit().unwrap();
            let (bt, rr, cc) = if shape.len() == 2 {
                (1, shape[0], shape[1])
            } else {
                (shape[0], shape[1], shape[2])
            };
            assert_eq!(y.shape()[y.shape().len() - 2..], [cc, rr]);
            assert_eq!(
                y.to_f32_vec(&ctx).unwrap(),
                cpu::transpose_last2(&x, bt, rr, cc),
                "{shape:?}"
            );
        }
        let mut b = Batch::new(&ctx);
        let bad = Tensor::zeros(&ctx, &[2, 2, 2, 2], DType::F32).unwrap();
        assert!(transpose_last2(&mut b, &bad).is_err());
    }
    use crate::testing::*;

    #[test]
    fn concat_and_slice_match_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(41);
        // (N, spatial, channel counts)
        let cases: &[(usize, &[usize], &[usize])] = &[
            (1, &[1, 1], &[1]),
            (2, &[3, 5], &[1, 4, 2]),
            (3, &[7], &[5, 3]),
            (1, &[33, 35], &[2, 1]),
            (2, &[], &[3, 0, 6]),
            // Planes of a multiple of 4 take the vec4 kernel, over several workgroups per block.
            (2, &[4, 6], &[3, 2]),
            (1, &[64, 80], &[2, 1, 3]),
        ];
        let mut batch = Batch::new(&ctx);
        let mut pending = Vec::new();
        for &(n, spatial, chans) in cases {
            let hw: usize = spatial.iter().product();
            let shape = |c: usize| [&[n, c][..], spatial].concat();
            let data: Vec<Vec<f32>> = chans
                .iter()
                .map(|&c| random_vec(&mut r, n * c * hw, 1.0))
                .collect();
            let ts: Vec<Tensor> = data
                .iter()
                .zip(chans)
                .map(|(d, &c)| Tensor::from_f32(&ctx, &shape(c), d).unwrap())
                .collect();
            let refs: Vec<&Tensor> = ts.iter().collect();
            let cat = concat_channels(&mut batch, &refs).unwrap();
            let total: usize = chans.iter().sum();
            assert_eq!(cat.shape(), shape(total));
            let inputs: Vec<&[f32]> = data.iter().map(|d| &d[..]).collect();
            let want = cpu::concat_channels(&inputs, n);
            let mut slices = vec![(0, total), (total / 2, total), (0, total / 2)];
            if total > 2 {
                slices.push((1, total - 1));
            }
            for (c0, c1) in slices {
                let sl = slice_channels(&mut batch, &cat, c0, c1).unwrap();
                assert_eq!(sl.shape(), shape(c1 - c0));
                let want_sl = cpu::slice_channels(&want, n, total, c0, c1);
                pending.push((sl, want_sl, format!("slice {c0}..{c1} of {total}")));
            }
            pending.push((cat, want, format!("concat {n} {spatial:?} {chans:?}")));
        }
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|(y, _, _)| y).collect();
        let got = ctx.read_all(&outs).unwrap();
        for (g, (_, want, what)) in got.iter().zip(&pending) {
            assert_close(g, want, 0.0, 0.0, what);
        }
    }

    #[test]
    fn channel_ops_keep_integer_data_and_reject_bad_shapes() {
        let ctx = test_ctx();
        let a = Tensor::from_u32(&ctx, &[1, 2, 2], &[1, 2, 3, 4]).unwrap();
        let bt = Tensor::from_u32(&ctx, &[1, 1, 2], &[u32::MAX, 7]).unwrap();
        let mut batch = Batch::new(&ctx);
        let cat = concat_channels(&mut batch, &[&a, &bt]).unwrap();
        let sl = slice_channels(&mut batch, &cat, 1, 3).unwrap();
        batch.submit().unwrap();
        assert_eq!(cat.to_u32_vec(&ctx).unwrap(), [1, 2, 3, 4, u32::MAX, 7]);
        assert_eq!(sl.to_u32_vec(&ctx).unwrap(), [3, 4, u32::MAX, 7]);

        let mut b = Batch::new(&ctx);
        let f = |s: &[usize]| Tensor::zeros(&ctx, s, DType::F32).unwrap();
        assert!(concat_channels(&mut b, &[]).is_err());
        assert!(concat_channels(&mut b, &[&f(&[1, 2, 3]), &f(&[1, 2, 4])]).is_err());
        assert!(concat_channels(&mut b, &[&f(&[1, 2, 3]), &f(&[2, 2, 3])]).is_err());
        assert!(concat_channels(&mut b, &[&f(&[1, 2, 2]), &a]).is_err());
        assert!(slice_channels(&mut b, &f(&[1, 4, 2]), 3, 5).is_err());
        assert!(slice_channels(&mut b, &f(&[1, 4, 2]), 3, 2).is_err());
        let h = Tensor::from_f32_as(&ctx, &[1, 2, 2], &[0.0; 4], DType::F16).unwrap();
        assert!(slice_channels(&mut b, &h, 0, 1).is_err());
    }
}

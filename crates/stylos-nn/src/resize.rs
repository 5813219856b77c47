//! Resizing of the last two axes of a tensor (H and W of NCHW): bilinear to an explicit size with
//! PyTorch's `align_corners` semantics (no antialias), and nearest upsampling by an integer factor.
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::params::Params;

/// Splits a shape into (planes, h, w), refusing fewer than two axes or empty planes.
fn planes_hw(x: &Tensor, what: &str) -> Result<(usize, usize, usize)> {
    let s = x.shape();
    if s.len() < 2 || s[s.len() - 1] == 0 || s[s.len() - 2] == 0 {
        return Err(GpuError::Shape(format!(
            "{what} needs a [..., H, W] tensor with H, W ≥ 1, got {s:?}"
        )));
    }
    let (h, w) = (s[s.len() - 2], s[s.len() - 1]);
    Ok((x.numel() / (h * w), h, w))
}

/// PyTorch's `area_pixel_compute_scale` for an explicit output size (in f32, as PyTorch on f32 data).
pub fn bilinear_scale(input: usize, output: usize, align_corners: bool) -> f32 {
    if align_corners {
        if output > 1 {
            (input - 1) as f32 / (output - 1) as f32
        } else {
            0.0
        }
    } else {
        input as f32 / output as f32
    }
}

/// Bilinear resize of `x` `[..., H, W]` to `[..., size.0, size.1]`, as PyTorch's
/// `F.interpolate(x, size, mode="bilinear", align_corners=...)`.
pub fn resize_bilinear(
    b: &mut Batch,
    x: &Tensor,
    size: (usize, usize),
    align_corners: bool,
) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "resize input")?;
    let (planes, h, w) = planes_hw(x, "bilinear resize")?;
    let (ho, wo) = size;
    if ho == 0 || wo == 0 {
        return Err(GpuError::Shape(format!(
            "bilinear resize to {ho}x{wo}: sizes must be at least 1"
        )));
    }
    let mut shape = x.shape().to_vec();
    let r = shape.len();
    shape[r - 2] = ho;
    shape[r - 1] = wo;
    let out = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    let items = planes * ho * wo.div_ceil(4);
    let params = Params::new()
        .u(h)
        .u(w)
        .u(ho)
        .u(wo)
        .u(items)
        .u(align_corners as usize)
        .u(1)
        .u(0)
        .f(bilinear_scale(h, ho, align_corners))
        .f(bilinear_scale(w, wo, align_corners));
    let k = b.ctx().kernel("nn/resize.wgsl", "bilinear", &[])?;
    b.dispatch(
        &k,
        params.bytes(),
        &[x, &out],
        Grid::cover(items as u64, 256),
    )?;
    Ok(out)
}

/// Nearest upsampling of `x` `[..., H, W]` by an integer `factor` (`out[y][x] = in[y / f][x / f]`, as
/// PyTorch's `mode="nearest"` and ONNX `Resize` nearest/asymmetric/floor at integer scales).
pub fn upsample_nearest(b: &mut Batch, x: &Tensor, factor: usize) -> Result<Tensor> {
    x.expect_dtype(DType::F32, "upsample input")?;
    let (planes, h, w) = planes_hw(x, "nearest upsample")?;
    if factor == 0 {
        return Err(GpuError::Shape(
            "nearest upsample factor must be at least 1".into(),
        ));
    }
    let (ho, wo) = (h * factor, w * factor);
    let mut shape = x.shape().to_vec();
    let r = shape.len();
    shape[r - 2] = ho;
    shape[r - 1] = wo;
    let out = Tensor::zeros(b.ctx(), &shape, DType::F32)?;
    if factor == 2 && w.is_multiple_of(2) {
        // The common case, with whole vec4 stores.
        let items = planes * h * w / 2;
        let k = b.ctx().kernel("nn/resize_nearest2.wgsl", "nearest2", &[])?;
        b.dispatch(
            &k,
            Params::new().u(items).u(w / 2).bytes(),
            &[x, &out],
            Grid::cover(items as u64, 256),
        )?;
        return Ok(out);
    }
    let items = planes * ho * wo.div_ceil(4);
    let params = Params::new()
        .u(h)
        .u(w)
        .u(ho)
        .u(wo)
        .u(items)
        .u(0)
        .u(factor)
        .u(0)
        .f(0.0)
        .f(0.0);
    let k = b.ctx().kernel("nn/resize.wgsl", "nearest", &[])?;
    b.dispatch(
        &k,
        params.bytes(),
        &[x, &out],
        Grid::cover(items as u64, 256),
    )?;
    Ok(out)
}

/// CPU references in f32 with PyTorch's source-index formula (they agree with PyTorch 2.x to a few ulps).
pub mod cpu {
    use super::bilinear_scale;

    fn source(d: usize, scale: f32, align_corners: bool) -> f32 {
        if align_corners {
            scale * d as f32
        } else {
            (scale * (d as f32 + 0.5) - 0.5).max(0.0)
        }
    }

    /// Taps (i0, i1, λ0, λ1) along one axis.
    fn taps(d: usize, n: usize, scale: f32, align_corners: bool) -> (usize, usize, f32, f32) {
        let s = source(d, scale, align_corners);
        let i0 = (s as usize).min(n - 1);
        let i1 = if i0 + 1 < n { i0 + 1 } else { i0 };
        let l1 = s - i0 as f32;
        (i0, i1, 1.0 - l1, l1)
    }

    /// `x` is `planes` planes of `h`×`w`.
    pub fn resize_bilinear(
        x: &[f32],
        (h, w): (usize, usize),
        (ho, wo): (usize, usize),
        align_corners: bool,
    ) -> Vec<f32> {
        let planes = x.len() / (h * w);
        let (sy, sx) = (
            bilinear_scale(h, ho, align_corners),
            bilinear_scale(w, wo, align_corners),
        );
        let mut out = Vec::with_capacity(planes * ho * wo);
        for p in 0..planes {
            let xp = &x[p * h * w..(p + 1) * h * w];
            for oy in 0..ho {
                let (y0, y1, ly0, ly1) = taps(oy, h, sy, align_corners);
                for ox in 0..wo {
                    let (x0, x1, lx0, lx1) = taps(ox, w, sx, align_corners);
                    let top = lx0 * xp[y0 * w + x0] + lx1 * xp[y0 * w + x1];
                    let bottom = lx0 * xp[y1 * w + x0] + lx1 * xp[y1 * w + x1];
                    out.push(ly0 * top + ly1 * bottom);
                }
            }
        }
        out
    }

    pub fn upsample_nearest(x: &[f32], (h, w): (usize, usize), factor: usize) -> Vec<f32> {
        let planes = x.len() / (h * w);
        let (ho, wo) = (h * factor, w * factor);
        let mut out = Vec::with_capacity(planes * ho * wo);
        for p in 0..planes {
            for oy in 0..ho {
                for ox in 0..wo {
                    out.push(x[(p * h + oy / factor) * w + ox / factor]);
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

    /// Every bilinear golden of `ops.safetensors` (section (d) of the Stylos reference README: the
    /// original's align-corners resizes, including downsampling and the size-1 edge cases).
    #[test]
    fn bilinear_matches_the_reference_goldens() {
        let Some(path) = reference_path("stylos/ops.safetensors") else {
            return;
        };
        let file = crate::weights::WeightFile::open(&path).unwrap();
        let ctx = test_ctx();
        let mut cases = 0;
        for name in file.names() {
            let Some(stem) = name
                .strip_prefix("bilinear.")
                .and_then(|n| n.strip_suffix(".in"))
            else {
                continue;
            };
            let (xs, xv) = file.f32(&name, None).unwrap();
            let (os, ov) = file.f32(&format!("bilinear.{stem}.out"), None).unwrap();
            let x = Tensor::from_f32(&ctx, &xs, &xv).unwrap();
            let mut b = Batch::new(&ctx);
            let y = resize_bilinear(&mut b, &x, (os[2], os[3]), true).unwrap();
            b.submit().unwrap();
            let got = y.to_f32_vec(&ctx).unwrap();
            let scale = ov.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            let err = max_abs_diff(&got, &ov);
            assert!(err <= 1e-5 * scale.max(1.0), "bilinear {stem}: {err}");
            cases += 1;
        }
        assert!(cases >= 10, "only {cases} bilinear goldens found");
    }

    #[test]
    fn bilinear_reference_matches_pytorch_values() {
        let x = [0.0f32, 1.0, 2.0, 3.0];
        // F.interpolate(torch.arange(4.).view(1, 1, 1, 4), size=(1, 8), mode="bilinear")
        let up = cpu::resize_bilinear(&x, (1, 4), (1, 8), false);
        assert_eq!(up, [0.0, 0.25, 0.75, 1.25, 1.75, 2.25, 2.75, 3.0]);
        // ... size=(1, 2): [0.5, 2.5]; size=(1, 1): [1.5], or [0] with align_corners=True.
        assert_eq!(cpu::resize_bilinear(&x, (1, 4), (1, 2), false), [0.5, 2.5]);
        assert_eq!(cpu::resize_bilinear(&x, (1, 4), (1, 1), false), [1.5]);
        assert_eq!(cpu::resize_bilinear(&x, (1, 4), (1, 1), true), [0.0]);
        // align_corners=True keeps both ends: size 7 samples at 0, 0.5, ..., 3.
        let ac = cpu::resize_bilinear(&x, (1, 4), (1, 7), true);
        assert_eq!(ac, [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
    }

    #[test]
    fn resize_matches_the_cpu_reference() {
        let ctx = test_ctx();
        let mut r = rng(21);
        let cases: &[([usize; 4], (usize, usize))] = &[
            ([1, 1, 1, 1], (1, 1)),
            ([1, 1, 1, 1], (4, 5)),
            ([2, 3, 4, 4], (8, 8)),
            ([1, 2, 5, 7], (13, 3)),
            ([1, 3, 6, 6], (1, 1)),
            ([1, 2, 9, 1], (4, 6)),
            ([1, 4, 16, 12], (7, 31)),
            ([2, 2, 3, 8], (5, 5)),
        ];
        let mut batch = Batch::new(&ctx);
        let mut pending = Vec::new();
        for &(xs, size) in cases {
            let xv = random_vec(&mut r, xs.iter().product(), 4.0);
            let xt = Tensor::from_f32(&ctx, &xs, &xv).unwrap();
            for align in [false, true] {
                let y = resize_bilinear(&mut batch, &xt, size, align).unwrap();
                assert_eq!(y.shape(), [xs[0], xs[1], size.0, size.1]);
                let want = cpu::resize_bilinear(&xv, (xs[2], xs[3]), size, align);
                pending.push((y, want, format!("{xs:?} -> {size:?} align {align}")));
            }
            for factor in [1, 2, 3] {
                let y = upsample_nearest(&mut batch, &xt, factor).unwrap();
                assert_eq!(y.shape(), [xs[0], xs[1], xs[2] * factor, xs[3] * factor]);
                let want = cpu::upsample_nearest(&xv, (xs[2], xs[3]), factor);
                pending.push((y, want, format!("{xs:?} nearest x{factor}")));
            }
        }
        batch.submit().unwrap();
        let outs: Vec<&Tensor> = pending.iter().map(|(y, _, _)| y).collect();
        let got = ctx.read_all(&outs).unwrap();
        for (g, (_, want, what)) in got.iter().zip(&pending) {
            // The same f32 formula; only FMA contraction may differ.
            assert_close(g, want, 2e-6, 1e-6, what);
        }
    }

    #[test]
    fn resize_rejects_bad_sizes() {
        let ctx = test_ctx();
        let x = Tensor::zeros(&ctx, &[1, 1, 2, 2], DType::F32).unwrap();
        let mut b = Batch::new(&ctx);
        assert!(resize_bilinear(&mut b, &x, (0, 3), false).is_err());
        assert!(upsample_nearest(&mut b, &x, 0).is_err());
        let v = Tensor::zeros(&ctx, &[4], DType::F32).unwrap();
        assert!(resize_bilinear(&mut b, &v, (2, 2), true).is_err());
    }
}

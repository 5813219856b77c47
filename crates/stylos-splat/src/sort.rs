//! Stable GPU radix sort of u32 values by 32- or 64-bit keys, 4 bits per pass, with the element count
//! on the GPU (so counts produced by earlier kernels never come back to the CPU).
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

/// Sorted keys and values. `hi` is present for 64-bit keys.
pub struct Sorted {
    pub lo: Tensor,
    pub hi: Option<Tensor>,
    pub values: Tensor,
}

/// Sorts the first `count[0]` entries of (`hi`:`lo`, `values`) by key, stably. `bits` is how many low
/// bits of the key take part (at most 64, or 32 without `hi`); buffers hold at least `count[0]` entries.
pub fn radix_sort(
    b: &mut Batch,
    lo: &Tensor,
    hi: Option<&Tensor>,
    values: &Tensor,
    count: &Tensor,
    bits: u32,
) -> Result<Sorted> {
    sort(b, lo, hi, values, count, bits, None)
}

/// As [`radix_sort`], running only the first `plan[0]` passes of 4 bits (at least one), a number an
/// earlier kernel wrote once it knew how many key bits are in use; the rest are dispatched empty.
pub fn radix_sort_planned(
    b: &mut Batch,
    lo: &Tensor,
    hi: Option<&Tensor>,
    values: &Tensor,
    count: &Tensor,
    max_bits: u32,
    plan: &Tensor,
) -> Result<Sorted> {
    sort(b, lo, hi, values, count, max_bits, Some(plan))
}

fn sort(
    b: &mut Batch,
    lo: &Tensor,
    hi: Option<&Tensor>,
    values: &Tensor,
    count: &Tensor,
    bits: u32,
    plan: Option<&Tensor>,
) -> Result<Sorted> {
    let capacity = lo.numel();
    let max_bits = if hi.is_some() { 64 } else { 32 };
    if bits == 0 || bits > max_bits {
        return Err(GpuError::Shape(format!(
            "radix sort of {bits}-bit keys (at most {max_bits})"
        )));
    }
    for (t, what) in [
        (Some(lo), "keys"),
        (hi, "high keys"),
        (Some(values), "values"),
    ] {
        if let Some(t) = t
            && (t.numel() != capacity || !matches!(t.dtype(), DType::U32 | DType::I32))
        {
            return Err(GpuError::Shape(format!(
                "radix sort {what}: {:?} {:?}, expected {capacity} u32",
                t.shape(),
                t.dtype()
            )));
        }
    }
    let ctx = b.ctx();
    let blocks = capacity.div_ceil(1024).max(1);
    let hist = Tensor::zeros(ctx, &[16 * blocks], DType::U32)?;
    let placeholder = ctx.placeholder();
    let spare = |t: &Tensor| Tensor::zeros(ctx, t.shape(), DType::U32);
    let scratch_set = || -> Result<Set> {
        Ok(Set {
            lo: spare(lo)?,
            hi: hi.map(spare).transpose()?,
            values: spare(values)?,
        })
    };
    // Pass 0 reads the inputs into set 1; later passes alternate 1 → 2 → 1 ..., so the caller's
    // tensors are never overwritten.
    let input = Set {
        lo: lo.clone(),
        hi: hi.cloned(),
        values: values.clone(),
    };
    let max_passes = bits.div_ceil(4);
    let sets = [
        scratch_set()?,
        if max_passes > 1 {
            scratch_set()?
        } else {
            input.clone()
        },
    ];
    // A write target for the unused high keys; it must not alias any read binding.
    let hi_sink = Tensor::zeros(ctx, &[4], DType::U32)?;
    // Per pass: [block grid, scan grid]; then the two parity copies (see radix_plan.wgsl).
    let planned = match plan {
        Some(plan) => {
            let args = Tensor::zeros(ctx, &[8 * max_passes as usize + 8], DType::U32)?;
            let k = ctx.kernel("splat/radix_plan.wgsl", "radix_plan", &[])?;
            let max_per_dim =
                stylos_gpu::wgpu::Limits::default().max_compute_workgroups_per_dimension;
            let p = [max_passes, max_per_dim, 0, 0];
            b.dispatch(
                &k,
                bytemuck::cast_slice(&p),
                &[count, plan, &args],
                Grid::xyz(1, 1, 1),
            )?;
            Some(args)
        }
        None => None,
    };
    let args = b.indirect_args(count, 0, 1024)?;
    let k_hist = ctx.kernel("splat/radix_histogram.wgsl", "radix_histogram", &[])?;
    let k_scan = ctx.kernel("splat/radix_scan.wgsl", "radix_scan", &[])?;
    let wide = hi.is_some() as u32;
    let k_scatter = ctx.kernel(
        "splat/radix_scatter.wgsl",
        "radix_scatter",
        &[("WIDE", wide as f64)],
    )?;
    for pass in 0..max_passes {
        let src = if pass == 0 {
            &input
        } else {
            &sets[(pass as usize + 1) % 2]
        };
        let dst = &sets[pass as usize % 2];
        let params = [4 * pass, 0, 0, 0];
        let params = bytemuck::cast_slice(&params);
        let hi_in = src.hi.as_ref().unwrap_or(&placeholder);
        let hi_out = dst.hi.as_ref().unwrap_or(&hi_sink);
        let (grid_args, grid_at, scan_at) = match &planned {
            Some(a) => (a, pass as u64 * 32, pass as u64 * 32 + 16),
            None => (&args, 0, 0),
        };
        // The histogram reads only the word that holds this pass's digit.
        let digit_word = if 4 * pass >= 32 { hi_in } else { &src.lo };
        b.dispatch_indirect(
            &k_hist,
            params,
            &[count, digit_word, &hist],
            grid_args,
            grid_at,
        )?;
        match &planned {
            Some(a) => b.dispatch_indirect(&k_scan, params, &[count, &hist], a, scan_at)?,
            None => b.dispatch(&k_scan, params, &[count, &hist], Grid::xyz(1, 1, 1))?,
        }
        let tensors = [
            count,
            &hist,
            &src.lo,
            hi_in,
            &src.values,
            &dst.lo,
            hi_out,
            &dst.values,
        ];
        b.dispatch_indirect(&k_scatter, params, &tensors, grid_args, grid_at)?;
    }
    if let Some(a) = &planned
        && max_passes > 1
    {
        // After k passes the data is in set 1 (k odd) or 2 (k even); radix_plan enables at most one
        // of these copies, the one that moves it to where all passes would have left it.
        let k = ctx.kernel("splat/radix_copy.wgsl", "radix_copy", &[])?;
        let p = [wide, 0, 0, 0];
        let at = 32 * max_passes as u64;
        let [s1, s2] = &sets;
        for (src, dst, offset) in [(s1, s2, at), (s2, s1, at + 16)] {
            let hi_in = src.hi.as_ref().unwrap_or(&placeholder);
            let hi_out = dst.hi.as_ref().unwrap_or(&hi_sink);
            let tensors = [
                count,
                &src.lo,
                hi_in,
                &src.values,
                &dst.lo,
                hi_out,
                &dst.values,
            ];
            b.dispatch_indirect(&k, bytemuck::cast_slice(&p), &tensors, a, offset)?;
        }
    }
    let [s1, s2] = sets;
    let out = if max_passes % 2 == 1 { s1 } else { s2 };
    Ok(Sorted {
        lo: out.lo,
        hi: out.hi,
        values: out.values,
    })
}

/// Keys, optional high keys and values of one stage of the sort.
#[derive(Clone)]
struct Set {
    lo: Tensor,
    hi: Option<Tensor>,
    values: Tensor,
}

/// CPU reference: a stable sort of (key, value) pairs by key.
pub mod cpu {
    pub fn radix_sort(keys: &[u64], values: &[u32]) -> (Vec<u64>, Vec<u32>) {
        let mut pairs: Vec<(u64, u32)> = keys.iter().copied().zip(values.iter().copied()).collect();
        pairs.sort_by_key(|p| p.0);
        pairs.into_iter().unzip()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use stylos_gpu::{GpuContext, GpuOptions};

    fn check(ctx: &GpuContext, n: usize, capacity: usize, bits: u32, wide: bool, seed: u64) {
        let mut r = StdRng::seed_from_u64(seed);
        let mask = if bits == 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        // Few distinct keys, so stability matters.
        let keys: Vec<u64> = (0..capacity)
            .map(|_| {
                r.random::<u64>()
                    & mask
                    & if r.random_bool(0.5) {
                        0xff00_0000_0000_00ff
                    } else {
                        u64::MAX
                    }
            })
            .collect();
        let values: Vec<u32> = (0..capacity as u32).collect();
        let lo: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
        let hi: Vec<u32> = keys.iter().map(|&k| (k >> 32) as u32).collect();
        let t_lo = Tensor::from_u32(ctx, &[capacity], &lo).unwrap();
        let t_hi = Tensor::from_u32(ctx, &[capacity], &hi).unwrap();
        let t_val = Tensor::from_u32(ctx, &[capacity], &values).unwrap();
        let t_count = Tensor::from_u32(ctx, &[1], &[n as u32]).unwrap();
        let mut batch = Batch::new(ctx);
        let sorted = radix_sort(
            &mut batch,
            &t_lo,
            wide.then_some(&t_hi),
            &t_val,
            &t_count,
            bits,
        )
        .unwrap();
        batch.submit().unwrap();
        let got_lo = sorted.lo.to_u32_vec(ctx).unwrap();
        let got_val = sorted.values.to_u32_vec(ctx).unwrap();
        let got_hi = sorted.hi.as_ref().map(|h| h.to_u32_vec(ctx).unwrap());
        let used: Vec<u64> = keys[..n]
            .iter()
            .map(|&k| if wide { k } else { k & 0xffff_ffff })
            .collect();
        let (want_keys, want_vals) = cpu::radix_sort(&used, &values[..n]);
        let what = format!("n={n} capacity={capacity} bits={bits} wide={wide}");
        assert_eq!(
            t_lo.to_u32_vec(ctx).unwrap(),
            lo,
            "{what}: input keys untouched"
        );
        assert_eq!(
            t_val.to_u32_vec(ctx).unwrap(),
            values,
            "{what}: input values untouched"
        );
        assert_eq!(&got_val[..n], &want_vals[..], "{what}: values");
        for i in 0..n {
            let k = got_lo[i] as u64 | got_hi.as_ref().map_or(0, |h| (h[i] as u64) << 32);
            assert_eq!(k, want_keys[i], "{what}: key {i}");
        }
    }

    /// Keys that use few bits, sorted with the pass count decided on the GPU (even and odd counts
    /// of executed passes, against even and odd maxima).
    #[test]
    fn planned_sorts_skip_unused_passes() {
        let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
        let mut r = StdRng::seed_from_u64(5);
        for (n, key_bits, passes, max_bits, wide) in [
            (3000usize, 9u32, 3u32, 63u32, true),
            (3000, 16, 4, 63, true),
            (2000, 12, 3, 32, false),
            (2000, 12, 3, 24, false),
            (500, 30, 8, 60, true),
        ] {
            let keys: Vec<u64> = (0..n)
                .map(|_| r.random::<u64>() & ((1 << key_bits) - 1))
                .collect();
            let lo: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
            let hi: Vec<u32> = keys.iter().map(|&k| (k >> 32) as u32).collect();
            let values: Vec<u32> = (0..n as u32).collect();
            let t = |v: &[u32]| Tensor::from_u32(&ctx, &[v.len()], v).unwrap();
            let (tl, th, tv) = (t(&lo), t(&hi), t(&values));
            let count = t(&[n as u32]);
            let plan = t(&[passes]);
            let mut batch = Batch::new(&ctx);
            let sorted = radix_sort_planned(
                &mut batch,
                &tl,
                wide.then_some(&th),
                &tv,
                &count,
                max_bits,
                &plan,
            )
            .unwrap();
            batch.submit().unwrap();
            let (want_keys, want_vals) = cpu::radix_sort(&keys, &values);
            let what = format!(
                "{key_bits}-bit keys in {passes} of {} passes",
                max_bits.div_ceil(4)
            );
            assert_eq!(
                sorted.values.to_u32_vec(&ctx).unwrap(),
                want_vals,
                "{what}: values"
            );
            let got: Vec<u64> = sorted
                .lo
                .to_u32_vec(&ctx)
                .unwrap()
                .iter()
                .map(|&v| v as u64)
                .collect();
            let want_lo: Vec<u64> = want_keys.iter().map(|&k| k & 0xffff_ffff).collect();
            assert_eq!(got, want_lo, "{what}: keys");
        }
    }

    #[test]
    fn sorts_like_a_stable_cpu_sort() {
        let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
        for (i, &(n, cap, bits, wide)) in [
            (0usize, 1usize, 32u32, false),
            (1, 1, 32, false),
            (1023, 1500, 32, false),
            (1025, 1025, 12, false),
            (5000, 7000, 64, true),
            (70_001, 70_001, 63, true),
            (3, 3, 64, true),
        ]
        .iter()
        .enumerate()
        {
            check(&ctx, n, cap, bits, wide, i as u64);
        }
    }
}

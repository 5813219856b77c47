//! The runtime on the real adapter (lavapipe in CI): tensors, kernels, batches, limits, profiling.
use stylos_gpu::{Batch, DType, GpuContext, GpuError, GpuOptions, Grid, Tensor};

fn ctx() -> GpuContext {
    GpuContext::new(&GpuOptions {
        profile: true,
        ..Default::default()
    })
    .expect("a GPU adapter (lavapipe in CI)")
}

#[test]
fn tensors_round_trip_in_every_dtype() {
    let ctx = ctx();
    let data: Vec<f32> = (0..7).map(|i| i as f32 * 0.5 - 1.0).collect();
    for dtype in [DType::F32, DType::F16, DType::BF16] {
        let t = Tensor::from_f32_as(&ctx, &[7], &data, dtype).unwrap();
        assert_eq!(t.to_f32_vec(&ctx).unwrap(), data, "{dtype:?}");
    }
    let u = Tensor::from_u32(&ctx, &[3], &[1, 2, u32::MAX]).unwrap();
    assert_eq!(u.to_u32_vec(&ctx).unwrap(), vec![1, 2, u32::MAX]);
    assert!(matches!(
        Tensor::from_f32(&ctx, &[2, 2], &[1.0]),
        Err(GpuError::DataLength { .. })
    ));
}

#[test]
fn bindings_over_the_limit_are_refused() {
    let ctx = ctx();
    let limit = ctx.max_binding_bytes();
    let too_many = (limit / 4 + 1) as usize;
    let err = Tensor::zeros(&ctx, &[too_many], DType::F32).unwrap_err();
    assert!(matches!(err, GpuError::BindingTooLarge { .. }), "{err}");
    assert!(err.to_string().contains("binding limit"), "{err}");
}

#[test]
fn kernels_are_cached_and_large_grids_are_split() {
    let ctx = ctx();
    let k1 = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    let k2 = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    assert!(std::sync::Arc::ptr_eq(&k1, &k2));
    // 70,000 workgroups of 64: more than one grid dimension allows.
    let n = 70_000usize * 64 + 13;
    let t = Tensor::zeros(&ctx, &[n], DType::U32).unwrap();
    let mut batch = Batch::new(&ctx);
    let grid = Grid::cover(n as u64, 64);
    assert!(grid.0[1] > 1);
    batch
        .dispatch(&k1, bytemuck::bytes_of(&[n as u32, 0, 0, 0]), &[&t], grid)
        .unwrap();
    batch.submit().unwrap();
    let out = t.to_u32_vec(&ctx).unwrap();
    assert!(
        out.iter().enumerate().all(|(i, &v)| v == i as u32),
        "every index written once"
    );
    if ctx.caps.timestamps {
        let timings = ctx.take_timings();
        assert_eq!(timings.len(), 1);
        assert!(timings[0].label.contains("fill") && timings[0].nanos > 0.0);
    }
}

#[test]
fn unknown_shaders_are_errors() {
    let ctx = ctx();
    assert!(matches!(
        ctx.kernel("nope.wgsl", "main", &[]),
        Err(GpuError::UnknownShader(_))
    ));
    assert!(matches!(
        ctx.kernel("gpu/fill.wgsl", "missing_entry", &[]),
        Err(GpuError::Pipeline { .. })
    ));
}

#[test]
fn indirect_dispatch_sizes_come_from_the_gpu() {
    let ctx = ctx();
    let fill = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    for n in [0usize, 1, 64, 65, 70_000 * 64 + 5] {
        let count = Tensor::from_u32(&ctx, &[1], &[n as u32]).unwrap();
        let t = Tensor::zeros(&ctx, &[n.max(1)], DType::U32).unwrap();
        let mut batch = Batch::new(&ctx);
        let args = batch.indirect_args(&count, 0, 64).unwrap();
        batch
            .dispatch_indirect(
                &fill,
                bytemuck::bytes_of(&[n as u32, 0, 0, 0]),
                &[&t],
                &args,
                0,
            )
            .unwrap();
        batch.submit().unwrap();
        let out = t.to_u32_vec(&ctx).unwrap();
        assert!(
            out.iter().take(n).enumerate().all(|(i, &v)| v == i as u32),
            "n = {n}"
        );
        let a = args.to_u32_vec(&ctx).unwrap();
        assert!(
            a[0] <= 65_535 && a[1] <= 65_535 && (a[0] as usize * a[1] as usize * 64) >= n,
            "{a:?}"
        );
    }
}

#[test]
fn a_wrong_binding_list_is_an_error_not_a_panic() {
    let ctx = ctx();
    let fill = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    let t = Tensor::zeros(&ctx, &[4], DType::U32).unwrap();
    let mut batch = Batch::new(&ctx);
    let err = batch
        .dispatch(&fill, &[0; 16], &[&t, &t], Grid::xyz(1, 1, 1))
        .unwrap_err();
    assert!(matches!(err, GpuError::Validation(_)), "{err}");
}

#[test]
fn dispatches_and_copies_interleave_and_an_unsubmitted_batch_drops_cleanly() {
    // Dispatches share a compute pass that every copy ends: fill, copy, fill again, copy again.
    let ctx = ctx();
    let fill = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    let n = 100u32;
    let (a, b, c) = (
        Tensor::zeros(&ctx, &[n as usize], DType::U32).unwrap(),
        Tensor::zeros(&ctx, &[n as usize], DType::U32).unwrap(),
        Tensor::zeros(&ctx, &[n as usize], DType::U32).unwrap(),
    );
    let mut batch = Batch::new(&ctx);
    let params = [n, 0, 0, 0];
    batch
        .dispatch(
            &fill,
            bytemuck::bytes_of(&params),
            &[&a],
            Grid::xyz(2, 1, 1),
        )
        .unwrap();
    batch.copy(&a, &b);
    batch
        .dispatch(
            &fill,
            bytemuck::bytes_of(&params),
            &[&c],
            Grid::xyz(2, 1, 1),
        )
        .unwrap();
    batch.copy_range(&c, 8, &a, 0, 16).unwrap();
    assert!(
        batch.copy_range(&c, 2, &a, 0, 16).is_err(),
        "unaligned copy"
    );
    batch.submit().unwrap();
    let want: Vec<u32> = (0..n).collect();
    assert_eq!(b.to_u32_vec(&ctx).unwrap(), want);
    let got = a.to_u32_vec(&ctx).unwrap();
    assert_eq!(&got[..4], &[2, 3, 4, 5]);
    assert_eq!(&got[4..], &want[4..]);
    // A batch with an open pass, dropped without submitting, leaves the device usable.
    let mut dropped = Batch::new(&ctx);
    dropped
        .dispatch(
            &fill,
            bytemuck::bytes_of(&params),
            &[&a],
            Grid::xyz(2, 1, 1),
        )
        .unwrap();
    drop(dropped);
    let mut again = Batch::new(&ctx);
    again.copy(&b, &c);
    again.submit().unwrap();
    assert_eq!(c.to_u32_vec(&ctx).unwrap(), want);
}

#[test]
fn a_constant_tensor_derives_once_and_keeps_it_past_a_dropped_batch() {
    let ctx = ctx();
    let fill = ctx.kernel("gpu/fill.wgsl", "fill", &[]).unwrap();
    let n = 64u32;
    let want: Vec<u32> = (0..n).collect();
    let calls = std::cell::Cell::new(0);
    let make = |b: &mut Batch| {
        calls.set(calls.get() + 1);
        let t = Tensor::zeros(b.ctx(), &[n as usize], DType::U32)?;
        b.dispatch(
            &fill,
            bytemuck::bytes_of(&[n, 0, 0, 0]),
            &[&t],
            Grid::xyz(1, 1, 1),
        )?;
        Ok(t)
    };
    let source = Tensor::zeros(&ctx, &[n as usize], DType::F32)
        .unwrap()
        .into_constant();
    assert!(source.is_constant());
    // The first derivation runs in a batch of its own: the caller's batch is dropped unsubmitted and
    // the derived tensor is still complete.
    let mut b = Batch::new(&ctx);
    let first = source.derived(&mut b, "fill", make).unwrap();
    drop(b);
    assert_eq!(first.to_u32_vec(&ctx).unwrap(), want);
    // Later calls, from clones too, return it; another key derives again.
    let mut b = Batch::new(&ctx);
    let again = source.clone().derived(&mut b, "fill", make).unwrap();
    assert_eq!((calls.get(), again.buffer()), (1, first.buffer()));
    source.derived(&mut b, "other", make).unwrap();
    assert_eq!(calls.get(), 2);
    // A reshaped view is constant with a cache of its own (what is derived depends on the shape).
    let view = source.reshape(&[8, 8]).unwrap();
    assert!(view.is_constant());
    view.derived(&mut b, "fill", make).unwrap();
    assert_eq!(calls.get(), 3);
    // A tensor not declared constant records the derivation into the caller's batch every time.
    let plain = Tensor::zeros(&ctx, &[n as usize], DType::F32).unwrap();
    assert!(!plain.is_constant());
    let one = plain.derived(&mut b, "fill", make).unwrap();
    let two = plain.derived(&mut b, "fill", make).unwrap();
    assert_eq!(calls.get(), 5);
    assert_ne!(one.buffer(), two.buffer());
    b.submit().unwrap();
    assert_eq!(two.to_u32_vec(&ctx).unwrap(), want);
}

#[test]
fn a_constant_tensor_keeps_a_derived_texture_out_of_the_pool() {
    let ctx = ctx();
    let calls = std::cell::Cell::new(0);
    let make = |b: &mut Batch| {
        calls.set(calls.get() + 1);
        Ok(b.ctx().texture_3d([2, 3, 4]))
    };
    let source = Tensor::zeros(&ctx, &[16], DType::F32)
        .unwrap()
        .into_constant();
    let mut b = Batch::new(&ctx);
    let first = source.derived_texture(&mut b, "texture", make).unwrap();
    let again = source.derived_texture(&mut b, "texture", make).unwrap();
    assert_eq!(calls.get(), 1);
    assert!(std::sync::Arc::ptr_eq(&first, &again));
    // The cache holds it, so the pool hands out another texture of that size while it lives.
    drop((first, again));
    let other = ctx.texture_3d([2, 3, 4]);
    let kept = source.derived_texture(&mut b, "texture", make).unwrap();
    assert!(!std::sync::Arc::ptr_eq(&other, &kept));
    // A key names one kind of result: asking for a tensor under a texture's key is an error.
    assert!(
        source
            .derived(&mut b, "texture", |b| Tensor::zeros(
                b.ctx(),
                &[1],
                DType::F32
            ))
            .is_err()
    );
    b.submit().unwrap();
}

#[test]
fn an_allocation_over_the_adapters_limits_is_an_error_that_says_what_to_try() {
    let ctx = ctx();
    // Through the tensor API: refused before wgpu sees it.
    let too_many = (ctx.max_binding_bytes() / 4 + 1) as usize;
    let err = Tensor::zeros(&ctx, &[too_many, 1], DType::F32).unwrap_err();
    assert!(GpuError::suggests_less_work(&err.to_string()), "{err}");
    // Straight to the device, over its largest buffer: wgpu reports it outside any error scope.
    // That is recorded (wgpu's default would panic) and surfaces as one error at the next check.
    let over = ctx.limits.max_buffer_size.saturating_add(4);
    let _buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("too large"),
        size: over,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let err = ctx.check_device().unwrap_err();
    assert!(matches!(err, GpuError::Device(_)), "{err}");
    let text = err.to_string();
    assert!(
        text.starts_with("the GPU failed earlier in this job"),
        "{text}"
    );
    assert!(GpuError::suggests_less_work(&text), "{text}");
    // Taken once: the device stays usable for the next job.
    assert!(ctx.check_device().is_ok());
    let t = Tensor::from_f32(&ctx, &[3], &[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(t.to_f32_vec(&ctx).unwrap(), vec![1.0, 2.0, 3.0]);
}

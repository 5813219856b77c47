//! The GPU rasterizer against the CPU reference renderer on randomized scenes: Gaussians behind the
//! camera, straddling the near plane, far off screen, with degenerate scales, SH degrees 0 to 3,
//! both quaternion orders, covariance input and a background colour.
use rand::{Rng, SeedableRng, rngs::StdRng};
use stylos::gpu::{GpuContext, GpuOptions, Tensor};
use stylos::splat::raster::{
    QuatOrder, RasterCamera, RasterKernel, Rasterizer, Shape, Splats, cpu,
};

struct Scene {
    means: Vec<[f32; 3]>,
    scales: Vec<[f32; 3]>,
    rotations: Vec<[f32; 4]>,
    opacities: Vec<f32>,
    sh: Vec<f32>,
    degree: u32,
}

fn random_scene(r: &mut StdRng, n: usize, degree: u32) -> Scene {
    let k = ((degree + 1) * (degree + 1)) as usize;
    let mut s = Scene {
        means: vec![],
        scales: vec![],
        rotations: vec![],
        opacities: vec![],
        sh: vec![],
        degree,
    };
    for i in 0..n {
        let z = match i % 10 {
            0 => r.random_range(-3.0..-0.1),  // behind the camera
            1 => r.random_range(-0.05..0.15), // around the near plane (0.1)
            _ => r.random_range(0.5..8.0),
        };
        let spread = if i % 10 == 2 { 40.0 } else { 1.5 }; // some far off screen
        s.means.push([
            r.random_range(-spread..spread),
            r.random_range(-spread..spread),
            z,
        ]);
        let scale = if i % 10 == 3 {
            [0.0, 0.0, 0.0]
        } else {
            [
                r.random_range(0.01..0.4),
                r.random_range(0.01..0.4),
                r.random_range(0.001..0.4),
            ]
        };
        s.scales.push(scale);
        s.rotations
            .push(std::array::from_fn(|_| r.random_range(-1.0..1.0)));
        s.opacities.push(r.random_range(0.0..1.0));
        s.sh.extend((0..k * 3).map(|_| r.random_range(-0.6..0.6)));
    }
    s
}

fn camera(w: u32, h: u32) -> RasterCamera {
    // A slightly rotated camera at the origin looking down +z.
    let (c, s) = (0.2f32.cos(), 0.2f32.sin());
    RasterCamera {
        world_to_camera: [[c, 0.0, s, 0.1], [0.0, 1.0, 0.0, -0.2], [-s, 0.0, c, 0.3]],
        fx: 0.9 * w as f32,
        fy: 0.9 * w as f32,
        cx: 0.45 * w as f32,
        cy: 0.55 * h as f32,
        width: w,
        height: h,
        near: 0.1,
        far: 100.0,
    }
}

fn check(
    ctx: &GpuContext,
    s: &Scene,
    cam: &RasterCamera,
    order: QuatOrder,
    covariance: bool,
    bg: [f32; 3],
    what: &str,
) {
    let n = s.opacities.len();
    let rotations: Vec<[f32; 4]> = match order {
        QuatOrder::Wxyz => s.rotations.clone(),
        QuatOrder::Xyzw => s
            .rotations
            .iter()
            .map(|q| [q[1], q[2], q[3], q[0]])
            .collect(),
    };
    // Covariances from the CPU reference's own construction, to test that input path.
    let covs: Vec<[f32; 6]> = (0..n)
        .map(|i| {
            let c = cpu::covariance_from_scale_rotation(s.scales[i], s.rotations[i])
                .map(|r| r.map(|v| v as f32));
            [c[0][0], c[0][1], c[0][2], c[1][1], c[1][2], c[2][2]]
        })
        .collect();
    let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    let up = |shape: &[usize], v: &[f32]| Tensor::from_f32(ctx, shape, v).unwrap();
    let k = ((s.degree + 1) * (s.degree + 1)) as usize;
    let tm = up(&[n, 3], &flat(&s.means));
    let ts = up(&[n, 3], &flat(&s.scales));
    let tq = up(
        &[n, 4],
        &rotations.iter().flatten().copied().collect::<Vec<_>>(),
    );
    let tc = up(&[n, 6], &covs.iter().flatten().copied().collect::<Vec<_>>());
    let to = up(&[n], &s.opacities);
    let tsh = up(&[n, k, 3], &s.sh);
    let shape = if covariance {
        Shape::Covariance(&tc)
    } else {
        Shape::ScaleRotation {
            scales: &ts,
            rotations: &tq,
            order,
        }
    };
    let splats = Splats {
        means: &tm,
        shape,
        opacities: &to,
        sh: &tsh,
        sh_degree: s.degree,
    };
    let images: Vec<_> = [
        RasterKernel::Shared,
        RasterKernel::Direct,
        RasterKernel::Subgroup,
    ]
    .into_iter()
    .map(|kernel| {
        Rasterizer::with_kernel(kernel)
            .render(ctx, &splats, cam, bg)
            .unwrap()
    })
    .collect();
    // The compositing kernels run the same arithmetic in the same order.
    for (image, name) in images[1..].iter().zip(["direct", "subgroup"]) {
        assert_eq!(
            images[0].rgba, image.rgba,
            "{what}: shared and {name} kernels differ"
        );
        assert_eq!(
            images[0].depth, image.depth,
            "{what}: shared and {name} kernels differ in depth"
        );
    }
    let image = &images[0];
    let g = cpu::Gaussians {
        means: &s.means,
        scales: &s.scales,
        rotations: &rotations,
        order,
        covariances: covariance.then_some(covs.as_slice()),
        opacities: &s.opacities,
        sh: &s.sh,
        sh_degree: s.degree,
    };
    let (rgba, depth) = cpu::render(&g, cam, bg);
    // f32 on the GPU against f64 on the CPU; a pixel whose transmittance lands right at a threshold
    // can legitimately differ, so allow a handful of such pixels and bound the rest tightly.
    let bad = image
        .rgba
        .iter()
        .zip(&rgba)
        .filter(|(g, c)| (*g - *c).abs() > 1e-4 + 1e-3 * c.abs())
        .count();
    let pixels = (cam.width * cam.height) as usize;
    if n >= 40 {
        let covered = (0..pixels).filter(|&i| rgba[4 * i + 3] > 0.05).count();
        assert!(
            covered * 10 >= pixels,
            "{what}: the scene covers only {covered} of {pixels} pixels"
        );
    }
    assert!(
        bad * 1000 <= rgba.len(),
        "{what}: {bad} of {} values differ from the CPU reference",
        rgba.len()
    );
    let bad_depth = (0..pixels)
        .filter(|&i| (image.depth[i] - depth[i]).abs() > 1e-3 + 1e-3 * depth[i].abs())
        .count();
    assert!(
        bad_depth * 1000 <= pixels,
        "{what}: {bad_depth} depth values differ"
    );
}

#[test]
fn random_scenes_match_the_cpu_reference() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let mut r = StdRng::seed_from_u64(3);
    for (i, &(n, degree, w, h)) in [
        (1usize, 0u32, 16u32, 16u32),
        (40, 1, 33, 17),
        (300, 2, 64, 48),
        (500, 3, 97, 61),
        (0, 0, 20, 20),
    ]
    .iter()
    .enumerate()
    {
        let s = random_scene(&mut r, n, degree);
        let cam = camera(w, h);
        let what = format!("case {i}: n={n} degree={degree} {w}x{h}");
        check(&ctx, &s, &cam, QuatOrder::Wxyz, false, [0.0; 3], &what);
        check(
            &ctx,
            &s,
            &cam,
            QuatOrder::Xyzw,
            false,
            [0.2, 0.5, 0.9],
            &format!("{what} xyzw + background"),
        );
        check(
            &ctx,
            &s,
            &cam,
            QuatOrder::Wxyz,
            true,
            [0.0; 3],
            &format!("{what} covariance input"),
        );
    }
}

#[test]
fn bad_inputs_are_errors() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let t = |shape: &[usize]| Tensor::zeros(&ctx, shape, stylos::gpu::DType::F32).unwrap();
    let (m, s, q, o, sh) = (t(&[2, 3]), t(&[2, 3]), t(&[2, 4]), t(&[2]), t(&[2, 4, 3]));
    let shape = Shape::ScaleRotation {
        scales: &s,
        rotations: &q,
        order: QuatOrder::Wxyz,
    };
    let wrong_degree = Splats {
        means: &m,
        shape,
        opacities: &o,
        sh: &sh,
        sh_degree: 2,
    };
    assert!(
        Rasterizer::new()
            .render(&ctx, &wrong_degree, &camera(8, 8), [0.0; 3])
            .is_err()
    );
    let ok = Splats {
        sh_degree: 1,
        ..wrong_degree
    };
    let mut cam = camera(8, 8);
    cam.fx = f32::NAN;
    assert!(Rasterizer::new().render(&ctx, &ok, &cam, [0.0; 3]).is_err());
    cam = camera(8, 8);
    cam.width = 0;
    assert!(Rasterizer::new().render(&ctx, &ok, &cam, [0.0; 3]).is_err());
}

#[test]
fn non_finite_gaussians_are_culled() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let mut r = StdRng::seed_from_u64(8);
    let mut s = random_scene(&mut r, 60, 1);
    let cam = camera(32, 24);
    let render = |s: &Scene| {
        let n = s.opacities.len();
        let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        let up = |shape: &[usize], v: &[f32]| Tensor::from_f32(&ctx, shape, v).unwrap();
        let (tm, ts) = (up(&[n, 3], &flat(&s.means)), up(&[n, 3], &flat(&s.scales)));
        let tq = up(
            &[n, 4],
            &s.rotations.iter().flatten().copied().collect::<Vec<_>>(),
        );
        let (to, tsh) = (up(&[n], &s.opacities), up(&[n, 4, 3], &s.sh));
        let shape = Shape::ScaleRotation {
            scales: &ts,
            rotations: &tq,
            order: QuatOrder::Wxyz,
        };
        let splats = Splats {
            means: &tm,
            shape,
            opacities: &to,
            sh: &tsh,
            sh_degree: 1,
        };
        Rasterizer::new()
            .render(&ctx, &splats, &cam, [0.0; 3])
            .unwrap()
            .rgba
    };
    let clean = render(&s);
    // A NaN position and an infinite opacity must not change the picture or poison other pixels.
    s.means.push([f32::NAN, 0.0, 2.0]);
    s.scales.push([0.1; 3]);
    s.rotations.push([1.0, 0.0, 0.0, 0.0]);
    s.opacities.push(0.5);
    s.sh.extend([0.1; 12]);
    s.means.push([0.0, 0.0, 2.0]);
    s.scales.push([0.1; 3]);
    s.rotations.push([1.0, 0.0, 0.0, 0.0]);
    s.opacities.push(f32::INFINITY);
    s.sh.extend([0.1; 12]);
    let dirty = render(&s);
    assert!(dirty.iter().all(|v| v.is_finite()));
    assert_eq!(clean, dirty);
}

//! The rasterizer against gsplat's renders: every `*.safetensors` case under
//! `$STYLOS_REFERENCE/gsplat/`, within 1e-5 + 1% per value (the folder's README).
mod common;

use safetensors::SafeTensors;
use stylos::gpu::{GpuContext, GpuOptions, Tensor};
use stylos::splat::raster::{QuatOrder, RasterCamera, RasterKernel, Rasterizer, Shape, Splats};

fn f32s(st: &SafeTensors, name: &str) -> Option<(Vec<usize>, Vec<f32>)> {
    let t = st.tensor(name).ok()?;
    let v = t
        .data()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Some((t.shape().to_vec(), v))
}

#[test]
fn gsplat_cases_match() {
    let Some(dir) = common::reference_dir("gsplat") else {
        return;
    };
    let cases = common::files_with_ext(&dir, "safetensors");
    assert!(!cases.is_empty(), "no cases in {}", dir.display());
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    for case in cases {
        let bytes = std::fs::read(&case).unwrap();
        let st = SafeTensors::deserialize(&bytes).unwrap();
        let name = case.display().to_string();
        let (_, means) = f32s(&st, "means").unwrap();
        let (_, log_scales) = f32s(&st, "scales").unwrap();
        let (_, quats) = f32s(&st, "quats").unwrap();
        let (cshape, coeffs) = f32s(&st, "coeffs").unwrap();
        let (_, logits) = f32s(&st, "opacities").unwrap();
        let (ishape, expected) = f32s(&st, "out_img").unwrap();
        let n = logits.len();
        let (h, w) = (ishape[0] as u32, ishape[1] as u32);
        let degree = ((cshape[1] as f64).sqrt() as u32) - 1;
        // Defaults of the README, overridden by the case's own camera tensors when present.
        let (fx, fy, cx, cy) = match f32s(&st, "K") {
            Some((_, k)) => (k[0], k[4], k[2], k[5]),
            None => (
                0.5 * w as f32,
                0.5 * w as f32,
                w as f32 / 2.0,
                h as f32 / 2.0,
            ),
        };
        let view = match f32s(&st, "viewmat") {
            Some((_, v)) => [
                [v[0], v[1], v[2], v[3]],
                [v[4], v[5], v[6], v[7]],
                [v[8], v[9], v[10], v[11]],
            ],
            None => [
                [1.0, 0.0, 0.0, -0.123],
                [0.0, 1.0, 0.0, -0.456],
                [0.0, 0.0, 1.0, 8.0],
            ],
        };
        let (near, far) = f32s(&st, "near_far")
            .map(|(_, v)| (v[0], v[1]))
            .unwrap_or((0.01, 1e12));
        let bg = f32s(&st, "background")
            .map(|(_, v)| [v[0], v[1], v[2]])
            .unwrap_or([0.0; 3]);
        let camera = RasterCamera {
            world_to_camera: view,
            fx,
            fy,
            cx,
            cy,
            width: w,
            height: h,
            near,
            far,
        };
        let scales: Vec<f32> = log_scales.iter().map(|v| v.exp()).collect();
        let opac: Vec<f32> = logits.iter().map(|v| 1.0 / (1.0 + (-v).exp())).collect();
        let up = |shape: &[usize], v: &[f32]| Tensor::from_f32(&ctx, shape, v).unwrap();
        let (tm, ts, tq, to, tsh) = (
            up(&[n, 3], &means),
            up(&[n, 3], &scales),
            up(&[n, 4], &quats),
            up(&[n], &opac),
            up(&[n, cshape[1], 3], &coeffs),
        );
        let splats = Splats {
            means: &tm,
            shape: Shape::ScaleRotation {
                scales: &ts,
                rotations: &tq,
                order: QuatOrder::Wxyz,
            },
            opacities: &to,
            sh: &tsh,
            sh_degree: degree,
        };
        let render = |kernel| {
            Rasterizer::with_kernel(kernel)
                .render(&ctx, &splats, &camera, bg)
                .unwrap()
        };
        let image = render(RasterKernel::Shared);
        for kernel in [RasterKernel::Direct, RasterKernel::Subgroup] {
            assert_eq!(
                image.rgba,
                render(kernel).rgba,
                "{name}: shared and {kernel:?} kernels differ"
            );
        }
        let m3: Vec<[f32; 3]> = means.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let s3: Vec<[f32; 3]> = scales.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let q4: Vec<[f32; 4]> = quats.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        let g = stylos::splat::raster::cpu::Gaussians {
            means: &m3,
            scales: &s3,
            rotations: &q4,
            order: QuatOrder::Wxyz,
            covariances: None,
            opacities: &opac,
            sh: &coeffs,
            sh_degree: degree,
        };
        let (cpu_rgba, _) = stylos::splat::raster::cpu::render(&g, &camera, bg);
        for (i, (&c, &e)) in cpu_rgba.iter().zip(&expected).enumerate() {
            assert!(
                (c - e).abs() <= 1e-5 + 0.01 * e.abs(),
                "{name}: the CPU reference gives {c} at value {i}, gsplat {e}"
            );
        }
        let mut worst = 0.0f32;
        for (i, (&g, &e)) in image.rgba.iter().zip(&expected).enumerate() {
            let excess = (g - e).abs() - (1e-5 + 0.01 * e.abs());
            assert!(
                excess <= 0.0,
                "{name}: value {i} (pixel {}, channel {}) is {g}, gsplat gives {e}",
                i / 4,
                i % 4
            );
            worst = worst.max((g - e).abs());
        }
        if let Some((_, depth)) = f32s(&st, "out_depth") {
            for (i, (&g, &e)) in image.depth.iter().zip(&depth).enumerate() {
                assert!(
                    (g - e).abs() <= 1e-5 + 0.01 * e.abs(),
                    "{name}: depth {i} is {g}, gsplat gives {e}"
                );
            }
        }
        println!("{name}: {n} Gaussians, {w}x{h}, max abs difference {worst:e}");
    }
}

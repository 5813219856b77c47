//! The scene on the GPU (lavapipe in CI): upload and download round trips, empty scenes, shapes.
use stylos_gpu::{GpuContext, GpuOptions, Tensor};
use stylos_splat::scene::{GaussianScene, GpuGaussians, SceneError, sh_coeffs};

fn ctx() -> GpuContext {
    GpuContext::new(&GpuOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn scene(n: usize, sh_degree: u32) -> GaussianScene {
    let f = |i: usize, j: usize| (i * 7 + j) as f32 * 0.25 - 3.0;
    GaussianScene::new(
        (0..n).map(|i| [f(i, 0), f(i, 1), f(i, 2)]).collect(),
        (0..n).map(|i| [0.1 + i as f32, 0.2, 0.3]).collect(),
        (0..n).map(|_| [0.5, 0.5, 0.5, 0.5]).collect(),
        (0..n).map(|i| i as f32 / n as f32).collect(),
        sh_degree,
        (0..n * sh_coeffs(sh_degree))
            .map(|i| [f(i, 3), f(i, 4), f(i, 5)])
            .collect(),
    )
    .unwrap()
}

#[test]
fn upload_download_round_trips() {
    let ctx = ctx();
    for (n, degree) in [(0, 0), (0, 3), (1, 0), (17, 1), (33, 3)] {
        let s = scene(n, degree);
        let g = GpuGaussians::upload(&ctx, &s).unwrap();
        assert_eq!((g.len(), g.sh_degree()), (n, degree));
        assert_eq!(g.means().shape(), &[n, 3]);
        assert_eq!(g.rotations().shape(), &[n, 4]);
        assert_eq!(g.opacities().shape(), &[n]);
        assert_eq!(g.sh().shape(), &[n, sh_coeffs(degree), 3]);
        assert_eq!(g.download(&ctx).unwrap(), s, "n {n}, degree {degree}");
    }
}

#[test]
fn invalid_scenes_and_tensors_are_refused() {
    let ctx = ctx();
    let mut s = scene(3, 1);
    s.opacities[2] = f32::NAN;
    assert!(matches!(
        GpuGaussians::upload(&ctx, &s),
        Err(SceneError::NonFinite {
            field: "opacities",
            index: 2,
            ..
        })
    ));
    let g = GpuGaussians::upload(&ctx, &scene(4, 2)).unwrap();
    let t = |shape: &[usize]| Tensor::zeros(&ctx, shape, stylos_gpu::DType::F32).unwrap();
    let ok = GpuGaussians::from_tensors(
        t(&[4, 3]),
        t(&[4, 3]),
        t(&[4, 4]),
        t(&[4]),
        t(&[4, 9, 3]),
        2,
    );
    assert!(ok.is_ok_and(|g| g.len() == 4));
    let bad = GpuGaussians::from_tensors(
        g.means().clone(),
        g.scales().clone(),
        g.rotations().clone(),
        g.opacities().clone(),
        g.sh().clone(),
        1,
    );
    assert!(
        matches!(bad, Err(SceneError::TensorShape { field: "sh", .. })),
        "{bad:?}"
    );
}

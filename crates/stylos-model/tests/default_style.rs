//! The default style networks through their public API: the three normalisation modes, padding of
//! sizes that are not a multiple of 4, and bad inputs.
use rand::{Rng, SeedableRng, rngs::StdRng};
use stylos_gpu::{GpuContext, GpuOptions};
use stylos_model::default_style::{
    MultiStyle26, NormMode, StyleEmbedding, StyleError, StyleMix, StylePredictor, StyleTransformer,
    VoxelWeights,
};
use stylos_nn::weights::WeightFile;

fn ctx() -> GpuContext {
    GpuContext::new(&GpuOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Smooth random RGB views `[n, 3, h, w]` in [0, 1].
fn views(r: &mut StdRng, n: usize, h: usize, w: usize) -> Vec<f32> {
    let mut v = Vec::new();
    for _ in 0..n * 3 {
        let (a, b, c) = (
            r.random_range(0.0..6.0),
            r.random_range(0.0..6.0),
            r.random::<f32>(),
        );
        for y in 0..h {
            for x in 0..w {
                let t = (a * x as f32 / w as f32 + b * y as f32 / h as f32 + c).sin();
                v.push(0.5 + 0.4 * t);
            }
        }
    }
    v
}

fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

fn embedding(r: &mut StdRng) -> StyleEmbedding {
    StyleEmbedding::new((0..100).map(|_| r.random_range(-1.0..1.0)).collect()).unwrap()
}

#[test]
fn normalisation_modes() {
    let ctx = ctx();
    let t = StyleTransformer::embedded(&ctx).unwrap();
    let mut r = StdRng::seed_from_u64(5);
    let style = embedding(&mut r);
    let (h, w) = (32, 40);
    let one = views(&mut r, 1, h, w);
    let run = |v: &[f32], n, mode: &NormMode| {
        t.stylize_planar(&ctx, v, n, (h, w), &[&style], mode)
            .unwrap()
    };
    // One view: scene statistics are the image's own.
    let (a, b) = (
        run(&one, 1, &NormMode::Image),
        run(&one, 1, &NormMode::Scene),
    );
    assert!(
        max_diff(&a, &b) <= 1e-6,
        "scene ≠ image for one view: {}",
        max_diff(&a, &b)
    );

    // Two different views: per-image and pooled statistics differ.
    let two = views(&mut r, 2, h, w);
    let image = run(&two, 2, &NormMode::Image);
    let scene = run(&two, 2, &NormMode::Scene);
    assert!(
        max_diff(&image, &scene) > 1e-2,
        "image and scene modes agree"
    );
    // Voxel weights with every pixel in its own voxel are the scene's statistics.
    let distinct: Vec<u32> = (0..(2 * h * w) as u32).collect();
    let vw = VoxelWeights::from_ids(&ctx, &distinct, 2, h, w).unwrap();
    let voxel_flat = run(&two, 2, &NormMode::Voxel(&vw));
    assert!(
        max_diff(&voxel_flat, &scene) <= 1e-5,
        "uniform voxel weights ≠ scene"
    );
    // Voxels shared by many pixels of view 0 (a surface seen at a grazing angle) weigh it down.
    let ids: Vec<u32> = (0..2 * h * w)
        .map(|i| if i < h * w { (i / 64) as u32 } else { i as u32 })
        .collect();
    let vw = VoxelWeights::from_ids(&ctx, &ids, 2, h, w).unwrap();
    let voxel = run(&two, 2, &NormMode::Voxel(&vw));
    assert!(
        max_diff(&voxel, &scene) > 1e-3,
        "voxel and scene modes agree"
    );
    assert!(
        max_diff(&voxel, &image) > 1e-3,
        "voxel and image modes agree"
    );
    // Weights for another size are refused.
    let e = t
        .stylize_planar(
            &ctx,
            &views(&mut r, 2, 16, 16),
            2,
            (16, 16),
            &[&style],
            &NormMode::Voxel(&vw),
        )
        .unwrap_err();
    assert!(e.to_string().contains("voxel weights"), "{e}");
    // The 26-style network takes the same modes.
    let ms = MultiStyle26::embedded(&ctx).unwrap();
    let mix = StyleMix::single(3).unwrap();
    let m = |mode: &NormMode| {
        ms.stylize_planar(&ctx, &two, 2, (h, w), &[&mix], mode)
            .unwrap()
    };
    assert!(max_diff(&m(&NormMode::Image), &m(&NormMode::Scene)) > 1e-2);
}

#[test]
fn chunked_batches_equal_one_batch() {
    // Views that do not fit one binding run in chunks; every mode (pooled statistics merged over
    // the chunks) and per-view styles give what one batch of all views gives.
    let ctx = ctx();
    let t = StyleTransformer::embedded(&ctx).unwrap();
    let ms = MultiStyle26::embedded(&ctx).unwrap();
    let mut r = StdRng::seed_from_u64(9);
    let (n, h, w) = (5, 24, 20);
    let v = views(&mut r, n, h, w);
    let ids: Vec<u32> = (0..n * h * w).map(|i| (i % 97) as u32).collect();
    let vw = VoxelWeights::from_ids(&ctx, &ids, n, h, w).unwrap();
    let styles: Vec<StyleEmbedding> = (0..n).map(|_| embedding(&mut r)).collect();
    let one: Vec<&StyleEmbedding> = vec![&styles[0]];
    let each: Vec<&StyleEmbedding> = styles.iter().collect();
    let mix = StyleMix::single(11).unwrap();
    for mode in [NormMode::Image, NormMode::Scene, NormMode::Voxel(&vw)] {
        for s in [&one, &each] {
            let run = |k| {
                t.stylize_planar_in_chunks(&ctx, &v, n, (h, w), s, &mode, k)
                    .unwrap()
            };
            let (whole, chunked) = (run(n), run(2));
            let d = max_diff(&whole, &chunked);
            assert!(d <= 2e-5, "transformer {mode:?}, {} styles: {d}", s.len());
        }
        let run = |k| {
            ms.stylize_planar_in_chunks(&ctx, &v, n, (h, w), &[&mix], &mode, k)
                .unwrap()
        };
        let d = max_diff(&run(n), &run(3));
        assert!(d <= 2e-5, "26-style {mode:?}: {d}");
    }
}

#[test]
fn any_size_is_padded_and_cropped() {
    let ctx = ctx();
    let t = StyleTransformer::embedded(&ctx).unwrap();
    let mut r = StdRng::seed_from_u64(6);
    let style = embedding(&mut r);
    let (h, w) = (37, 42);
    let v = views(&mut r, 1, h, w);
    let out = t
        .stylize_planar(&ctx, &v, 1, (h, w), &[&style], &NormMode::Image)
        .unwrap();
    assert_eq!(out.len(), 3 * h * w);
    assert!(out.iter().all(|x| (0.0..=1.0).contains(x)));
    // Two views with a style each.
    let other = embedding(&mut r);
    let two = views(&mut r, 2, h, w);
    let per_view = t
        .stylize_planar(&ctx, &two, 2, (h, w), &[&style, &other], &NormMode::Image)
        .unwrap();
    let first = t
        .stylize_planar(
            &ctx,
            &two[..3 * h * w],
            1,
            (h, w),
            &[&style],
            &NormMode::Image,
        )
        .unwrap();
    assert!(max_diff(&per_view[..3 * h * w], &first) <= 1e-6);
    // Three styles for two views is an error, as is a wrong number of values.
    assert!(matches!(
        t.stylize_planar(
            &ctx,
            &two,
            2,
            (h, w),
            &[&style, &other, &style],
            &NormMode::Image
        ),
        Err(StyleError::Input(_))
    ));
    assert!(
        t.stylize_planar(&ctx, &two[1..], 2, (h, w), &[&style], &NormMode::Image)
            .is_err()
    );
}

#[test]
fn style_vectors_are_finite_and_depend_on_the_image() {
    let ctx = ctx();
    let p = StylePredictor::embedded(&ctx).unwrap();
    let mut r = StdRng::seed_from_u64(7);
    let a = p.embed_planar(&ctx, &views(&mut r, 1, 256, 256)).unwrap();
    let b = p.embed_planar(&ctx, &views(&mut r, 1, 256, 256)).unwrap();
    assert!(max_diff(a.values(), b.values()) > 1e-3);
    assert!(p.embed_planar(&ctx, &views(&mut r, 1, 128, 128)).is_err());
}

#[test]
fn weights_with_a_wrong_shape_are_a_clear_error() {
    let ctx = ctx();
    // A file whose stem weight has the wrong shape.
    let mut header = String::from(
        r#"{"predict.stem.w":{"dtype":"F32","shape":[3,3,3,16],"data_offsets":[0,1728]}}"#,
    );
    while header.len() % 8 != 0 {
        header.push(' ');
    }
    let mut bytes = (header.len() as u64).to_le_bytes().to_vec();
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend(std::iter::repeat_n(0u8, 1728));
    let file = WeightFile::from_bytes("broken.safetensors", bytes).unwrap();
    let e = StylePredictor::load(&ctx, &file).err().unwrap().to_string();
    assert!(
        e.contains("broken.safetensors")
            && e.contains("predict.stem.w")
            && e.contains("[3, 3, 3, 32]"),
        "{e}"
    );
    // A file that lacks a network's tensors.
    let e = StyleTransformer::load(&ctx, &file)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no tensor named `transform.contract1.w`"), "{e}");
}

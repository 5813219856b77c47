//! The embedded default style networks against onnxruntime's fp32 goldens in
//! `$STYLOS_REFERENCE/default-style/goldens.safetensors`, at the tolerances of its README: every
//! style vector, transformed image (blend and strength cases included), 26-style output and stored
//! intermediate found there, plus the end-to-end chain from a style image.
mod common;

use stylos::gpu::{Batch, GpuContext, GpuOptions, Tensor};
use stylos::model::default_style::{
    MultiStyle26, NormMode, RgbImage, StyleEmbedding, StylePredictor, StyleTransformer,
};
use stylos::nn::weights::WeightFile;

struct Goldens(WeightFile);

impl Goldens {
    fn get(&self, name: &str) -> (Vec<usize>, Vec<f32>) {
        self.0.f32(name, None).unwrap_or_else(|e| panic!("{e}"))
    }

    /// An NHWC `[1, H, W, C]` tensor as NCHW values and its (H, W, C).
    fn nchw(&self, name: &str) -> (Vec<f32>, [usize; 3]) {
        let (s, v) = self.get(name);
        let (h, w, c) = match s.as_slice() {
            &[1, h, w, c] => (h, w, c),
            other => panic!("{name}: expected [1, H, W, C], got {other:?}"),
        };
        (to_nchw(&v, h, w, c), [h, w, c])
    }

    fn names(&self, prefix: &str, suffix: &str) -> Vec<String> {
        let mut v: Vec<String> = self
            .0
            .names()
            .into_iter()
            .filter(|n| n.starts_with(prefix) && n.ends_with(suffix))
            .collect();
        v.sort();
        v
    }
}

fn to_nchw(v: &[f32], h: usize, w: usize, c: usize) -> Vec<f32> {
    (0..c)
        .flat_map(|ci| (0..h * w).map(move |p| (p, ci)))
        .map(|(p, ci)| v[p * c + ci])
        .collect()
}

/// Max and mean absolute difference.
fn diff(got: &[f32], want: &[f32], what: &str) -> (f32, f32) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let d: Vec<f32> = got.iter().zip(want).map(|(a, b)| (a - b).abs()).collect();
    let max = d.iter().cloned().fold(0.0, f32::max);
    assert!(
        !max.is_nan() && d.iter().all(|x| !x.is_nan()),
        "{what}: NaN"
    );
    (max, d.iter().sum::<f32>() / d.len() as f32)
}

fn check_image(got: &[f32], want: &[f32], max_tol: f32, mean_tol: f32, what: &str) {
    let (max, mean) = diff(got, want, what);
    println!("{what}: max {max:.2e}, mean {mean:.2e}");
    assert!(
        max <= max_tol && mean <= mean_tol,
        "{what}: max {max:.2e} (≤ {max_tol:.0e}), mean {mean:.2e} (≤ {mean_tol:.0e})"
    );
}

/// `|a − ref| ≤ 1e-4 + 1e-4·|ref|` element-wise.
fn check_elementwise(got: &[f32], want: &[f32], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let worst = got
        .iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs() / (1e-4 + 1e-4 * b.abs()))
        .fold(
            0.0f32,
            |m, r| if r.is_nan() { f32::INFINITY } else { m.max(r) },
        );
    println!("{what}: worst error {worst:.2} of the tolerance");
    assert!(
        worst <= 1.0,
        "{what}: error {worst:.2}× the tolerance 1e-4 + 1e-4·|ref|"
    );
}

fn read(ctx: &GpuContext, t: &Tensor) -> Vec<f32> {
    t.to_f32_vec(ctx).unwrap()
}

/// The predictor input (NCHW) for a golden `in.*` tensor.
fn vector_case(
    ctx: &GpuContext,
    g: &Goldens,
    p: &StylePredictor,
    input: &str,
) -> (Vec<f32>, Vec<(String, Tensor)>) {
    let (x, [h, w, _]) = g.nchw(input);
    let xt = Tensor::from_f32(ctx, &[1, 3, h, w], &x).unwrap();
    let mut b = Batch::new(ctx);
    let mut trace = Vec::new();
    let v = p.record(&mut b, &xt, Some(&mut trace)).unwrap();
    b.submit().unwrap();
    (read(ctx, &v), trace)
}

fn stylize(
    ctx: &GpuContext,
    t: &StyleTransformer,
    content: &[f32],
    hw: [usize; 2],
    v: &[f32],
) -> (Vec<f32>, Vec<(String, Tensor)>) {
    let xt = Tensor::from_f32(ctx, &[1, 3, hw[0], hw[1]], content).unwrap();
    let vt = Tensor::from_f32(ctx, &[1, 100], v).unwrap();
    let mut b = Batch::new(ctx);
    let params = t.record_params(&mut b, &vt).unwrap();
    let mut trace = Vec::new();
    let y = t
        .record(&mut b, &xt, &params, &NormMode::Image, Some(&mut trace))
        .unwrap();
    b.submit().unwrap();
    (read(ctx, &y), trace)
}

#[test]
fn default_style_goldens_match() {
    let Some(dir) = common::reference_dir("default-style") else {
        return;
    };
    let g = Goldens(WeightFile::open(dir.join("goldens.safetensors")).unwrap());
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let predictor = StylePredictor::embedded(&ctx).unwrap();
    let transformer = StyleTransformer::embedded(&ctx).unwrap();
    let ms26 = MultiStyle26::embedded(&ctx).unwrap();

    // Style vectors of every predictor input with a stored vector.
    let mut vectors = 0;
    for name in g.names("vec.", "") {
        let input = match name.as_str() {
            "vec.content1_own" => "in.content1_own256".to_string(),
            n => format!("in.{}", &n[4..]),
        };
        if g.0.info(&input).is_none() {
            continue;
        }
        let (got, trace) = vector_case(&ctx, &g, &predictor, &input);
        let (max, _) = diff(&got, &g.get(&name).1, &name);
        println!("{name}: max {max:.2e}");
        assert!(max <= 2e-5, "{name}: max abs {max:.2e} > 2e-5");
        vectors += 1;
        // Stored intermediates of this input.
        let style = &input[3..];
        for (key, t) in &trace {
            let gname = format!("inter.predict.{style}.{key}");
            if g.0.info(&gname).is_some() {
                let want = g.get(&gname);
                let want = if want.0.len() == 4 {
                    to_nchw(&want.1, want.0[1], want.0[2], want.0[3])
                } else {
                    want.1
                };
                check_elementwise(&read(&ctx, t), &want, &gname);
            }
        }
    }
    assert!(vectors >= 4, "only {vectors} style vectors checked");

    // Blend and strength vectors from the stored ones, in f32 as the package computes them.
    let emb = |n: &str| StyleEmbedding::new(g.get(n).1).unwrap();
    let blend = emb("vec.style0").blend(&emb("vec.style1"), 0.7).unwrap();
    check_image(
        blend.values(),
        &g.get("vec.blend_s0s1").1,
        1e-6,
        1e-7,
        "vec.blend_s0s1",
    );
    let strength = emb("vec.style2")
        .with_strength(&emb("vec.content1_own"), 0.5)
        .unwrap();
    check_image(
        strength.values(),
        &g.get("vec.strength_c1_s2").1,
        1e-6,
        1e-7,
        "vec.strength_c1_s2",
    );

    // γ and β of every normalised layer for style 0.
    let mut b = Batch::new(&ctx);
    let v0 = Tensor::from_f32(&ctx, &[1, 100], emb("vec.style0").values()).unwrap();
    let params = transformer.record_params(&mut b, &v0).unwrap();
    b.submit().unwrap();
    let layers = [
        "res1_conv1",
        "res1_conv2",
        "res2_conv1",
        "res2_conv2",
        "res3_conv1",
        "res3_conv2",
        "res4_conv1",
        "res4_conv2",
        "res5_conv1",
        "res5_conv2",
        "expand1",
        "expand2",
        "expand3",
    ];
    for (l, (gamma, beta)) in layers.iter().zip(&params.layers) {
        for (which, t) in [("gamma", gamma), ("beta", beta)] {
            let name = format!("inter.style_params.style0.{which}.{l}");
            check_elementwise(&read(&ctx, t), &g.get(&name).1, &name);
        }
    }

    // Every transformer case, with the stored vector it names.
    let mut images = 0;
    for name in g.names("out.transform.", ".raw") {
        let case = &name["out.transform.".len()..name.len() - ".raw".len()];
        let (content, style) = case.split_once('_').unwrap();
        let vec_name = match style {
            s if s.starts_with("strength_") => format!("vec.strength_{content}_{}", &s[9..]),
            s if s.starts_with("blend_") => format!("vec.{s}"),
            s => format!("vec.style{}", &s[1..]),
        };
        let (x, [h, w, _]) = g.nchw(&format!("in.content{}", &content[1..]));
        let (got, trace) = stylize(&ctx, &transformer, &x, [h, w], &g.get(&vec_name).1);
        let (want, _) = g.nchw(&name);
        check_image(&got, &want, 1e-4, 1e-5, &name);
        let clamped: Vec<f32> = got.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let clamped_name = name.replace(".raw", ".clamped");
        check_image(
            &clamped,
            &g.nchw(&clamped_name).0,
            1e-4,
            1e-5,
            &clamped_name,
        );
        for (key, t) in &trace {
            let gname = format!("inter.transform.{case}.{key}");
            if g.0.info(&gname).is_some() {
                check_elementwise(&read(&ctx, t), &g.nchw(&gname).0, &gname);
            }
        }
        images += 1;
    }
    assert!(images >= 9, "only {images} transformer cases checked");

    // Every 26-style case.
    let mut mixes = 0;
    for name in g.names("out.ms26.", ".raw") {
        let case = &name["out.ms26.".len()..name.len() - ".raw".len()];
        let (content, weights) = case.split_once('_').unwrap();
        let (x, [h, w, _]) = g.nchw(&format!("in.content{}", &content[1..]));
        let mix = g.get(&format!("in.ms26_weights.{weights}")).1;
        let xt = Tensor::from_f32(&ctx, &[1, 3, h, w], &x).unwrap();
        let wt = Tensor::from_f32(&ctx, &[1, 26], &mix).unwrap();
        let mut b = Batch::new(&ctx);
        let params = ms26.record_params(&mut b, &wt).unwrap();
        let y = ms26.record(&mut b, &xt, &params, &NormMode::Image).unwrap();
        b.submit().unwrap();
        check_image(&read(&ctx, &y), &g.nchw(&name).0, 1e-4, 1e-5, &name);
        mixes += 1;
    }
    assert!(mixes >= 3, "only {mixes} 26-style cases checked");

    // End to end: the engine's own vector of style 0, then its own image of content 2.
    let (own, _) = vector_case(&ctx, &g, &predictor, "in.style0");
    let (x, [h, w, _]) = g.nchw("in.content2");
    let (got, _) = stylize(&ctx, &transformer, &x, [h, w], &own);
    check_image(
        &got,
        &g.nchw("out.transform.c2_s0.raw").0,
        2e-4,
        2e-5,
        "chain c2_s0",
    );

    // The package's 8-bit rendering of one output, within one step.
    let png = dir.join("outputs").join("transform_c0_s0.png");
    if png.exists() {
        let want = RgbImage::open(&png).unwrap();
        let (x, [h, w, _]) = g.nchw("in.content0");
        let (got, _) = stylize(&ctx, &transformer, &x, [h, w], &g.get("vec.style0").1);
        let got = RgbImage::from_planar(&got, w, h).unwrap();
        let worst = got
            .rgb
            .iter()
            .zip(&want.rgb)
            .map(|(a, b)| a.abs_diff(*b))
            .max();
        assert!(worst <= Some(1), "8-bit output differs by {worst:?}");
    }
}

//! The style transformer (width multiplier 0.25): three contracting convs with folded batch norm,
//! five residual blocks and three expanding convs, every one of the last 13 followed by conditional
//! instance norm whose γ and β are affine maps of the 100-d style embedding. All padding is reflect
//! padding; the two upsamplings are nearest ×2 before the pad.
use std::ops::Range;

use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, InputTransform, PadMode, conv2d_map};
use stylos_nn::feature_map::FeatureMap;
use stylos_nn::linear::{LinearOptions, linear};
use stylos_nn::weights::WeightFile;

use super::cin::{NormMode, Normed};
use super::weights::{EMBEDDED_TRANSFORMER, Layers, embedded};
use super::{EMBEDDING_DIM, Result, StyleEmbedding, StyleError};

/// The 13 normalised layers and their channel counts, in network order.
const NORMED: [(&str, usize); 13] = [
    ("res1.conv1", 32),
    ("res1.conv2", 32),
    ("res2.conv1", 32),
    ("res2.conv2", 32),
    ("res3.conv1", 32),
    ("res3.conv2", 32),
    ("res4.conv1", 32),
    ("res4.conv2", 32),
    ("res5.conv1", 32),
    ("res5.conv2", 32),
    ("expand1", 16),
    ("expand2", 8),
    ("expand3", 3),
];

/// γ and β of each normalised layer for S styles (`[S, C]`; S = 1 is shared by all views).
#[derive(Clone)]
pub struct StyleParams {
    pub styles: usize,
    /// (γ, β) per layer, in network order.
    pub layers: Vec<(Tensor, Tensor)>,
}

impl StyleParams {
    /// The pair for `layer`, shaped for a batch of `n` views.
    pub(crate) fn for_batch(&self, layer: usize, n: usize) -> Result<(Tensor, Tensor)> {
        let (g, b) = &self.layers[layer];
        let c = g.shape()[1];
        match self.styles {
            1 => Ok((g.reshape(&[c])?, b.reshape(&[c])?)),
            s if s == n => Ok((g.clone(), b.clone())),
            s => Err(StyleError::Input(format!(
                "{s} styles for {n} views (give one style, or one per view)"
            ))),
        }
    }
}

/// The 26 style heads as one affine map of the embedding: rows `[γ of layer 0, β of layer 0, γ of
/// layer 1, ...]` (694 in all), so one GEMM makes every layer's parameters; each layer's γ and β are
/// then copied out of its output. One dispatch instead of 26: on lavapipe a short dispatch costs
/// tens of microseconds beyond its work.
struct Heads {
    /// `[694, 100]`.
    weight: Tensor,
    /// `[694]`.
    bias: Tensor,
}

/// Content `[N, 3, H, W]` (H, W multiples of 4, at least 8) + style → stylized `[N, 3, H, W]`.
pub struct StyleTransformer {
    contract: Vec<(Tensor, Tensor)>,
    res: Vec<(Tensor, Tensor)>,
    expand: Vec<Tensor>,
    heads: Heads,
}

impl StyleTransformer {
    /// The transformer with the weights embedded in the binary.
    pub fn embedded(ctx: &GpuContext) -> Result<Self> {
        Self::load(
            ctx,
            &embedded("style_transform.safetensors", EMBEDDED_TRANSFORMER)?,
        )
    }

    /// From a converted weights file (`transform.*` tensors, see `assets/models/README.md`).
    pub fn load(ctx: &GpuContext, file: &WeightFile) -> Result<Self> {
        let l = Layers { file, ctx };
        let mut contract = Vec::new();
        for (i, (k, cin, cout)) in [(9, 3, 8), (3, 8, 16), (3, 16, 32)].into_iter().enumerate() {
            let name = format!("transform.contract{}", i + 1);
            contract.push((l.conv(&name, [k, k, cin, cout])?, l.bias(&name, cout)?));
        }
        let mut res = Vec::new();
        for r in 1..=5 {
            res.push((
                l.conv(&format!("transform.res{r}.conv1"), [3, 3, 32, 32])?,
                l.conv(&format!("transform.res{r}.conv2"), [3, 3, 32, 32])?,
            ));
        }
        let expand = vec![
            l.conv("transform.expand1", [3, 3, 32, 16])?,
            l.conv("transform.expand2", [3, 3, 16, 8])?,
            l.conv("transform.expand3", [9, 9, 8, 3])?,
        ];
        let (mut weight, mut bias) = (Vec::new(), Vec::new());
        for (layer, c) in NORMED {
            for which in ["gamma", "beta"] {
                let name = format!("transform.style.{layer}.{which}");
                weight.extend(l.oihw(&name, [1, 1, EMBEDDING_DIM, c])?);
                bias.extend(l.bias_values(&name, c)?);
            }
        }
        let rows = bias.len();
        let heads = Heads {
            weight: Tensor::from_f32(ctx, &[rows, EMBEDDING_DIM], &weight)?,
            bias: Tensor::from_f32(ctx, &[rows], &bias)?,
        };
        Ok(Self {
            contract,
            res,
            expand,
            heads,
        })
    }

    /// Records γ and β of every normalised layer for embeddings `v` `[S, 100]`.
    pub fn record_params(&self, b: &mut Batch, v: &Tensor) -> Result<StyleParams> {
        let &[styles, EMBEDDING_DIM] = v.shape() else {
            return Err(StyleError::Input(format!(
                "style embeddings must be [S, {EMBEDDING_DIM}], got {:?}",
                v.shape()
            )));
        };
        let all = linear(
            b,
            v,
            &self.heads.weight,
            LinearOptions {
                bias: Some(&self.heads.bias),
                ..Default::default()
            },
        )?;
        let rows = all.shape()[1];
        // Each style's row of `all` holds every layer's γ then β; copy each out as [S, C].
        let mut layers = Vec::new();
        let mut col = 0;
        for (_, c) in NORMED {
            let mut pair = Vec::new();
            for _ in 0..2 {
                let t = Tensor::zeros(b.ctx(), &[styles, c], stylos_gpu::DType::F32)?;
                for s in 0..styles {
                    let at = |row: usize, col: usize| ((row * rows + col) * 4) as u64;
                    b.copy_range(&all, at(s, col), &t, (s * c * 4) as u64, (c * 4) as u64)?;
                }
                col += c;
                pair.push(t);
            }
            let beta = pair.pop().expect("two tensors");
            let gamma = pair.pop().expect("two tensors");
            layers.push((gamma, beta));
        }
        Ok(StyleParams { styles, layers })
    }

    /// γ and β for one or more embeddings (one per view, or one for all).
    pub fn params(
        &self,
        ctx: &GpuContext,
        b: &mut Batch,
        styles: &[&StyleEmbedding],
    ) -> Result<StyleParams> {
        let v: Vec<f32> = styles
            .iter()
            .flat_map(|s| s.values().iter().copied())
            .collect();
        let t = Tensor::from_f32(ctx, &[styles.len(), EMBEDDING_DIM], &v)?;
        self.record_params(b, &t)
    }

    /// Stylizes `n` planar views `[N, 3, h, w]` in `[0, 1]` of any size (padded to a multiple of 4 and
    /// cropped back) with one style for all views or one per view; returns the same layout
    /// (blocking readback, native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn stylize_planar(
        &self,
        ctx: &GpuContext,
        views: &[f32],
        n: usize,
        hw: (usize, usize),
        styles: &[&StyleEmbedding],
        mode: &NormMode<'_>,
    ) -> Result<Vec<f32>> {
        self.stylize_planar_in_chunks(ctx, views, n, hw, styles, mode, usize::MAX)
    }

    /// [`stylize_planar`](Self::stylize_planar) with at most `max_views` views per chunk (fewer
    /// where the adapter's binding limit needs it); pooled statistics are merged over the chunks.
    #[cfg(not(target_arch = "wasm32"))]
    #[allow(clippy::too_many_arguments)]
    pub fn stylize_planar_in_chunks(
        &self,
        ctx: &GpuContext,
        views: &[f32],
        n: usize,
        hw: (usize, usize),
        styles: &[&StyleEmbedding],
        mode: &NormMode<'_>,
        max_views: usize,
    ) -> Result<Vec<f32>> {
        pollster::block_on(
            self.stylize_planar_in_chunks_async(ctx, views, n, hw, styles, mode, max_views),
        )
    }

    /// [`stylize_planar_in_chunks`](Self::stylize_planar_in_chunks), awaiting the readback (works
    /// in the browser).
    #[allow(clippy::too_many_arguments)]
    pub async fn stylize_planar_in_chunks_async(
        &self,
        ctx: &GpuContext,
        views: &[f32],
        n: usize,
        hw: (usize, usize),
        styles: &[&StyleEmbedding],
        mode: &NormMode<'_>,
        max_views: usize,
    ) -> Result<Vec<f32>> {
        let per_chunk = |hp, wp| Ok(Self::views_per_chunk(ctx, hp, wp)?.min(max_views.max(1)));
        run_padded(ctx, views, n, hw, per_chunk, |b, chunks, ranges| {
            let params = chunk_params(styles, ranges, |s| self.params(ctx, b, s))?;
            self.record_chunks(b, chunks, &params, mode, None)
        })
        .await
    }

    /// Records the stylization of `content` `[N, 3, H, W]`. With `trace`, named intermediates are
    /// kept there (`contract1_relu`, `contract3_relu`, `res1_conv1_conv`, `res1_conv1_cin_relu`,
    /// `residual_stack_out`, `expand{1,2}_cin_relu`, `expand3_cin_presigmoid`).
    pub fn record(
        &self,
        b: &mut Batch,
        content: &Tensor,
        params: &StyleParams,
        mode: &NormMode,
        trace: Option<&mut Vec<(String, Tensor)>>,
    ) -> Result<Tensor> {
        let mut out = self.record_chunks(
            b,
            std::slice::from_ref(content),
            std::slice::from_ref(params),
            mode,
            trace,
        )?;
        Ok(out.remove(0))
    }

    /// [`record`](Self::record) of a batch of views held in chunks (`[Nk, 3, H, W]` each, in view
    /// order, with the γ and β of each chunk's views): every layer runs chunk by chunk, and pooled
    /// normalisation statistics are merged over all chunks, so the result equals one batch of all
    /// views that would not fit one storage binding. A trace keeps the first chunk's intermediates.
    pub fn record_chunks(
        &self,
        b: &mut Batch,
        chunks: &[Tensor],
        params: &[StyleParams],
        mode: &NormMode,
        mut trace: Option<&mut Vec<(String, Tensor)>>,
    ) -> Result<Vec<Tensor>> {
        let is_traced = trace.is_some();
        let sizes = chunks
            .iter()
            .map(|c| check_content(c, "style transformer"))
            .collect::<Result<Vec<_>>>()?;
        if params.len() != chunks.len() {
            return Err(StyleError::Input(format!(
                "{} chunks of views with {} sets of style parameters",
                chunks.len(),
                params.len()
            )));
        }
        // Intermediates are copied out to buffers only when traced.
        let mut keep = |b: &mut Batch, name: &str, t: &[FeatureMap]| -> Result<()> {
            if let Some(v) = trace.as_deref_mut() {
                v.push((name.to_string(), t[0].to_tensor(b)?));
            }
            Ok(())
        };
        let reflect = |stride, pad| Conv2dOptions::new(stride, pad).with_mode(PadMode::Reflect);
        let relu = Activation::Relu;
        let conv = |b: &mut Batch, xs: &[FeatureMap], w, bias, o: &Conv2dOptions| {
            each(xs, |x| Ok(conv2d_map(b, x, None, w, bias, o)?))
        };
        let mut x: Vec<FeatureMap> = chunks.iter().cloned().map(FeatureMap::from).collect();
        for (i, (w, bias)) in self.contract.iter().enumerate() {
            let (stride, pad) = if i == 0 { (1, 4) } else { (2, 1) };
            x = conv(
                b,
                &x,
                w,
                Some(bias),
                &reflect(stride, pad).with_activation(relu),
            )?;
            if i != 1 {
                keep(b, &format!("contract{}_relu", i + 1), &x)?;
            }
        }
        // Each CIN is taken where the next conv reads its input (its padding pass, or on CPU adapters
        // the fused kernels' window), with the upsampling before it, and a residual add together
        // with the CIN that precedes it: no pass of their own. Traced intermediates are computed
        // besides.
        let mut layer = 0;
        let mut norm = |b: &mut Batch, x: Vec<FeatureMap>, act| -> Result<Normed> {
            let affine = params
                .iter()
                .zip(&sizes)
                .map(|(p, &n)| p.for_batch(layer, n))
                .collect::<Result<Vec<_>>>()?;
            layer += 1;
            Normed::new(b, x, affine, mode, act)
        };
        for (r, (w1, w2)) in self.res.iter().enumerate() {
            let h = conv(b, &x, w1, None, &reflect(1, 1))?;
            if r == 0 {
                keep(b, "res1_conv1_conv", &h)?;
            }
            let h = norm(b, h, relu)?;
            if r == 0 && is_traced {
                let y = h.apply(b, None)?;
                keep(b, "res1_conv1_cin_relu", &y)?;
            }
            let h = h.conv(b, 1, w2, None, &reflect(1, 1))?;
            x = norm(b, h, Activation::None)?.apply(b, Some(&x))?;
        }
        keep(b, "residual_stack_out", &x)?;
        let t = InputTransform {
            upsample: 2,
            ..Default::default()
        };
        let h = each(&x, |x| {
            Ok(conv2d_map(
                b,
                x,
                Some(&t),
                &self.expand[0],
                None,
                &reflect(1, 1),
            )?)
        })?;
        let h = norm(b, h, relu)?;
        if is_traced {
            let y = h.apply(b, None)?;
            keep(b, "expand1_cin_relu", &y)?;
        }
        let h = h.conv(b, 2, &self.expand[1], None, &reflect(1, 1))?;
        let h = norm(b, h, relu)?;
        if is_traced {
            let y = h.apply(b, None)?;
            keep(b, "expand2_cin_relu", &y)?;
        }
        let h = h.conv(b, 1, &self.expand[2], None, &reflect(1, 4))?;
        let logits = norm(b, h, Activation::None)?;
        if is_traced {
            let y = logits.apply(b, None)?;
            keep(b, "expand3_cin_presigmoid", &y)?;
        }
        logits.apply_to_tensors(b, Activation::Sigmoid)
    }

    /// How many views of `h × w` (padded size) one chunk may hold: the largest activation (16
    /// channels at full size, after the second upsampling) must fit one storage binding.
    pub fn views_per_chunk(ctx: &GpuContext, h: usize, w: usize) -> Result<usize> {
        views_per_chunk(ctx, h, w, 16, "style transformer")
    }
}

/// `f` applied to every chunk.
pub(crate) fn each<T, U>(xs: &[T], mut f: impl FnMut(&T) -> Result<U>) -> Result<Vec<U>> {
    xs.iter().map(&mut f).collect()
}

/// Views of `h × w` per chunk when a network's widest activation has `channels` f32 planes at full
/// size; an error when not even one view fits.
pub(crate) fn views_per_chunk(
    ctx: &GpuContext,
    h: usize,
    w: usize,
    channels: usize,
    what: &str,
) -> Result<usize> {
    let per_view = (channels * h * w * 4) as u64;
    let limit = ctx.max_binding_bytes();
    match limit / per_view.max(1) {
        0 => Err(StyleError::Input(format!(
            "views of {w}×{h} are too large for the {what} on this adapter: one view needs {} MiB \
             in one buffer, the adapter allows {} MiB (use a smaller --size)",
            per_view >> 20,
            limit >> 20
        ))),
        k => Ok(k as usize),
    }
}

/// Pads `n` planar RGB views `[N, 3, h, w]` of any size (sides at least 8) on the bottom and right to
/// a multiple of 4 (what the networks' size rule needs, done as the original package does it),
/// uploads them in chunks of at most `per_chunk(padded h, padded w)` views, runs `run` on the
/// chunks (with the view range of each) in one batch and crops the result back.
pub(crate) async fn run_padded(
    ctx: &GpuContext,
    views: &[f32],
    n: usize,
    (h, w): (usize, usize),
    per_chunk: impl FnOnce(usize, usize) -> Result<usize>,
    run: impl FnOnce(&mut Batch, &[Tensor], &[Range<usize>]) -> Result<Vec<Tensor>>,
) -> Result<Vec<f32>> {
    if views.len() != n * 3 * h * w || n == 0 {
        return Err(StyleError::Input(format!(
            "{} values are not {n} RGB views of {h}×{w}",
            views.len()
        )));
    }
    let (padded, hp, wp) = super::pad_to_multiple(views, 3 * n, h, w, 4)?;
    let per_chunk = per_chunk(hp, wp)?;
    let per_view = 3 * hp * wp;
    let ranges: Vec<Range<usize>> = (0..n)
        .step_by(per_chunk.max(1))
        .map(|s| s..(s + per_chunk.max(1)).min(n))
        .collect();
    let chunks = ranges
        .iter()
        .map(|r| {
            Tensor::from_f32(
                ctx,
                &[r.len(), 3, hp, wp],
                &padded[r.start * per_view..r.end * per_view],
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut b = Batch::new(ctx);
    let ys = run(&mut b, &chunks, &ranges)?;
    b.submit()?;
    let refs: Vec<&Tensor> = ys.iter().collect();
    let out: Vec<f32> = ctx.read_all_async(&refs).await?.concat();
    Ok(super::crop(&out, 3 * n, (hp, wp), (h, w)))
}

/// The style parameters of each chunk: one set shared by all chunks when there is one style, or
/// each chunk's own slice of per-view styles.
pub(crate) fn chunk_params<S>(
    styles: &[S],
    ranges: &[Range<usize>],
    mut params: impl FnMut(&[S]) -> Result<StyleParams>,
) -> Result<Vec<StyleParams>> {
    if styles.len() == 1 {
        let p = params(styles)?;
        return Ok(vec![p; ranges.len()]);
    }
    let n = ranges.last().map_or(0, |r| r.end);
    if styles.len() != n {
        return Err(StyleError::Input(format!(
            "{} styles for {n} views (give one style, or one per view)",
            styles.len()
        )));
    }
    ranges.iter().map(|r| params(&styles[r.clone()])).collect()
}

/// The batch size of a valid network input `[N, 3, H, W]` (H and W multiples of 4, at least 8).
pub(crate) fn check_content(content: &Tensor, what: &str) -> Result<usize> {
    match content.shape() {
        &[n, 3, h, w] if n > 0 && h >= 8 && w >= 8 && h % 4 == 0 && w % 4 == 0 => Ok(n),
        s => Err(StyleError::Input(format!(
            "the {what} takes [N, 3, H, W] images with H and W multiples of 4 and at least 8 (pad \
             with `pad_to_multiple` first), got {s:?}"
        ))),
    }
}

//! The 26-style network (Dumoulin et al. 2017, slim variant): 32 channels throughout, three
//! contracting convs, six residual blocks and three expanding convs, every conv followed by
//! conditional instance norm whose γ and β are the style mix times per-layer tables `[26, C]`.
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, InputTransform, PadMode, conv2d_map};
use stylos_nn::feature_map::FeatureMap;
use stylos_nn::linear::{LinearOptions, linear};
use stylos_nn::weights::WeightFile;

use super::cin::{NormMode, Normed};
use super::transformer::{StyleParams, check_content, each, views_per_chunk};
use super::transformer::{chunk_params, run_padded};
use super::weights::{EMBEDDED_MULTISTYLE26, Layers, embedded};
use super::{BUILTIN_STYLES, Result, StyleError, StyleMix};

/// (name, kernel, stride, cin, cout) of the 18 layers in network order.
const LAYERS: [(&str, usize, usize, usize, usize); 18] = [
    ("contract.0", 9, 1, 3, 32),
    ("contract.1", 3, 2, 32, 32),
    ("contract.2", 3, 2, 32, 32),
    ("res.0.0", 3, 1, 32, 32),
    ("res.0.1", 3, 1, 32, 32),
    ("res.1.0", 3, 1, 32, 32),
    ("res.1.1", 3, 1, 32, 32),
    ("res.2.0", 3, 1, 32, 32),
    ("res.2.1", 3, 1, 32, 32),
    ("res.3.0", 3, 1, 32, 32),
    ("res.3.1", 3, 1, 32, 32),
    ("res.4.0", 3, 1, 32, 32),
    ("res.4.1", 3, 1, 32, 32),
    ("res.5.0", 3, 1, 32, 32),
    ("res.5.1", 3, 1, 32, 32),
    ("expand.0", 3, 1, 32, 8),
    ("expand.1", 3, 1, 8, 4),
    ("expand.2", 9, 1, 4, 3),
];

struct Layer {
    w: Tensor,
    /// `[C, 26]`: γ = mix · Γ as a linear layer.
    gamma: Tensor,
    beta: Tensor,
}

/// Content `[N, 3, H, W]` (H, W multiples of 4, at least 8) + a mix of 26 styles → stylized image.
pub struct MultiStyle26 {
    layers: Vec<Layer>,
}

impl MultiStyle26 {
    /// The network with the weights embedded in the binary.
    pub fn embedded(ctx: &GpuContext) -> Result<Self> {
        Self::load(
            ctx,
            &embedded("multistyle26.safetensors", EMBEDDED_MULTISTYLE26)?,
        )
    }

    /// From a converted weights file (`ms26.*` tensors, see `assets/models/README.md`).
    pub fn load(ctx: &GpuContext, file: &WeightFile) -> Result<Self> {
        let l = Layers { file, ctx };
        let layers = LAYERS
            .iter()
            .map(|&(name, k, _, cin, cout)| {
                let p = format!("ms26.{name}");
                Ok(Layer {
                    w: l.conv(&p, [k, k, cin, cout])?,
                    gamma: l.table_transposed(&format!("{p}.gamma"), BUILTIN_STYLES, cout)?,
                    beta: l.table_transposed(&format!("{p}.beta"), BUILTIN_STYLES, cout)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { layers })
    }

    /// Records γ and β of every layer for mixes `w` `[S, 26]`.
    pub fn record_params(&self, b: &mut Batch, w: &Tensor) -> Result<StyleParams> {
        let &[styles, BUILTIN_STYLES] = w.shape() else {
            return Err(StyleError::Input(format!(
                "style mixes must be [S, {BUILTIN_STYLES}], got {:?}",
                w.shape()
            )));
        };
        let layers = self
            .layers
            .iter()
            .map(|l| {
                Ok((
                    linear(b, w, &l.gamma, LinearOptions::default())?,
                    linear(b, w, &l.beta, LinearOptions::default())?,
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(StyleParams { styles, layers })
    }

    /// γ and β for one mix per view, or one for all.
    pub fn params(
        &self,
        ctx: &GpuContext,
        b: &mut Batch,
        mixes: &[&StyleMix],
    ) -> Result<StyleParams> {
        let v: Vec<f32> = mixes
            .iter()
            .flat_map(|m| m.values().iter().copied())
            .collect();
        let t = Tensor::from_f32(ctx, &[mixes.len(), BUILTIN_STYLES], &v)?;
        self.record_params(b, &t)
    }

    /// Stylizes `n` planar views `[N, 3, h, w]` in `[0, 1]` of any size (padded to a multiple of 4 and
    /// cropped back) with one mix for all views or one per view; returns the same layout
    /// (blocking readback, native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn stylize_planar(
        &self,
        ctx: &GpuContext,
        views: &[f32],
        n: usize,
        hw: (usize, usize),
        mixes: &[&StyleMix],
        mode: &NormMode,
    ) -> Result<Vec<f32>> {
        self.stylize_planar_in_chunks(ctx, views, n, hw, mixes, mode, usize::MAX)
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
        mixes: &[&StyleMix],
        mode: &NormMode,
        max_views: usize,
    ) -> Result<Vec<f32>> {
        pollster::block_on(
            self.stylize_planar_in_chunks_async(ctx, views, n, hw, mixes, mode, max_views),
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
        mixes: &[&StyleMix],
        mode: &NormMode<'_>,
        max_views: usize,
    ) -> Result<Vec<f32>> {
        let per_chunk = |hp, wp| Ok(Self::views_per_chunk(ctx, hp, wp)?.min(max_views.max(1)));
        run_padded(ctx, views, n, hw, per_chunk, |b, chunks, ranges| {
            let params = chunk_params(mixes, ranges, |m| self.params(ctx, b, m))?;
            self.record_chunks(b, chunks, &params, mode)
        })
        .await
    }

    /// Records the stylization of `content` `[N, 3, H, W]`.
    pub fn record(
        &self,
        b: &mut Batch,
        content: &Tensor,
        params: &StyleParams,
        mode: &NormMode,
    ) -> Result<Tensor> {
        let mut out = self.record_chunks(
            b,
            std::slice::from_ref(content),
            std::slice::from_ref(params),
            mode,
        )?;
        Ok(out.remove(0))
    }

    /// [`record`](Self::record) of a batch of views held in chunks (`[Nk, 3, H, W]` each, in view
    /// order, with each chunk's γ and β), with pooled statistics merged over all chunks.
    pub fn record_chunks(
        &self,
        b: &mut Batch,
        chunks: &[Tensor],
        params: &[StyleParams],
        mode: &NormMode,
    ) -> Result<Vec<Tensor>> {
        let sizes = chunks
            .iter()
            .map(|c| check_content(c, "26-style network"))
            .collect::<Result<Vec<_>>>()?;
        if params.len() != chunks.len() {
            return Err(StyleError::Input(format!(
                "{} chunks of views with {} sets of style parameters",
                chunks.len(),
                params.len()
            )));
        }
        // Every CIN is taken where the next conv reads its input (with the upsampling before it),
        // except where its output is a residual block's input, and each residual add is fused with
        // the CIN before it.
        let layer = |i: usize| {
            let (_, k, stride, _, _) = LAYERS[i];
            (
                &self.layers[i].w,
                Conv2dOptions::new(stride, k / 2).with_mode(PadMode::Reflect),
            )
        };
        let norm = |b: &mut Batch, i: usize, h: Vec<FeatureMap>, act| -> Result<Normed> {
            let affine = params
                .iter()
                .zip(&sizes)
                .map(|(p, &n)| p.for_batch(i, n))
                .collect::<Result<Vec<_>>>()?;
            Normed::new(b, h, affine, mode, act)
        };
        let relu = Activation::Relu;
        let (w, o) = layer(0);
        let h = each(chunks, |x| {
            Ok(conv2d_map(b, &x.clone().into(), None, w, None, &o)?)
        })?;
        let mut h = norm(b, 0, h, relu)?;
        for i in 1..3 {
            let (w, o) = layer(i);
            let y = h.conv(b, 1, w, None, &o)?;
            h = norm(b, i, y, relu)?;
        }
        let mut x = h.apply(b, None)?;
        for r in 0..6 {
            let (i0, i1) = (3 + 2 * r, 4 + 2 * r);
            let (w, o) = layer(i0);
            let y = each(&x, |x| Ok(conv2d_map(b, x, None, w, None, &o)?))?;
            let h = norm(b, i0, y, relu)?;
            let (w, o) = layer(i1);
            let y = h.conv(b, 1, w, None, &o)?;
            x = norm(b, i1, y, Activation::None)?.apply(b, Some(&x))?;
        }
        let (w, o) = layer(15);
        let t = InputTransform {
            upsample: 2,
            ..Default::default()
        };
        let y = each(&x, |x| Ok(conv2d_map(b, x, Some(&t), w, None, &o)?))?;
        let h = norm(b, 15, y, relu)?;
        let (w, o) = layer(16);
        let y = h.conv(b, 2, w, None, &o)?;
        let h = norm(b, 16, y, relu)?;
        let (w, o) = layer(17);
        let y = h.conv(b, 1, w, None, &o)?;
        norm(b, 17, y, Activation::Sigmoid)?.apply_to_tensors(b, Activation::Sigmoid)
    }

    /// How many views of `h × w` (padded size) one chunk may hold: the widest activation (32
    /// channels at full size) must fit one storage binding.
    pub fn views_per_chunk(ctx: &GpuContext, h: usize, w: usize) -> Result<usize> {
        views_per_chunk(ctx, h, w, 32, "26-style network")
    }
}

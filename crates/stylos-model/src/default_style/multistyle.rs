//! The 26-style network (Dumoulin et al. 2017, slim variant): 32 channels throughout, three
//! contracting convs, six residual blocks and three expanding convs, every conv followed by
//! conditional instance norm whose γ and β are the style mix times per-layer tables `[26, C]`.
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, PadMode, conv2d};
use stylos_nn::elementwise::add;
use stylos_nn::linear::{LinearOptions, linear};
use stylos_nn::resize::upsample_nearest;
use stylos_nn::weights::WeightFile;

use super::cin::{NormMode, cin};
#[cfg(not(target_arch = "wasm32"))]
use super::transformer::run_padded;
use super::transformer::{StyleParams, check_content};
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
        run_padded(ctx, views, n, hw, |b, x| {
            let params = self.params(ctx, b, mixes)?;
            self.record(b, x, &params, mode)
        })
    }

    /// Records the stylization of `content` `[N, 3, H, W]`.
    pub fn record(
        &self,
        b: &mut Batch,
        content: &Tensor,
        params: &StyleParams,
        mode: &NormMode,
    ) -> Result<Tensor> {
        let n = check_content(content, "26-style network")?;
        let mut x = content.clone();
        let mut block_input = None;
        for (i, (l, &(name, k, stride, _, _))) in self.layers.iter().zip(&LAYERS).enumerate() {
            let input = if name.starts_with("expand.0") || name.starts_with("expand.1") {
                upsample_nearest(b, &x, 2)?
            } else {
                x.clone()
            };
            let o = Conv2dOptions::new(stride, k / 2).with_mode(PadMode::Reflect);
            let h = conv2d(b, &input, &l.w, None, &o)?;
            let (g, beta) = params.for_batch(i, n)?;
            let second_of_block = name.starts_with("res.") && name.ends_with(".1");
            let act = match name {
                "expand.2" => Activation::Sigmoid,
                _ if second_of_block => Activation::None,
                _ => Activation::Relu,
            };
            let y = cin(b, &h, &g, &beta, mode, act)?;
            if name.starts_with("res.") && name.ends_with(".0") {
                block_input = Some(x.clone());
            }
            x = match (second_of_block, &block_input) {
                (true, Some(skip)) => add(b, skip, &y)?,
                _ => y,
            };
        }
        Ok(x)
    }
}

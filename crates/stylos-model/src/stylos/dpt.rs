//! Building blocks of the DPT heads (`STYLOS-MODEL.md` §3.3) on the GPU: the residual conv unit with
//! the original's in-place-ReLU quirk, and the feature fusion block.
use stylos_gpu::{Batch, Tensor};
use stylos_nn::Activation;
use stylos_nn::channels::{slice_channels, transpose_last2};
use stylos_nn::conv_transpose::conv_transpose2d;
use stylos_nn::conv2d::{Conv2dOptions, conv2d};
use stylos_nn::elementwise::{BinaryOp, activate, add, binary};
use stylos_nn::layernorm::layer_norm;
use stylos_nn::resize::resize_bilinear;

use super::blocks::Loader;
use super::config::{HeadConfig, HeadNorm, HeadResize};
use super::posembed::dpt_pos_embed;
use super::{Result, StylosError};

/// A conv layer's weight `[out, in, kh, kw]` and bias.
pub struct Conv {
    pub weight: Tensor,
    pub bias: Option<Tensor>,
}

impl Conv {
    /// Stride 1, zero padding that keeps the size (odd kernels), optional fused activation.
    fn same(&self, b: &mut Batch, x: &Tensor, act: Activation) -> Result<Tensor> {
        let k = self.weight.shape().get(2).copied().unwrap_or(1);
        let o = Conv2dOptions::new(1, k / 2).with_activation(act);
        Ok(conv2d(b, x, &self.weight, self.bias.as_ref(), &o)?)
    }
}

/// `conv2(relu(conv1(relu(x)))) + relu(x)`: the residual is the *rectified* input, because the
/// original's first ReLU works in place on the tensor it later adds (reference quirk 1).
pub fn residual_unit(b: &mut Batch, x: &Tensor, conv1: &Conv, conv2: &Conv) -> Result<Tensor> {
    let r = activate(b, x, Activation::Relu)?;
    let h = conv1.same(b, &r, Activation::Relu)?;
    let h = conv2.same(b, &h, Activation::None)?;
    Ok(add(b, &h, &r)?)
}

/// The two residual units of a fusion block (the deepest block has no first one).
pub struct FusionBlock {
    pub unit1: Option<(Conv, Conv)>,
    pub unit2: (Conv, Conv),
    pub out_conv: Conv,
}

impl FusionBlock {
    /// `out_conv(resize(unit2(x + unit1(skip))))`, resized bilinearly (align corners) to `size`, or
    /// to twice the size when `None`.
    pub fn forward(
        &self,
        b: &mut Batch,
        x: &Tensor,
        skip: Option<&Tensor>,
        size: Option<(usize, usize)>,
    ) -> Result<Tensor> {
        let mut out = x.clone();
        if let (Some(s), Some((c1, c2))) = (skip, &self.unit1) {
            let r = residual_unit(b, s, c1, c2)?;
            out = add(b, &out, &r)?;
        }
        let out = residual_unit(b, &out, &self.unit2.0, &self.unit2.1)?;
        let s = out.shape();
        let (h, w) = (s[s.len() - 2], s[s.len() - 1]);
        let size = size.unwrap_or((2 * h, 2 * w));
        let out = resize_bilinear(b, &out, size, true)?;
        self.out_conv.same(b, &out, Activation::None)
    }
}

/// One of the three DPT heads (§3.3–3.6): four tapped token maps → projections, resizes and the
/// fusion pyramid → a full-resolution map of `output_dim` raw channels.
pub struct DptHead {
    cfg: HeadConfig,
    norm: Option<(Tensor, Tensor)>,
    projects: Vec<Conv>,
    /// Levels 0, 1: transposed convs (k 4, 2); level 3: a stride-2 conv; level 2: identity.
    resize: [Option<Conv>; 4],
    layer_rn: Vec<Conv>,
    /// refinenet1..4.
    fusion: Vec<FusionBlock>,
    output_conv1: Conv,
    output_conv2: (Conv, Conv),
    input_merger: Option<(Conv, Conv)>,
}

/// The intermediates of a head, for conformance.
pub struct DptTrace {
    pub levels: Vec<Tensor>,
    /// refinenet4, 3, 2, 1.
    pub refine: Vec<Tensor>,
    pub fused: Tensor,
    pub input_merger: Option<Tensor>,
    pub conv2_in: Tensor,
    pub raw: Tensor,
}

impl DptHead {
    pub fn load(l: &Loader, name: &str, cfg: &HeadConfig) -> Result<Self> {
        let conv = |t: &str, bias: bool| -> Result<Conv> {
            Ok(Conv {
                weight: l.f32(&format!("{name}.{t}.weight"))?,
                bias: if bias {
                    Some(l.f32(&format!("{name}.{t}.bias"))?)
                } else {
                    None
                },
            })
        };
        let unit = |r: usize, u: usize| -> Result<(Conv, Conv)> {
            let p = format!("scratch.refinenet{r}.resConfUnit{u}");
            Ok((
                conv(&format!("{p}.conv1"), true)?,
                conv(&format!("{p}.conv2"), true)?,
            ))
        };
        Ok(Self {
            cfg: cfg.clone(),
            norm: match cfg.norm {
                HeadNorm::LayerNorm => Some((
                    l.f32(&format!("{name}.norm.weight"))?,
                    l.f32(&format!("{name}.norm.bias"))?,
                )),
                HeadNorm::InstanceNorm => None,
            },
            projects: (0..4)
                .map(|i| conv(&format!("projects.{i}"), true))
                .collect::<Result<_>>()?,
            resize: match cfg.resize {
                HeadResize::Deconv => [
                    Some(conv("resize_layers.0", true)?),
                    Some(conv("resize_layers.1", true)?),
                    None,
                    Some(conv("resize_layers.3", true)?),
                ],
                HeadResize::Bilinear => [
                    Some(conv("resize_layers.0.conv", true)?),
                    Some(conv("resize_layers.1.conv", true)?),
                    None,
                    Some(conv("resize_layers.3", true)?),
                ],
            },
            layer_rn: (1..=4)
                .map(|i| conv(&format!("scratch.layer{i}_rn"), false))
                .collect::<Result<_>>()?,
            fusion: (1..=4)
                .map(|r| {
                    Ok(FusionBlock {
                        unit1: if r == 4 { None } else { Some(unit(r, 1)?) },
                        unit2: unit(r, 2)?,
                        out_conv: conv(&format!("scratch.refinenet{r}.out_conv"), true)?,
                    })
                })
                .collect::<Result<_>>()?,
            output_conv1: conv("scratch.output_conv1", true)?,
            output_conv2: (
                conv("scratch.output_conv2.0", true)?,
                conv("scratch.output_conv2.2", true)?,
            ),
            input_merger: if cfg.input_merger {
                Some((conv("input_merger.0", true)?, conv("input_merger.2", true)?))
            } else {
                None
            },
        })
    }

    /// `taps`: four `[S, P, dim_in]` token maps (5 special tokens, then the `rows × cols` patches);
    /// `image`: the ImageNet-normalised views `[S, 3, H, W]` (for the image shortcut).
    pub fn forward(
        &self,
        b: &mut Batch,
        taps: &[Tensor],
        (rows, cols): (usize, usize),
        image: &Tensor,
    ) -> Result<DptTrace> {
        let is = image.shape();
        let (s, h, w) = (is[0], is[2], is[3]);
        let p = rows * cols;
        if taps.len() != 4 {
            return Err(StylosError::Config(format!(
                "a DPT head takes 4 taps, got {}",
                taps.len()
            )));
        }
        let pos = |b: &mut Batch, d: usize, r: usize, c: usize| -> Result<Tensor> {
            // [r, c, d] → [d, r, c], times 0.1.
            let e = dpt_pos_embed(d, r, c, h, w);
            let mut t = vec![0.0f32; e.len()];
            for i in 0..r * c {
                for k in 0..d {
                    t[k * r * c + i] = 0.1 * e[i * d + k];
                }
            }
            Ok(Tensor::from_f32(b.ctx(), &[d, r, c], &t)?)
        };
        let mut levels = Vec::new();
        for (l, tap) in taps.iter().enumerate() {
            let tokens = slice_channels(b, tap, 5, 5 + p)?;
            let affine = self.norm.as_ref().map(|(w, bias)| (w, bias));
            let tokens = layer_norm(b, &tokens, affine, 1e-5)?;
            let d = tokens.shape()[2];
            let x = transpose_last2(b, &tokens)?.reshape(&[s, d, rows, cols])?;
            let x = self.projects[l].same(b, &x, Activation::None)?;
            let oc = x.shape()[1];
            let pe = pos(b, oc, rows, cols)?;
            let x = binary(b, &x, &pe, BinaryOp::Add)?;
            let x = match (l, &self.resize[l]) {
                (0 | 1, Some(c)) if self.cfg.resize == HeadResize::Bilinear => {
                    // Bilinear ×4 / ×2 (align corners), then a 3×3 conv (§9.4's `bilinear`).
                    let f = if l == 0 { 4 } else { 2 };
                    let up = resize_bilinear(b, &x, (f * rows, f * cols), true)?;
                    c.same(b, &up, Activation::None)?
                }
                (0 | 1, Some(c)) => {
                    conv_transpose2d(b, &x, &c.weight, c.bias.as_ref(), Activation::None)?
                }
                (3, Some(c)) => {
                    conv2d(b, &x, &c.weight, c.bias.as_ref(), &Conv2dOptions::new(2, 1))?
                }
                _ => x,
            };
            levels.push(x);
        }
        let rn: Vec<Tensor> = levels
            .iter()
            .zip(&self.layer_rn)
            .map(|(x, c)| c.same(b, x, Activation::None))
            .collect::<Result<_>>()?;
        let size = |t: &Tensor| {
            let s = t.shape();
            (s[2], s[3])
        };
        let r4 = self.fusion[3].forward(b, &rn[3], None, Some(size(&rn[2])))?;
        let r3 = self.fusion[2].forward(b, &r4, Some(&rn[2]), Some(size(&rn[1])))?;
        let r2 = self.fusion[1].forward(b, &r3, Some(&rn[1]), Some(size(&rn[0])))?;
        let r1 = self.fusion[0].forward(b, &r2, Some(&rn[0]), None)?;
        let fused = self.output_conv1.same(b, &r1, Activation::None)?;
        let mut x = resize_bilinear(b, &fused, (h, w), true)?;
        let merger = match &self.input_merger {
            Some((c1, c2)) => {
                let m = c1.same(b, image, Activation::Relu)?;
                let m = c2.same(b, &m, Activation::Relu)?;
                x = add(b, &x, &m)?;
                Some(m)
            }
            None => None,
        };
        let c1 = x.shape()[1];
        let pe = pos(b, c1, h, w)?;
        let conv2_in = binary(b, &x, &pe, BinaryOp::Add)?;
        let y = self.output_conv2.0.same(b, &conv2_in, Activation::Relu)?;
        let raw = self.output_conv2.1.same(b, &y, Activation::None)?;
        debug_assert_eq!(raw.shape()[1], self.cfg.output_dim);
        Ok(DptTrace {
            levels,
            refine: vec![r4, r3, r2, r1],
            fused,
            input_merger: merger,
            conv2_in,
            raw,
        })
    }
}

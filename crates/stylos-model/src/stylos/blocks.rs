//! The transformer blocks of the Stylos encoder (`STYLOS-MODEL.md` §2.3–2.6) on `stylos-nn` ops:
//! pre-norm self-attention blocks (DINOv2 without qk-norm or RoPE; the aggregator's with per-head
//! q/k LayerNorm and 2D RoPE) and the style aggregator's CrossBlocks. Token tensors are
//! `[B, L, C]`; positions `[B, L, 2]` (y, x) I32.
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::attention::{AttentionOptions, Heads, Layout, attention};
use stylos_nn::elementwise::{BinaryOp, add, binary};
use stylos_nn::layernorm::layer_norm;
use stylos_nn::linear::{LinearOptions, linear};
use stylos_nn::weights::WeightFile;

use super::{Result, StylosError};

/// Tensors of a checkpoint by name, uploaded as stored (BF16 and F16 stay packed).
pub struct Loader<'a> {
    pub ctx: &'a GpuContext,
    pub file: &'a WeightFile,
    /// Prepended to every name (`encoder.`).
    pub prefix: &'a str,
}

impl Loader<'_> {
    fn name(&self, n: &str) -> String {
        format!("{}{n}", self.prefix)
    }
    /// A tensor as stored.
    pub fn tensor(&self, n: &str) -> Result<Tensor> {
        Ok(self.file.upload(self.ctx, &self.name(n), None)?)
    }
    /// A tensor widened to f32 (norms, biases, tokens).
    pub fn f32(&self, n: &str) -> Result<Tensor> {
        let (s, v) = self.file.f32(&self.name(n), None)?;
        Ok(Tensor::from_f32(self.ctx, &s, &v)?)
    }
    /// The values of a tensor, widened to f32, with its shape.
    pub fn values(&self, n: &str) -> Result<(Vec<usize>, Vec<f32>)> {
        Ok(self.file.f32(&self.name(n), None)?)
    }
    fn is_f32(&self, n: &str) -> bool {
        self.file
            .info(&self.name(n))
            .is_some_and(|(d, _)| d == safetensors::Dtype::F32)
    }
}

/// `y = (x·Wᵀ + b) ⊙ γ`, with the LayerScale γ folded into f32 weights at load.
pub struct Linear {
    w: Tensor,
    b: Tensor,
    /// LayerScale left to apply (half-precision weights, which are not re-rounded).
    gamma: Option<Tensor>,
}

impl Linear {
    /// `{name}.weight` rows `rows` (all when `None`) and the matching bias; `layer_scale` names a γ.
    pub fn load(
        l: &Loader,
        name: &str,
        rows: Option<std::ops::Range<usize>>,
        layer_scale: Option<&str>,
    ) -> Result<Self> {
        let (wn, bn) = (format!("{name}.weight"), format!("{name}.bias"));
        let ws: Vec<usize> = l
            .file
            .info(&l.name(&wn))
            .map(|(_, s)| s.to_vec())
            .ok_or_else(|| StylosError::Config(format!("no tensor `{}`", l.name(&wn))))?;
        let (_, bv) = l.values(&bn)?;
        if ws.len() != 2 || bv.len() != ws[0] {
            return Err(StylosError::Config(format!(
                "`{}` is {ws:?} with {} biases, not a linear layer",
                l.name(&wn),
                bv.len()
            )));
        }
        let k = ws[1];
        let r = rows.clone().unwrap_or(0..ws[0]);
        let gamma = match layer_scale {
            Some(g) => Some(l.values(g)?.1),
            None => None,
        };
        if gamma.as_ref().is_some_and(|g| g.len() != r.len()) {
            return Err(StylosError::Config(format!(
                "{name}: LayerScale of another width"
            )));
        }
        let g = |i: usize| gamma.as_ref().map_or(1.0, |g| g[i - r.start]);
        let bias: Vec<f32> = r.clone().map(|i| bv[i]).collect();
        if l.is_f32(&wn) {
            let (_, wv) = l.values(&wn)?;
            let w: Vec<f32> = r
                .clone()
                .flat_map(|i| wv[i * k..(i + 1) * k].iter().map(move |&x| x * g(i)))
                .collect();
            let b: Vec<f32> = r.clone().map(|i| bias[i - r.start] * g(i)).collect();
            return Ok(Self {
                w: Tensor::from_f32(l.ctx, &[r.len(), k], &w)?,
                b: Tensor::from_f32(l.ctx, &[r.len()], &b)?,
                gamma: None,
            });
        }
        let w = match rows {
            Some(r) => l.file.upload_rows(l.ctx, &l.name(&wn), r)?,
            None => l.tensor(&wn)?,
        };
        Ok(Self {
            w,
            b: Tensor::from_f32(l.ctx, &[r.len()], &bias)?,
            gamma: gamma
                .map(|g| Tensor::from_f32(l.ctx, &[g.len()], &g))
                .transpose()?,
        })
    }

    /// From f32 values: `w` `[n, k]`, `b` `[n]`.
    pub fn from_f32(ctx: &GpuContext, w: &[f32], b: &[f32], n: usize, k: usize) -> Result<Self> {
        Ok(Self {
            w: Tensor::from_f32(ctx, &[n, k], w)?,
            b: Tensor::from_f32(ctx, &[n], b)?,
            gamma: None,
        })
    }

    /// `act(x·Wᵀ + b) ⊙ γ + residual`.
    pub fn forward(
        &self,
        b: &mut Batch,
        x: &Tensor,
        act: Activation,
        residual: Option<&Tensor>,
    ) -> Result<Tensor> {
        let fused_residual = if self.gamma.is_none() { residual } else { None };
        let y = linear(
            b,
            x,
            &self.w,
            LinearOptions {
                bias: Some(&self.b),
                activation: act,
                residual: fused_residual,
                ..Default::default()
            },
        )?;
        let Some(g) = &self.gamma else {
            return Ok(y);
        };
        let y = binary(b, &y, g, BinaryOp::Mul)?;
        Ok(match residual {
            Some(r) => add(b, r, &y)?,
            None => y,
        })
    }
}

/// LayerNorm with affine parameters.
pub struct Norm {
    w: Tensor,
    b: Tensor,
    eps: f32,
}

impl Norm {
    pub fn load(l: &Loader, name: &str, eps: f32) -> Result<Self> {
        Ok(Self {
            w: l.f32(&format!("{name}.weight"))?,
            b: l.f32(&format!("{name}.bias"))?,
            eps,
        })
    }
    pub fn forward(&self, b: &mut Batch, x: &Tensor) -> Result<Tensor> {
        Ok(layer_norm(b, x, Some((&self.w, &self.b)), self.eps)?)
    }
}

/// Multi-head attention projections: q from one sequence, k and v from another (the same one
/// for self-attention), optional per-head q/k LayerNorm, optional RoPE, output projection with γ.
struct Attention {
    q: Linear,
    k: Linear,
    v: Linear,
    qk_norm: Option<(Norm, Norm)>,
    proj: Linear,
    heads: usize,
}

impl Attention {
    /// `q [B, Lq, C]`, `kv [B, Lk, C]`; positions when RoPE applies. Returns `[B, Lq, C]` plus
    /// `residual`.
    fn forward(
        &self,
        b: &mut Batch,
        q_in: &Tensor,
        kv_in: &Tensor,
        pos: Option<(&Tensor, &Tensor)>,
        residual: &Tensor,
    ) -> Result<Tensor> {
        let split = |t: Tensor, h: usize| -> Result<Tensor> {
            let s = t.shape().to_vec();
            let c = s[s.len() - 1];
            let mut shape = s[..s.len() - 1].to_vec();
            shape.extend([h, c / h]);
            Ok(t.reshape(&shape)?)
        };
        let h = self.heads;
        let mut q = split(self.q.forward(b, q_in, Activation::None, None)?, h)?;
        let mut k = split(self.k.forward(b, kv_in, Activation::None, None)?, h)?;
        let v = split(self.v.forward(b, kv_in, Activation::None, None)?, h)?;
        if let Some((qn, kn)) = &self.qk_norm {
            q = qn.forward(b, &q)?;
            k = kn.forward(b, &k)?;
        }
        let opts = AttentionOptions {
            q_pos: pos.map(|p| p.0),
            k_pos: pos.map(|p| p.1),
            out_layout: Layout::TokenMajor,
            ..Default::default()
        };
        let o = attention(
            b,
            Heads::token_major(&q),
            Heads::token_major(&k),
            Heads::token_major(&v),
            &opts,
        )?;
        let o = o.reshape(q_in.shape())?;
        self.proj.forward(b, &o, Activation::None, Some(residual))
    }
}

/// What varies between the encoder's blocks.
#[derive(Clone, Copy, Debug)]
pub struct BlockSpec {
    pub dim: usize,
    pub heads: usize,
    /// LayerNorm eps of the block norms (1e-6 in DINOv2, 1e-5 elsewhere).
    pub eps: f32,
    /// Per-head q/k LayerNorm (eps 1e-5) and RoPE.
    pub qk_norm: bool,
}

fn attention_weights(
    l: &Loader,
    p: &str,
    spec: BlockSpec,
    qkv: Option<&str>,
    ls: &str,
) -> Result<Attention> {
    let c = spec.dim;
    let (q, k, v) = match qkv {
        // Fused qkv rows: q, then k, then v.
        Some(name) => (
            Linear::load(l, name, Some(0..c), None)?,
            Linear::load(l, name, Some(c..2 * c), None)?,
            Linear::load(l, name, Some(2 * c..3 * c), None)?,
        ),
        // Cross-attention: q_proj, and kv_proj rows k then v.
        None => (
            Linear::load(l, &format!("{p}.q_proj"), None, None)?,
            Linear::load(l, &format!("{p}.kv_proj"), Some(0..c), None)?,
            Linear::load(l, &format!("{p}.kv_proj"), Some(c..2 * c), None)?,
        ),
    };
    let qk_norm = if spec.qk_norm {
        Some((
            Norm::load(l, &format!("{p}.q_norm"), 1e-5)?,
            Norm::load(l, &format!("{p}.k_norm"), 1e-5)?,
        ))
    } else {
        None
    };
    Ok(Attention {
        q,
        k,
        v,
        qk_norm,
        proj: Linear::load(l, &format!("{p}.proj"), None, Some(ls))?,
        heads: spec.heads,
    })
}

struct Mlp {
    fc1: Linear,
    fc2: Linear,
}

impl Mlp {
    fn load(l: &Loader, p: &str, ls: &str) -> Result<Self> {
        Ok(Self {
            fc1: Linear::load(l, &format!("{p}.fc1"), None, None)?,
            fc2: Linear::load(l, &format!("{p}.fc2"), None, Some(ls))?,
        })
    }
    fn forward(&self, b: &mut Batch, x: &Tensor, residual: &Tensor) -> Result<Tensor> {
        let h = self.fc1.forward(b, x, Activation::Gelu, None)?;
        self.fc2.forward(b, &h, Activation::None, Some(residual))
    }
}

/// `x += γ1·Attn(LN1(x)); x += γ2·MLP(LN2(x))`.
pub struct Block {
    norm1: Norm,
    attn: Attention,
    norm2: Norm,
    mlp: Mlp,
}

impl Block {
    pub fn load(l: &Loader, p: &str, spec: BlockSpec) -> Result<Self> {
        Ok(Self {
            norm1: Norm::load(l, &format!("{p}.norm1"), spec.eps)?,
            attn: attention_weights(
                l,
                &format!("{p}.attn"),
                spec,
                Some(&format!("{p}.attn.qkv")),
                &format!("{p}.ls1.gamma"),
            )?,
            norm2: Norm::load(l, &format!("{p}.norm2"), spec.eps)?,
            mlp: Mlp::load(l, &format!("{p}.mlp"), &format!("{p}.ls2.gamma"))?,
        })
    }

    /// Tokens `[B, L, C]`; `pos [B, L, 2]` for blocks with RoPE.
    pub fn forward(&self, b: &mut Batch, x: &Tensor, pos: Option<&Tensor>) -> Result<Tensor> {
        let h = self.norm1.forward(b, x)?;
        let x = self.attn.forward(b, &h, &h, pos.map(|p| (p, p)), x)?;
        let h = self.norm2.forward(b, &x)?;
        self.mlp.forward(b, &h, &x)
    }
}

/// The style aggregator's CrossBlock: self-attention, cross-attention to the fixed style tokens,
/// MLP (§2.6).
pub struct CrossBlock {
    norm1: Norm,
    attn: Attention,
    qnorm1: Norm,
    kvnorm1: Norm,
    cross: Attention,
    norm2: Norm,
    mlp: Mlp,
}

impl CrossBlock {
    pub fn load(l: &Loader, p: &str, spec: BlockSpec) -> Result<Self> {
        Ok(Self {
            norm1: Norm::load(l, &format!("{p}.norm1"), spec.eps)?,
            attn: attention_weights(
                l,
                &format!("{p}.attn"),
                spec,
                Some(&format!("{p}.attn.qkv")),
                &format!("{p}.ls1.gamma"),
            )?,
            qnorm1: Norm::load(l, &format!("{p}.qnorm1"), spec.eps)?,
            kvnorm1: Norm::load(l, &format!("{p}.kvnorm1"), spec.eps)?,
            cross: attention_weights(
                l,
                &format!("{p}.cross_attn"),
                spec,
                None,
                &format!("{p}.ls2.gamma"),
            )?,
            norm2: Norm::load(l, &format!("{p}.norm2"), spec.eps)?,
            mlp: Mlp::load(l, &format!("{p}.mlp"), &format!("{p}.ls3.gamma"))?,
        })
    }

    /// Queries `q [B, L, C]` at `q_pos`, style tokens `kv [B, K, C]` at `kv_pos`.
    pub fn forward(
        &self,
        b: &mut Batch,
        q: &Tensor,
        q_pos: &Tensor,
        kv: &Tensor,
        kv_pos: &Tensor,
    ) -> Result<Tensor> {
        let h = self.norm1.forward(b, q)?;
        let q = self.attn.forward(b, &h, &h, Some((q_pos, q_pos)), q)?;
        let qn = self.qnorm1.forward(b, &q)?;
        let kvn = self.kvnorm1.forward(b, kv)?;
        let x = self
            .cross
            .forward(b, &qn, &kvn, Some((q_pos, kv_pos)), &q)?;
        let h = self.norm2.forward(b, &x)?;
        self.mlp.forward(b, &h, &x)
    }
}

/// `[n, L, C]` copies of one `[1, L, C]` sequence along a new leading axis (style tokens for every
/// view of frame attention).
pub fn repeat_batch(b: &mut Batch, x: &Tensor, n: usize) -> Result<Tensor> {
    let s = x.shape().to_vec();
    if n == 1 {
        return Ok(x.clone());
    }
    let flat = x.reshape(&[1, x.numel()])?;
    let parts: Vec<&Tensor> = std::iter::repeat_n(&flat, n).collect();
    let joined = stylos_nn::channels::concat_channels(b, &parts)?;
    let mut shape = s;
    shape[0] *= n;
    Ok(joined.reshape(&shape)?)
}

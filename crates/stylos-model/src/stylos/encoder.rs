//! The token stages of the Stylos encoder (`STYLOS-MODEL.md` §14 steps 1–6): ImageNet
//! normalisation, the shared DINOv2 patch embedding (§2.3), VGGT's aggregator of alternating frame
//! and global blocks with its taps (§2.4), and the style aggregator's CrossBlocks over the content
//! tokens against the style image's tokens (§2.6).
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::channels::{concat_channels, slice_channels};
use stylos_nn::elementwise::{BinaryOp, binary};
use stylos_nn::weights::WeightFile;

use super::blocks::{Block, BlockSpec, CrossBlock, Linear, Loader, Norm, repeat_batch};
use super::checkpoint::PREFIX;
use super::config::{StyleOrder, StylosConfig};
use super::posembed::resize_pos_embed;
use super::{Result, StylosError};

const IMAGENET_MEAN: [f32; 3] = [0.485, 0.456, 0.406];
const IMAGENET_STD: [f32; 3] = [0.229, 0.224, 0.225];

/// `(rgb − mean) / std` per channel of planar RGB views `[S, 3, H, W]` in [0, 1].
pub fn imagenet_normalize(images: &[f32], plane: usize) -> Vec<f32> {
    images
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let ch = (i / plane.max(1)) % 3;
            (v - IMAGENET_MEAN[ch]) / IMAGENET_STD[ch]
        })
        .collect()
}

/// The shared DINOv2 ViT with registers.
struct Dinov2 {
    patch: Linear,
    patch_size: usize,
    cls: Vec<f32>,
    pos_table: Vec<f32>,
    registers: Vec<f32>,
    blocks: Vec<Block>,
    norm: Norm,
    dim: usize,
}

/// The per-view inputs the aggregator blocks share.
struct Grid {
    views: usize,
    rows: usize,
    cols: usize,
}

impl Grid {
    fn patches(&self) -> usize {
        self.rows * self.cols
    }
}

/// What the token stages give (batch axis dropped, as the reference stores them).
pub struct Tokens {
    /// The ImageNet-normalised content views `[S, 3, H, W]` (also the geometry head's image
    /// shortcut input).
    pub content_normalized: Vec<f32>,
    /// The position table added to the patches, `[1 + p, C]` (cls entry first).
    pub pos_embed: Vec<f32>,
    /// DINOv2 tokens entering block 0 for the content views, `[S, 1 + 4 + p, C]`.
    pub dino_tokens_in: Tensor,
    /// DINOv2's normalised patch tokens, `[S, p, C]` and `[1, p, C]` for the style image.
    pub content_patches: Tensor,
    pub style_patches: Tensor,
    /// The aggregator's input tokens `[S, P, C]` (also the style aggregator's first queries) and
    /// RoPE positions `[S, P, 2]` I32.
    pub tokens_in: Tensor,
    pub pos: Tensor,
    /// `[S, P, 2C]` per tapped layer: frame output ‖ global output.
    pub taps: Vec<Tensor>,
    /// The style keys and values `[K, C]` (registers, then style patches) and positions `[K, 2]`.
    pub kv: Tensor,
    pub kv_pos: Tensor,
    /// `[S, P, C · orders]` per tapped style layer.
    pub style_taps: Vec<Tensor>,
}

/// DINOv2, the aggregator and the style aggregator with their weights.
pub struct TokenStages {
    cfg: StylosConfig,
    dino: Dinov2,
    camera_token: Vec<f32>,
    register_token: Vec<f32>,
    frame: Vec<Block>,
    global: Vec<Block>,
    style_registers: Vec<f32>,
    /// Per layer, the CrossBlock of each style order (in the configured order).
    style: Vec<Vec<(StyleOrder, CrossBlock)>>,
}

impl TokenStages {
    /// Loads the weights of `cfg` from `file` (names with the `encoder.` prefix).
    pub fn load(ctx: &GpuContext, cfg: &StylosConfig, file: &WeightFile) -> Result<Self> {
        let l = Loader {
            ctx,
            file,
            prefix: PREFIX,
        };
        let d = &cfg.dinov2;
        let pe = "aggregator.patch_embed";
        let dino_spec = BlockSpec {
            dim: d.embed_dim,
            heads: d.num_heads,
            eps: 1e-6,
            qk_norm: false,
        };
        // The 14×14 stride-14 patch conv as a linear layer on unfolded patches.
        let (ws, wv) = l.values(&format!("{pe}.patch_embed.proj.weight"))?;
        let (_, bv) = l.values(&format!("{pe}.patch_embed.proj.bias"))?;
        let k = ws[1] * ws[2] * ws[3];
        let patch = Linear::from_f32(ctx, &wv, &bv, ws[0], k)?;
        let dino = Dinov2 {
            patch,
            patch_size: d.patch_size,
            cls: l.values(&format!("{pe}.cls_token"))?.1,
            pos_table: l.values(&format!("{pe}.pos_embed"))?.1,
            registers: l.values(&format!("{pe}.register_tokens"))?.1,
            blocks: (0..d.depth)
                .map(|i| Block::load(&l, &format!("{pe}.blocks.{i}"), dino_spec))
                .collect::<Result<_>>()?,
            norm: Norm::load(&l, &format!("{pe}.norm"), 1e-6)?,
            dim: d.embed_dim,
        };
        let a = &cfg.aggregator;
        let spec = BlockSpec {
            dim: a.embed_dim,
            heads: a.num_heads,
            eps: 1e-5,
            qk_norm: true,
        };
        let blocks = |kind: &str| -> Result<Vec<Block>> {
            (0..a.depth)
                .map(|i| Block::load(&l, &format!("aggregator.{kind}.{i}"), spec))
                .collect()
        };
        let s = &cfg.style;
        let style_spec = BlockSpec {
            heads: s.num_heads,
            ..spec
        };
        let style = (0..s.depth)
            .map(|i| {
                s.order
                    .iter()
                    .map(|&o| {
                        let p = format!("style_aggregator.{}.{i}", o.blocks());
                        Ok((o, CrossBlock::load(&l, &p, style_spec)?))
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            cfg: cfg.clone(),
            dino,
            camera_token: l.values("aggregator.camera_token")?.1,
            register_token: l.values("aggregator.register_token")?.1,
            frame: blocks("frame_blocks")?,
            global: blocks("global_blocks")?,
            style_registers: l.values("style_aggregator.register_token")?.1,
            style,
        })
    }

    /// Runs the token stages on `content` `[S, 3, H, W]` and `style` `[1, 3, H, W]` (planar RGB in
    /// [0, 1], H and W multiples of the patch size, the style image the content's size).
    pub fn forward(
        &self,
        b: &mut Batch,
        content: &[f32],
        views: usize,
        hw: (usize, usize),
        style: &[f32],
    ) -> Result<Tokens> {
        self.forward_mix(b, content, views, hw, &[(style, 1.0)])
    }

    /// [`forward`](Self::forward) with a weighted mix of style images: the style keys and values
    /// (registers and patch tokens after the shared DINOv2, §6) are blended, `Σ wᵢ·kvᵢ`, before the
    /// CrossBlocks. Two styles give a blend; a content view among the styles lowers the strength.
    /// The weights must be finite, non-negative and sum to 1.
    pub fn forward_mix(
        &self,
        b: &mut Batch,
        content: &[f32],
        views: usize,
        (h, w): (usize, usize),
        styles: &[(&[f32], f32)],
    ) -> Result<Tokens> {
        let total: f32 = styles.iter().map(|s| s.1).sum();
        if styles.is_empty()
            || styles.iter().any(|s| !(s.1.is_finite() && s.1 >= 0.0))
            || (total - 1.0).abs() > 1e-4
        {
            return Err(StylosError::Config(format!(
                "style weights {:?} must be non-negative and sum to 1",
                styles.iter().map(|s| s.1).collect::<Vec<_>>()
            )));
        }
        let style = styles[0].0;
        let ps = self.dino.patch_size;
        if views == 0 || h == 0 || w == 0 || h % ps != 0 || w % ps != 0 {
            return Err(StylosError::Config(format!(
                "{views} views of {w}×{h}: need at least one view with sides multiples of {ps}"
            )));
        }
        if content.len() != views * 3 * h * w || styles.iter().any(|s| s.0.len() != 3 * h * w) {
            return Err(StylosError::Config(format!(
                "images of {} and {} values for {views} content views and one style image of {w}×{h}",
                content.len(),
                style.len()
            )));
        }
        let grid = Grid {
            views,
            rows: h / ps,
            cols: w / ps,
        };
        let pos_embed = resize_pos_embed(&self.dino.pos_table, self.dino.dim, grid.rows, grid.cols);
        let plane = h * w;
        let content_normalized = imagenet_normalize(content, plane);
        let (dino_tokens_in, content_patches) =
            self.dino
                .forward(b, &content_normalized, &grid, &pos_embed, (h, w))?;
        let style_grid = Grid { views: 1, ..grid };
        let (_, style_patches) = self.dino.forward(
            b,
            &imagenet_normalize(style, plane),
            &style_grid,
            &pos_embed,
            (h, w),
        )?;
        let (tokens_in, pos) = self.aggregator_input(b, &content_patches, &grid)?;
        let taps = self.aggregate(b, &tokens_in, &pos, &grid)?;
        let (mut kv, kv_pos) = self.style_tokens(b, &style_patches, &grid)?;
        if styles.len() > 1 {
            let c = self.dino.dim;
            let weighted = |b: &mut Batch, kv: &Tensor, wt: f32| -> Result<Tensor> {
                let f = Tensor::from_f32(b.ctx(), &[c], &vec![wt; c])?;
                Ok(binary(b, kv, &f, BinaryOp::Mul)?)
            };
            kv = weighted(b, &kv, styles[0].1)?;
            for &(img, wt) in &styles[1..] {
                let normalized = imagenet_normalize(img, plane);
                let (_, patches) =
                    self.dino
                        .forward(b, &normalized, &style_grid, &pos_embed, (h, w))?;
                let (other, _) = self.style_tokens(b, &patches, &grid)?;
                let other = weighted(b, &other, wt)?;
                kv = stylos_nn::elementwise::add(b, &kv, &other)?;
            }
        }
        let style_taps = self.stylize(b, &tokens_in, &pos, &kv, &kv_pos, &grid)?;
        let c = self.dino.dim;
        let k = kv.shape()[1];
        Ok(Tokens {
            content_normalized,
            pos_embed,
            dino_tokens_in,
            content_patches,
            style_patches,
            tokens_in,
            pos,
            taps,
            kv: kv.reshape(&[k, c])?,
            kv_pos: kv_pos.reshape(&[k, 2])?,
            style_taps,
        })
    }

    /// `[S, P, C]`: camera token (index 0 for view 0, 1 for the others), registers, patch tokens;
    /// positions (0, 0) for the special tokens, (row + 1, col + 1) for the patches.
    fn aggregator_input(
        &self,
        b: &mut Batch,
        patches: &Tensor,
        g: &Grid,
    ) -> Result<(Tensor, Tensor)> {
        let c = self.cfg.aggregator.embed_dim;
        let r = self.cfg.aggregator.num_register_tokens;
        let mut special = Vec::with_capacity(g.views * (1 + r) * c);
        for v in 0..g.views {
            let i = usize::from(v > 0);
            special.extend_from_slice(&self.camera_token[i * c..(i + 1) * c]);
            special.extend_from_slice(&self.register_token[i * r * c..(i + 1) * r * c]);
        }
        let special = Tensor::from_f32(b.ctx(), &[g.views, 1 + r, c], &special)?;
        let tokens = concat_channels(b, &[&special, patches])?;
        let pos = positions(g, 1 + r);
        let pos = Tensor::from_i32(b.ctx(), &[g.views, 1 + r + g.patches(), 2], &pos)?;
        Ok((tokens, pos))
    }

    /// The alternating frame and global blocks; the taps are the listed layers and the last one.
    fn aggregate(
        &self,
        b: &mut Batch,
        tokens: &Tensor,
        pos: &Tensor,
        g: &Grid,
    ) -> Result<Vec<Tensor>> {
        let shape = tokens.shape().to_vec();
        let (s, p, c) = (shape[0], shape[1], shape[2]);
        let all = |t: &Tensor, last: usize| t.reshape(&[1, s * p, last]);
        let global_pos = all(pos, 2)?;
        let mut taps_at = self.cfg.aggregator.intermediate_layer_idx.clone();
        let last = self.frame.len() - 1;
        if !taps_at.contains(&last) {
            taps_at.push(last);
        }
        let mut x = tokens.clone();
        let mut taps = Vec::new();
        for (i, (fb, gb)) in self.frame.iter().zip(&self.global).enumerate() {
            x = fb.forward(b, &x, Some(pos))?;
            let frame_out = x.clone();
            x = gb
                .forward(b, &all(&x, c)?, Some(&global_pos))?
                .reshape(&shape)?;
            if taps_at.contains(&i) {
                let f = frame_out.reshape(&[s * p, c])?;
                let gl = x.reshape(&[s * p, c])?;
                taps.push(concat_channels(b, &[&f, &gl])?.reshape(&[s, p, 2 * c])?);
            }
        }
        debug_assert_eq!(g.views, s);
        Ok(taps)
    }

    /// The style keys and values `[1, K, C]`: the style aggregator's registers, then the style
    /// patch tokens; positions `[1, K, 2]`.
    fn style_tokens(&self, b: &mut Batch, patches: &Tensor, g: &Grid) -> Result<(Tensor, Tensor)> {
        let c = self.cfg.aggregator.embed_dim;
        let r = self.cfg.style.num_register_tokens;
        let reg = Tensor::from_f32(b.ctx(), &[1, r, c], &self.style_registers)?;
        let kv = concat_channels(b, &[&reg, patches])?;
        let one = Grid { views: 1, ..*g };
        let pos = Tensor::from_i32(b.ctx(), &[1, r + g.patches(), 2], &positions(&one, r))?;
        Ok((kv, pos))
    }

    /// The CrossBlocks: queries start as the aggregator's input tokens; global blocks attend over
    /// all views at once, frame blocks per view; a two-order tap is frame ‖ global.
    fn stylize(
        &self,
        b: &mut Batch,
        tokens: &Tensor,
        pos: &Tensor,
        kv: &Tensor,
        kv_pos: &Tensor,
        g: &Grid,
    ) -> Result<Vec<Tensor>> {
        let shape = tokens.shape().to_vec();
        let (s, p, c) = (shape[0], shape[1], shape[2]);
        let global_pos = pos.reshape(&[1, s * p, 2])?;
        let frame_kv = repeat_batch(b, kv, g.views)?;
        let frame_kv_pos = repeat_batch(b, kv_pos, g.views)?;
        let taps_at = &self.cfg.style.intermediate_layer_idx;
        let mut q = tokens.clone();
        let mut taps = Vec::new();
        for (i, layer) in self.style.iter().enumerate() {
            let mut outs: Vec<(StyleOrder, Tensor)> = Vec::new();
            for (order, block) in layer {
                q = match order {
                    StyleOrder::Global => block
                        .forward(b, &q.reshape(&[1, s * p, c])?, &global_pos, kv, kv_pos)?
                        .reshape(&shape)?,
                    StyleOrder::Frame => block.forward(b, &q, pos, &frame_kv, &frame_kv_pos)?,
                };
                outs.push((*order, q.clone()));
            }
            if taps_at.contains(&i) {
                // Frame first, whatever the order.
                outs.sort_by_key(|(o, _)| *o != StyleOrder::Frame);
                let parts: Vec<Tensor> = outs
                    .iter()
                    .map(|(_, t)| t.reshape(&[s * p, c]))
                    .collect::<Result<_, _>>()?;
                let refs: Vec<&Tensor> = parts.iter().collect();
                let tap = if refs.len() == 1 {
                    parts[0].clone()
                } else {
                    concat_channels(b, &refs)?
                };
                taps.push(tap.reshape(&[s, p, c * refs.len()])?);
            }
        }
        Ok(taps)
    }
}

/// `[S, special + p, 2]` positions: (0, 0) for the special tokens, then (row + 1, col + 1).
fn positions(g: &Grid, special: usize) -> Vec<i32> {
    let mut pos = Vec::with_capacity(g.views * (special + g.patches()) * 2);
    for _ in 0..g.views {
        pos.extend(std::iter::repeat_n(0, 2 * special));
        for r in 0..g.rows {
            for c in 0..g.cols {
                pos.extend([r as i32 + 1, c as i32 + 1]);
            }
        }
    }
    pos
}

impl Dinov2 {
    /// Tokens entering block 0 `[S, 1 + R + p, C]` and the normalised patch tokens `[S, p, C]`, from
    /// ImageNet-normalised images.
    fn forward(
        &self,
        b: &mut Batch,
        images: &[f32],
        g: &Grid,
        pos_embed: &[f32],
        (h, w): (usize, usize),
    ) -> Result<(Tensor, Tensor)> {
        let (ps, c, p) = (self.patch_size, self.dim, g.patches());
        // The patches unfolded as (channel, row, column) rows.
        let k = 3 * ps * ps;
        let mut unfolded = vec![0.0f32; g.views * p * k];
        for v in 0..g.views {
            for ch in 0..3 {
                let plane = &images[(v * 3 + ch) * h * w..(v * 3 + ch + 1) * h * w];
                for y in 0..h {
                    for x in 0..w {
                        let patch = (y / ps) * g.cols + x / ps;
                        let at = (v * p + patch) * k + (ch * ps + y % ps) * ps + x % ps;
                        unfolded[at] = plane[y * w + x];
                    }
                }
            }
        }
        let x = Tensor::from_f32(b.ctx(), &[g.views, p, k], &unfolded)?;
        let patches = self.patch.forward(b, &x, Activation::None, None)?;
        let grid_pos = Tensor::from_f32(b.ctx(), &[p, c], &pos_embed[c..])?;
        let patches = binary(b, &patches, &grid_pos, BinaryOp::Add)?;
        // cls (with its position entry) and the registers (without) before the patches.
        let r = self.registers.len() / c;
        let mut head = Vec::with_capacity(g.views * (1 + r) * c);
        for _ in 0..g.views {
            head.extend(self.cls.iter().zip(&pos_embed[..c]).map(|(a, b)| a + b));
            head.extend_from_slice(&self.registers);
        }
        let head = Tensor::from_f32(b.ctx(), &[g.views, 1 + r, c], &head)?;
        let tokens_in = concat_channels(b, &[&head, &patches])?;
        let mut x = tokens_in.clone();
        for block in &self.blocks {
            x = block.forward(b, &x, None)?;
        }
        let x = self.norm.forward(b, &x)?;
        let out = slice_channels(b, &x, 1 + r, 1 + r + p)?;
        Ok((tokens_in, out))
    }
}

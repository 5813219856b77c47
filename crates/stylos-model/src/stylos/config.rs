//! Every dimension and setting of a Stylos model (`STYLOS-MODEL.md` §2, §3, §9.4), resolved from a
//! checkpoint's tensor shapes plus the few settings only `config.json` holds.
use std::collections::BTreeMap;

use super::{Result, StylosError};

/// The largest width, head size or patch size a checkpoint may declare.
const MAX_DIM: usize = 1 << 20;
/// The most blocks a stack (DINOv2, aggregator, style aggregator, camera trunk) may have.
const MAX_BLOCKS: usize = 1024;
/// The most refinement steps the camera head may take (the released model takes 4).
const MAX_CAMERA_ITERATIONS: u64 = 64;

/// Where the style aggregator's CrossBlocks attend (§2.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StyleOrder {
    /// Self-attention over the tokens of all views together.
    Global,
    /// Self-attention within each view.
    Frame,
}

impl StyleOrder {
    /// The state-dict name of the blocks (`global_blocks`, `frame_blocks`).
    pub fn blocks(self) -> &'static str {
        match self {
            StyleOrder::Global => "global_blocks",
            StyleOrder::Frame => "frame_blocks",
        }
    }

    fn parse(s: &str) -> Result<Self> {
        match s {
            "global" => Ok(StyleOrder::Global),
            "frame" => Ok(StyleOrder::Frame),
            other => Err(StylosError::Config(format!(
                "style order `{other}` (known: global, frame)"
            ))),
        }
    }
}

/// How a DPT head normalises the tokens before its projections (§9.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadNorm {
    LayerNorm,
    /// LayerNorm without affine parameters over the channels, eps 1e-5.
    InstanceNorm,
}

/// How a DPT head brings its first two feature maps up to size (§3.3, §9.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadResize {
    /// Transposed convolutions 4×4 / 2×2.
    Deconv,
    /// Bilinear upsampling (align corners) followed by a 3×3 conv.
    Bilinear,
}

/// The DINOv2 patch embedding shared by content and style (§2.3).
#[derive(Clone, Debug, PartialEq)]
pub struct Dinov2Config {
    pub embed_dim: usize,
    pub depth: usize,
    pub num_heads: usize,
    pub mlp_hidden: usize,
    pub num_register_tokens: usize,
    pub patch_size: usize,
    /// Rows of the learned position table: 1 + grid².
    pub pos_embed_len: usize,
}

/// VGGT's alternating frame / global attention (§2.4).
#[derive(Clone, Debug, PartialEq)]
pub struct AggregatorConfig {
    pub embed_dim: usize,
    pub depth: usize,
    pub num_heads: usize,
    pub mlp_hidden: usize,
    pub num_register_tokens: usize,
    pub intermediate_layer_idx: Vec<usize>,
}

/// The style aggregator of CrossBlocks (§2.6).
#[derive(Clone, Debug, PartialEq)]
pub struct StyleConfig {
    pub order: Vec<StyleOrder>,
    pub depth: usize,
    pub num_heads: usize,
    pub mlp_hidden: usize,
    pub num_register_tokens: usize,
    pub intermediate_layer_idx: Vec<usize>,
}

/// The camera head (§3.1).
#[derive(Clone, Debug, PartialEq)]
pub struct CameraHeadConfig {
    pub dim: usize,
    pub trunk_depth: usize,
    pub num_heads: usize,
    pub mlp_hidden: usize,
    pub pose_branch_hidden: usize,
    pub num_iterations: usize,
}

/// One DPT head (§3.3–3.6).
#[derive(Clone, Debug, PartialEq)]
pub struct HeadConfig {
    pub dim_in: usize,
    pub features: usize,
    pub out_channels: [usize; 4],
    pub output_conv1_channels: usize,
    pub mid_channels: usize,
    pub output_dim: usize,
    /// The image shortcut (`input_merger`, geometry head of the "qi" variant).
    pub input_merger: bool,
    pub norm: HeadNorm,
    pub resize: HeadResize,
}

/// A whole Stylos encoder.
#[derive(Clone, Debug, PartialEq)]
pub struct StylosConfig {
    pub dinov2: Dinov2Config,
    pub aggregator: AggregatorConfig,
    pub style: StyleConfig,
    pub camera_head: CameraHeadConfig,
    pub depth_head: HeadConfig,
    pub gaussian_head: HeadConfig,
    pub style_head: HeadConfig,
    /// SH degree of the colour head's output (`3·(L+1)² + 1` channels).
    pub sh_degree: usize,
    pub voxel_size: f32,
}

/// The settings no tensor shape shows, with the released model's defaults (§9.4).
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigOnly {
    pub intermediate_layer_idx: Vec<usize>,
    pub style_intermediate_layer_idx: Vec<usize>,
    pub style_order: Option<Vec<StyleOrder>>,
    pub voxel_size: f32,
    pub camera_iterations: usize,
}

impl Default for ConfigOnly {
    fn default() -> Self {
        Self {
            intermediate_layer_idx: vec![4, 11, 17, 23],
            style_intermediate_layer_idx: vec![2, 5, 8, 11],
            style_order: None,
            voxel_size: 0.002,
            camera_iterations: 4,
        }
    }
}

impl ConfigOnly {
    /// From a `config.json`: the reference cases' layout (`aggregator.intermediate_layer_idx`, ...) or
    /// the official checkpoint's (`encoder_cfg.intermediate_layer_idx`,
    /// `encoder_cfg.style_intermediate_layer_idx`, `encoder_cfg.voxel_size`, `style_aa_order`).
    pub fn from_json(text: &str) -> Result<Self> {
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| StylosError::Config(format!("config.json is not JSON: {e}")))?;
        let mut c = Self::default();
        let at = |path: &[&str]| path.iter().try_fold(&v, |node, k| node.get(k));
        let indices = |node: &serde_json::Value, what: &str| -> Result<Vec<usize>> {
            node.as_array()
                .and_then(|a| a.iter().map(|x| x.as_u64().map(|x| x as usize)).collect())
                .ok_or_else(|| StylosError::Config(format!("{what} must be a list of indices")))
        };
        let first = |paths: &[&[&str]]| paths.iter().find_map(|p| at(p));
        if let Some(n) = first(&[
            &["aggregator", "intermediate_layer_idx"],
            &["encoder_cfg", "intermediate_layer_idx"],
        ]) {
            c.intermediate_layer_idx = indices(n, "intermediate_layer_idx")?;
        }
        if let Some(n) = first(&[
            &["style_aggregator", "intermediate_layer_idx"],
            &["encoder_cfg", "style_intermediate_layer_idx"],
        ]) {
            c.style_intermediate_layer_idx = indices(n, "style_intermediate_layer_idx")?;
        }
        if let Some(n) = first(&[
            &["style_aggregator", "aa_order"],
            &["encoder_cfg", "style_aa_order"],
        ]) {
            let names = n
                .as_array()
                .ok_or_else(|| StylosError::Config("the style order must be a list".into()))?;
            c.style_order = Some(
                names
                    .iter()
                    .map(|x| StyleOrder::parse(x.as_str().unwrap_or("?")))
                    .collect::<Result<_>>()?,
            );
        }
        if let Some(n) = first(&[&["voxel_size"], &["encoder_cfg", "voxel_size"]]) {
            c.voxel_size = n
                .as_f64()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| StylosError::Config("voxel_size must be a positive number".into()))?
                as f32;
        }
        if let Some(n) = at(&["camera_head", "num_iterations"]) {
            c.camera_iterations = n
                .as_u64()
                .filter(|&v| v > 0 && v <= MAX_CAMERA_ITERATIONS)
                .ok_or_else(|| {
                    StylosError::Config(format!(
                        "num_iterations must be between 1 and {MAX_CAMERA_ITERATIONS}"
                    ))
                })? as usize;
        }
        Ok(c)
    }
}

/// Tensor shapes by name, without the `encoder.` prefix.
pub type Shapes = BTreeMap<String, Vec<usize>>;

impl StylosConfig {
    /// The released model (`STYLOS-MODEL.md` §2.1, main-branch geometry head without the image
    /// shortcut): for benchmarks with random weights of the full-size shapes.
    pub fn released() -> Self {
        let head = |dim_in, mid_channels, output_dim| HeadConfig {
            dim_in,
            features: 256,
            out_channels: [256, 512, 1024, 1024],
            output_conv1_channels: 128,
            mid_channels,
            output_dim,
            input_merger: false,
            norm: HeadNorm::LayerNorm,
            resize: HeadResize::Deconv,
        };
        let only = ConfigOnly::default();
        Self {
            dinov2: Dinov2Config {
                embed_dim: 1024,
                depth: 24,
                num_heads: 16,
                mlp_hidden: 4096,
                num_register_tokens: 4,
                patch_size: 14,
                pos_embed_len: 1370,
            },
            aggregator: AggregatorConfig {
                embed_dim: 1024,
                depth: 24,
                num_heads: 16,
                mlp_hidden: 4096,
                num_register_tokens: 4,
                intermediate_layer_idx: only.intermediate_layer_idx.clone(),
            },
            style: StyleConfig {
                order: vec![StyleOrder::Global],
                depth: 12,
                num_heads: 16,
                mlp_hidden: 4096,
                num_register_tokens: 4,
                intermediate_layer_idx: only.style_intermediate_layer_idx.clone(),
            },
            camera_head: CameraHeadConfig {
                dim: 2048,
                trunk_depth: 4,
                num_heads: 16,
                mlp_hidden: 8192,
                pose_branch_hidden: 1024,
                num_iterations: 4,
            },
            depth_head: head(2048, 32, 2),
            gaussian_head: head(2048, 128, 9),
            style_head: head(1024, 128, 4),
            sh_degree: 0,
            voxel_size: only.voxel_size,
        }
    }

    /// The configuration that the tensors `shapes` (names without `encoder.`) describe, completed by
    /// `only`. Dimensions come from shapes (head counts from the qk-norm widths, depths from block
    /// indices, variants from which tensors exist, §9.4); an error names what is missing or odd.
    pub fn resolve(shapes: &Shapes, only: &ConfigOnly) -> Result<Self> {
        let get = |name: &str| -> Result<&[usize]> {
            shapes
                .get(name)
                .map(Vec::as_slice)
                .ok_or_else(|| StylosError::Config(format!("no tensor `encoder.{name}`")))
        };
        // Every width and count is bounded, so that a crafted header cannot make the products
        // below overflow or a loop over blocks run for ever.
        let dim = |name: &str, axis: usize| -> Result<usize> {
            let d = get(name)?.get(axis).copied().ok_or_else(|| {
                StylosError::Config(format!("`encoder.{name}` has no axis {axis}"))
            })?;
            if d > MAX_DIM {
                return Err(StylosError::Config(format!(
                    "`encoder.{name}` axis {axis} is {d} (at most {MAX_DIM})"
                )));
            }
            Ok(d)
        };
        let count = |prefix: &str| -> Result<usize> {
            let n = shapes
                .keys()
                .filter_map(|k| k.strip_prefix(prefix))
                .filter_map(|rest| rest.split('.').next()?.parse::<usize>().ok())
                .map(|i| i.saturating_add(1))
                .max()
                .unwrap_or(0);
            if n > MAX_BLOCKS {
                return Err(StylosError::Config(format!(
                    "`encoder.{prefix}{}`: more than {MAX_BLOCKS} blocks",
                    n - 1
                )));
            }
            Ok(n)
        };
        if shapes
            .keys()
            .any(|k| k.starts_with("style_aggregator.patch_embed."))
        {
            return Err(StylosError::Config(
                "the style aggregator has its own patch embedding (shared_patch_embed false): not \
                 supported"
                    .into(),
            ));
        }
        if shapes
            .keys()
            .any(|k| k.contains(".attn2.") || k.contains(".norm3.") || k.contains(".ls4."))
        {
            return Err(StylosError::Config(
                "CrossBlock2 style blocks (attn2, norm3, ls4): not supported".into(),
            ));
        }
        let c = dim("aggregator.camera_token", 3)?;
        let head_dim = dim("aggregator.frame_blocks.0.attn.q_norm.weight", 0)?;
        if head_dim == 0 || c % head_dim != 0 {
            return Err(StylosError::Config(format!(
                "attention head width {head_dim} does not divide the embedding width {c}"
            )));
        }
        let heads = c / head_dim;
        let cd = dim("aggregator.patch_embed.cls_token", 2)?;
        let dinov2 = Dinov2Config {
            embed_dim: cd,
            depth: count("aggregator.patch_embed.blocks.")?,
            // DINOv2 has no qk-norm to show its head width; the released and the reference models use
            // the aggregator's head count.
            num_heads: heads,
            mlp_hidden: dim("aggregator.patch_embed.blocks.0.mlp.fc1.weight", 0)?,
            num_register_tokens: dim("aggregator.patch_embed.register_tokens", 1)?,
            patch_size: match dim("aggregator.patch_embed.patch_embed.proj.weight", 2)? {
                0 => return Err(StylosError::Config("the patch size is 0".into())),
                p => p,
            },
            pos_embed_len: dim("aggregator.patch_embed.pos_embed", 1)?,
        };
        let depth = count("aggregator.frame_blocks.")?;
        let aggregator = AggregatorConfig {
            embed_dim: c,
            depth,
            num_heads: heads,
            mlp_hidden: dim("aggregator.frame_blocks.0.mlp.fc1.weight", 0)?,
            num_register_tokens: dim("aggregator.register_token", 2)?,
            intermediate_layer_idx: only.intermediate_layer_idx.clone(),
        };
        let mut order = Vec::new();
        for o in [StyleOrder::Global, StyleOrder::Frame] {
            if count(&format!("style_aggregator.{}.", o.blocks()))? > 0 {
                order.push(o);
            }
        }
        if let Some(want) = &only.style_order {
            if want.iter().any(|o| !order.contains(o)) || order.iter().any(|o| !want.contains(o)) {
                return Err(StylosError::Config(format!(
                    "config.json says style order {want:?}, the checkpoint has blocks for {order:?}"
                )));
            }
            order = want.clone();
        }
        let first = *order
            .first()
            .ok_or_else(|| StylosError::Config("no style aggregator blocks".into()))?;
        let blocks = format!("style_aggregator.{}", first.blocks());
        let style = StyleConfig {
            depth: count(&format!("{blocks}."))?,
            num_heads: c / dim(&format!("{blocks}.0.attn.q_norm.weight"), 0)?.max(1),
            mlp_hidden: dim(&format!("{blocks}.0.mlp.fc1.weight"), 0)?,
            num_register_tokens: dim("style_aggregator.register_token", 2)?,
            intermediate_layer_idx: only.style_intermediate_layer_idx.clone(),
            order,
        };
        let dcam = dim("camera_head.embed_pose.weight", 0)?;
        let camera_head = CameraHeadConfig {
            dim: dcam,
            trunk_depth: count("camera_head.trunk.")?,
            num_heads: heads,
            mlp_hidden: dim("camera_head.trunk.0.mlp.fc1.weight", 0)?,
            pose_branch_hidden: dim("camera_head.pose_branch.fc1.weight", 0)?,
            num_iterations: only.camera_iterations,
        };
        let head = |name: &str| -> Result<HeadConfig> {
            let d = |t: &str, axis| dim(&format!("{name}.{t}"), axis);
            let mut out_channels = [0; 4];
            for (i, oc) in out_channels.iter_mut().enumerate() {
                *oc = d(&format!("projects.{i}.weight"), 0)?;
            }
            let has = |t: &str| shapes.contains_key(&format!("{name}.{t}"));
            Ok(HeadConfig {
                dim_in: d("projects.0.weight", 1)?,
                features: d("scratch.layer1_rn.weight", 0)?,
                out_channels,
                output_conv1_channels: d("scratch.output_conv1.weight", 0)?,
                mid_channels: d("scratch.output_conv2.0.weight", 0)?,
                output_dim: d("scratch.output_conv2.2.weight", 0)?,
                input_merger: has("input_merger.0.weight"),
                norm: if has("norm.weight") {
                    HeadNorm::LayerNorm
                } else {
                    HeadNorm::InstanceNorm
                },
                resize: if has("resize_layers.0.conv.weight") {
                    HeadResize::Bilinear
                } else {
                    HeadResize::Deconv
                },
            })
        };
        let style_head = head("style_gaussian_param_head")?;
        let sh_terms = style_head.output_dim.saturating_sub(1) / 3;
        let sh_degree = (0..=4)
            .find(|l| (l + 1) * (l + 1) == sh_terms)
            .ok_or_else(|| {
                StylosError::Config(format!(
                    "the colour head has {} outputs, not 3·(L+1)² + 1 for an SH degree L",
                    style_head.output_dim
                ))
            })?;
        let config = Self {
            dinov2,
            aggregator,
            style,
            camera_head,
            depth_head: head("depth_head")?,
            gaussian_head: head("gaussian_param_head")?,
            style_head,
            sh_degree,
            voxel_size: only.voxel_size,
        };
        config.check()?;
        Ok(config)
    }

    /// Consistency the forward pass relies on.
    fn check(&self) -> Result<()> {
        let a = &self.aggregator;
        let taps_ok =
            |taps: &[usize], depth: usize| !taps.is_empty() && taps.iter().all(|&t| t < depth);
        if self.dinov2.embed_dim != a.embed_dim {
            return Err(StylosError::Config(format!(
                "DINOv2 width {} differs from the aggregator's {}",
                self.dinov2.embed_dim, a.embed_dim
            )));
        }
        if !taps_ok(&a.intermediate_layer_idx, a.depth) {
            return Err(StylosError::Config(format!(
                "aggregator taps {:?} for {} layers",
                a.intermediate_layer_idx, a.depth
            )));
        }
        if !taps_ok(&self.style.intermediate_layer_idx, self.style.depth) {
            return Err(StylosError::Config(format!(
                "style taps {:?} for {} layers",
                self.style.intermediate_layer_idx, self.style.depth
            )));
        }
        if self.style_head.dim_in != a.embed_dim * self.style.order.len() {
            return Err(StylosError::Config(format!(
                "the colour head takes {} channels, not {} (the width times {} style orders)",
                self.style_head.dim_in,
                a.embed_dim * self.style.order.len(),
                self.style.order.len()
            )));
        }
        if self.camera_head.dim != 2 * a.embed_dim || self.depth_head.dim_in != 2 * a.embed_dim {
            return Err(StylosError::Config(format!(
                "the camera and depth heads take {} / {} channels, not twice the aggregator's {}",
                self.camera_head.dim, self.depth_head.dim_in, a.embed_dim
            )));
        }
        Ok(())
    }
}

/// Multiply-adds ×2 of a forward pass, per stage (`STYLOS-MODEL.md` §15.2's formulas).
#[derive(Clone, Copy, Debug, Default)]
pub struct StageFlops {
    /// DINOv2 on the content views and the style image, the aggregator and the style aggregator.
    pub tokens: f64,
    pub camera: f64,
    /// The three DPT heads.
    pub heads: f64,
}

impl StylosConfig {
    /// FLOPs of `views` views of `h × w` and one style image.
    pub fn flops(&self, views: usize, h: usize, w: usize) -> StageFlops {
        let f = |v: usize| v as f64;
        // A pre-norm block over `seqs` sequences of `n` tokens: projections, MLP, attention.
        let block = |n: f64, seqs: f64, c: f64, hidden: f64| {
            seqs * (2.0 * n * (4.0 * c * c + 2.0 * c * hidden) + 4.0 * n * n * c)
        };
        let ps = self.dinov2.patch_size;
        let p = f((h / ps) * (w / ps));
        let c = f(self.aggregator.embed_dim);
        let d = &self.dinov2;
        let dino_tokens = 1.0 + f(d.num_register_tokens) + p;
        let images = f(views + 1);
        let dino = images
            * (f(d.depth) * block(dino_tokens, 1.0, f(d.embed_dim), f(d.mlp_hidden))
                + 2.0 * p * f(3 * ps * ps) * f(d.embed_dim));
        let a = &self.aggregator;
        let tokens = 1.0 + f(a.num_register_tokens) + p;
        let s = f(views);
        let hidden = f(a.mlp_hidden);
        let agg = f(a.depth) * (block(tokens, s, c, hidden) + block(s * tokens, 1.0, c, hidden));
        let st = &self.style;
        let k = f(st.num_register_tokens) + p;
        let cross = |n: f64, seqs: f64| {
            seqs * (2.0 * n * 4.0 * c * c
                + 4.0 * n * n * c
                + 2.0 * n * 2.0 * c * c
                + 2.0 * k * 2.0 * c * c
                + 4.0 * n * k * c
                + 2.0 * n * 2.0 * c * f(st.mlp_hidden))
        };
        let style: f64 = st
            .order
            .iter()
            .map(|o| match o {
                StyleOrder::Global => cross(s * tokens, 1.0),
                StyleOrder::Frame => cross(tokens, s),
            })
            .sum::<f64>()
            * f(st.depth);
        let ch = &self.camera_head;
        let dc = f(ch.dim);
        let camera = f(ch.num_iterations)
            * (f(ch.trunk_depth) * block(s, 1.0, dc, f(ch.mlp_hidden))
                + 2.0 * s * dc * 3.0 * dc
                + 2.0 * s * 9.0 * dc
                + 2.0 * s * (dc * f(ch.pose_branch_hidden) + f(ch.pose_branch_hidden) * 9.0));
        let (gh, gw) = (f(h / ps), f(w / ps));
        let head = |hc: &HeadConfig| -> f64 {
            let fe = f(hc.features);
            let oc = hc.out_channels.map(f);
            // Level sizes in pixels: 4×, 2×, 1×, ½× the patch grid.
            let px = [
                16.0 * gh * gw,
                4.0 * gh * gw,
                gh * gw,
                (gh / 2.0).ceil() * (gw / 2.0).ceil(),
            ];
            let mut total = 0.0;
            for l in 0..4 {
                total += 2.0 * gh * gw * f(hc.dim_in) * oc[l];
                total += match l {
                    0 => 2.0 * gh * gw * oc[0] * oc[0] * 16.0,
                    1 => 2.0 * gh * gw * oc[1] * oc[1] * 4.0,
                    3 => 2.0 * px[3] * 9.0 * oc[3] * oc[3],
                    _ => 0.0,
                };
                total += 2.0 * px[l] * 9.0 * oc[l] * fe;
            }
            // Fusion: residual units (two 3×3 convs each) and 1×1 out convs; refinenet1 ends at 8×.
            let unit = |n: f64| 2.0 * 2.0 * n * 9.0 * fe * fe;
            total += unit(px[3]) + 2.0 * px[2] * fe * fe;
            total += 2.0 * unit(px[2]) + 2.0 * px[1] * fe * fe;
            total += 2.0 * unit(px[1]) + 2.0 * px[0] * fe * fe;
            total += 2.0 * unit(px[0]) + 2.0 * 4.0 * px[0] * fe * fe;
            let c1 = f(hc.output_conv1_channels);
            total += 2.0 * 4.0 * px[0] * 9.0 * fe * c1;
            let full = f(h * w);
            total += 2.0 * full * 9.0 * c1 * f(hc.mid_channels)
                + 2.0 * full * f(hc.mid_channels) * f(hc.output_dim);
            total * s
        };
        StageFlops {
            tokens: dino + agg + style,
            camera,
            heads: head(&self.depth_head) + head(&self.gaussian_head) + head(&self.style_head),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flops_agree_with_the_measured_totals() {
        // §15.2, 4 views of 448² and one style image (measured with PyTorch's flop counter):
        // tokens 2.91 + 0.73 + 2.90 + 4.15 + 2.54, camera 0.007, heads 0.89 + 1.07 + 1.05 TFLOP.
        let f = StylosConfig::released().flops(4, 448, 448);
        let near = |got: f64, want: f64| (got / 1e12 / want - 1.0).abs() < 0.06;
        assert!(near(f.tokens, 13.23), "tokens {:.3e}", f.tokens);
        assert!(near(f.heads, 3.01), "heads {:.3e}", f.heads);
        assert!(f.camera > 1e9 && f.camera < 2e10, "camera {:.3e}", f.camera);
    }
}

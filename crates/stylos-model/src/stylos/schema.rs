//! The tensors a checkpoint of a given configuration must hold (`STYLOS-MODEL.md` §9.4): names
//! (without the `encoder.` prefix), shapes and the dtype the released file stores them in.
use std::collections::BTreeMap;

use super::config::{HeadConfig, HeadNorm, HeadResize, StylosConfig};

/// The storage dtype of the released checkpoint: BF16 for the two transformers (cast in the
/// encoder's constructor), F32 for the heads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReleasedDtype {
    Bf16,
    F32,
}

/// Name → (shape, released dtype).
pub type Schema = BTreeMap<String, (Vec<usize>, ReleasedDtype)>;

struct Builder(Schema);

impl Builder {
    fn put(&mut self, name: String, shape: &[usize]) {
        let dtype = if name.starts_with("aggregator.") || name.starts_with("style_aggregator.") {
            ReleasedDtype::Bf16
        } else {
            ReleasedDtype::F32
        };
        self.0.insert(name, (shape.to_vec(), dtype));
    }
    fn linear(&mut self, name: &str, out: usize, inp: usize) {
        self.put(format!("{name}.weight"), &[out, inp]);
        self.put(format!("{name}.bias"), &[out]);
    }
    fn norm(&mut self, name: &str, c: usize) {
        self.put(format!("{name}.weight"), &[c]);
        self.put(format!("{name}.bias"), &[c]);
    }
    fn conv(&mut self, name: &str, out: usize, inp: usize, k: usize, bias: bool) {
        self.put(format!("{name}.weight"), &[out, inp, k, k]);
        if bias {
            self.put(format!("{name}.bias"), &[out]);
        }
    }
    /// A transformer block: pre-norm self-attention and MLP with LayerScale.
    fn block(&mut self, p: &str, c: usize, hidden: usize, qk_norm: Option<usize>) {
        self.norm(&format!("{p}.norm1"), c);
        self.linear(&format!("{p}.attn.qkv"), 3 * c, c);
        self.linear(&format!("{p}.attn.proj"), c, c);
        if let Some(d) = qk_norm {
            self.norm(&format!("{p}.attn.q_norm"), d);
            self.norm(&format!("{p}.attn.k_norm"), d);
        }
        self.put(format!("{p}.ls1.gamma"), &[c]);
        self.norm(&format!("{p}.norm2"), c);
        self.linear(&format!("{p}.mlp.fc1"), hidden, c);
        self.linear(&format!("{p}.mlp.fc2"), c, hidden);
        self.put(format!("{p}.ls2.gamma"), &[c]);
    }
    /// A CrossBlock: self-attention, cross-attention to the style tokens, MLP (§2.6).
    fn cross_block(&mut self, p: &str, c: usize, hidden: usize, d: usize) {
        self.norm(&format!("{p}.norm1"), c);
        self.linear(&format!("{p}.attn.qkv"), 3 * c, c);
        self.linear(&format!("{p}.attn.proj"), c, c);
        self.norm(&format!("{p}.attn.q_norm"), d);
        self.norm(&format!("{p}.attn.k_norm"), d);
        self.put(format!("{p}.ls1.gamma"), &[c]);
        self.norm(&format!("{p}.qnorm1"), c);
        self.norm(&format!("{p}.kvnorm1"), c);
        self.linear(&format!("{p}.cross_attn.q_proj"), c, c);
        self.linear(&format!("{p}.cross_attn.kv_proj"), 2 * c, c);
        self.norm(&format!("{p}.cross_attn.q_norm"), d);
        self.norm(&format!("{p}.cross_attn.k_norm"), d);
        self.linear(&format!("{p}.cross_attn.proj"), c, c);
        self.put(format!("{p}.ls2.gamma"), &[c]);
        self.norm(&format!("{p}.norm2"), c);
        self.linear(&format!("{p}.mlp.fc1"), hidden, c);
        self.linear(&format!("{p}.mlp.fc2"), c, hidden);
        self.put(format!("{p}.ls3.gamma"), &[c]);
    }
    /// A DPT head (§3.3): projections, resizes, the scratch refinement and the output convs.
    fn dpt(&mut self, p: &str, h: &HeadConfig) {
        let (f, oc) = (h.features, h.out_channels);
        if h.norm == HeadNorm::LayerNorm {
            self.norm(&format!("{p}.norm"), h.dim_in);
        }
        for (i, &c) in oc.iter().enumerate() {
            self.conv(&format!("{p}.projects.{i}"), c, h.dim_in, 1, true);
        }
        match h.resize {
            HeadResize::Deconv => {
                // ConvTranspose2d weights are [in, out, kh, kw].
                self.conv(&format!("{p}.resize_layers.0"), oc[0], oc[0], 4, true);
                self.conv(&format!("{p}.resize_layers.1"), oc[1], oc[1], 2, true);
            }
            HeadResize::Bilinear => {
                self.conv(&format!("{p}.resize_layers.0.conv"), oc[0], oc[0], 3, true);
                self.conv(&format!("{p}.resize_layers.1.conv"), oc[1], oc[1], 3, true);
            }
        }
        self.conv(&format!("{p}.resize_layers.3"), oc[3], oc[3], 3, true);
        for (i, &c) in oc.iter().enumerate() {
            self.conv(&format!("{p}.scratch.layer{}_rn", i + 1), f, c, 3, false);
        }
        for r in 1..=4 {
            let rn = format!("{p}.scratch.refinenet{r}");
            self.conv(&format!("{rn}.out_conv"), f, f, 1, true);
            // The deepest fusion block has no skip input, hence no first residual unit.
            let units: &[usize] = if r == 4 { &[2] } else { &[1, 2] };
            for u in units {
                for k in 1..=2 {
                    self.conv(&format!("{rn}.resConfUnit{u}.conv{k}"), f, f, 3, true);
                }
            }
        }
        let c1 = h.output_conv1_channels;
        self.conv(&format!("{p}.scratch.output_conv1"), c1, f, 3, true);
        self.conv(
            &format!("{p}.scratch.output_conv2.0"),
            h.mid_channels,
            c1,
            3,
            true,
        );
        self.conv(
            &format!("{p}.scratch.output_conv2.2"),
            h.output_dim,
            h.mid_channels,
            1,
            true,
        );
        if h.input_merger {
            self.conv(&format!("{p}.input_merger.0"), c1, 3, 7, true);
            self.conv(&format!("{p}.input_merger.2"), c1, c1, 3, true);
        }
    }
}

/// Every tensor of a checkpoint of `cfg`.
pub fn schema(cfg: &StylosConfig) -> Schema {
    let mut b = Builder(Schema::new());
    let (d, a) = (&cfg.dinov2, &cfg.aggregator);
    let c = a.embed_dim;
    let head_dim = c / a.num_heads.max(1);
    // DINOv2 (§2.3).
    let pe = "aggregator.patch_embed";
    b.put(format!("{pe}.cls_token"), &[1, 1, d.embed_dim]);
    b.put(
        format!("{pe}.pos_embed"),
        &[1, d.pos_embed_len, d.embed_dim],
    );
    b.put(
        format!("{pe}.register_tokens"),
        &[1, d.num_register_tokens, d.embed_dim],
    );
    b.put(format!("{pe}.mask_token"), &[1, d.embed_dim]);
    b.conv(
        &format!("{pe}.patch_embed.proj"),
        d.embed_dim,
        3,
        d.patch_size,
        true,
    );
    for i in 0..d.depth {
        b.block(&format!("{pe}.blocks.{i}"), d.embed_dim, d.mlp_hidden, None);
    }
    b.norm(&format!("{pe}.norm"), d.embed_dim);
    // Aggregator (§2.4).
    b.put("aggregator.camera_token".into(), &[1, 2, 1, c]);
    b.put(
        "aggregator.register_token".into(),
        &[1, 2, a.num_register_tokens, c],
    );
    for kind in ["frame_blocks", "global_blocks"] {
        for i in 0..a.depth {
            b.block(
                &format!("aggregator.{kind}.{i}"),
                c,
                a.mlp_hidden,
                Some(head_dim),
            );
        }
    }
    // Style aggregator (§2.6).
    let s = &cfg.style;
    b.put(
        "style_aggregator.register_token".into(),
        &[1, 1, s.num_register_tokens, c],
    );
    let style_head_dim = c / s.num_heads.max(1);
    for o in &s.order {
        for i in 0..s.depth {
            b.cross_block(
                &format!("style_aggregator.{}.{i}", o.blocks()),
                c,
                s.mlp_hidden,
                style_head_dim,
            );
        }
    }
    // Camera head (§3.1).
    let ch = &cfg.camera_head;
    let dc = ch.dim;
    b.put("camera_head.empty_pose_tokens".into(), &[1, 1, 9]);
    b.linear("camera_head.embed_pose", dc, 9);
    b.linear("camera_head.poseLN_modulation.1", 3 * dc, dc);
    b.norm("camera_head.token_norm", dc);
    b.norm("camera_head.trunk_norm", dc);
    b.linear("camera_head.pose_branch.fc1", ch.pose_branch_hidden, dc);
    b.linear("camera_head.pose_branch.fc2", 9, ch.pose_branch_hidden);
    for i in 0..ch.trunk_depth {
        b.block(&format!("camera_head.trunk.{i}"), dc, ch.mlp_hidden, None);
    }
    // DPT heads (§3.3–3.6).
    b.dpt("depth_head", &cfg.depth_head);
    b.dpt("gaussian_param_head", &cfg.gaussian_head);
    b.dpt("style_gaussian_param_head", &cfg.style_head);
    b.0
}

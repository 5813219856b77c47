//! The style predictor: MobileNetV2 1.0 (stem, 17 inverted-residual blocks, 1×1 head to 1280), global
//! average pooling and a 1280 → 100 bottleneck. All padding is zero padding; stride-2 layers pad only
//! the bottom and right by one pixel (TensorFlow "SAME" on even sizes).
use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, Padding, conv2d_map};
use stylos_nn::feature_map::FeatureMap;
use stylos_nn::instance_norm::{ChannelAffine, channel_affine_map};
use stylos_nn::linear::{LinearOptions, linear};
use stylos_nn::weights::WeightFile;

use super::weights::{EMBEDDED_PREDICTOR, Layers, embedded};
use super::{EMBEDDING_DIM, Result, STYLE_SIZE, StyleError};

/// One conv with its bias.
struct Conv {
    w: Tensor,
    b: Tensor,
}

struct Block {
    expand: Option<Conv>,
    dw: Conv,
    project: Conv,
    channels: usize,
    stride: usize,
    residual: bool,
}

/// MobileNetV2 style predictor: `[N, 3, 256, 256]` in `[0, 1]` → `[N, 100]`.
pub struct StylePredictor {
    stem: Conv,
    blocks: Vec<Block>,
    head: Conv,
    bottleneck: Tensor,
}

/// (expansion t, output channels c, repeats n, first stride s) of MobileNetV2.
const STAGES: [(usize, usize, usize, usize); 7] = [
    (1, 16, 1, 1),
    (6, 24, 2, 2),
    (6, 32, 3, 2),
    (6, 64, 4, 2),
    (6, 96, 3, 1),
    (6, 160, 3, 2),
    (6, 320, 1, 1),
];

/// A layer whose activations [`StylePredictor::features`] returns.
#[derive(Clone, Copy, Debug)]
pub struct FeatureLayer {
    /// The trace name (`stem_relu6`, `block{k}_out`).
    pub name: &'static str,
    /// The inverted-residual block it ends (`None` for the stem).
    pub block: Option<usize>,
    pub channels: usize,
    /// Its downsampling factor against the input.
    pub stride: usize,
}

/// The five feature layers of the style losses: the last activation at each resolution.
pub const FEATURE_LAYERS: [FeatureLayer; 5] = [
    FeatureLayer {
        name: "stem_relu6",
        block: None,
        channels: 32,
        stride: 2,
    },
    FeatureLayer {
        name: "block2_out",
        block: Some(2),
        channels: 24,
        stride: 4,
    },
    FeatureLayer {
        name: "block5_out",
        block: Some(5),
        channels: 32,
        stride: 8,
    },
    FeatureLayer {
        name: "block12_out",
        block: Some(12),
        channels: 96,
        stride: 16,
    },
    FeatureLayer {
        name: "block15_out",
        block: Some(15),
        channels: 160,
        stride: 32,
    },
];

fn padding(stride: usize) -> Padding {
    if stride == 2 {
        Padding::new(0, 1, 0, 1)
    } else {
        Padding::uniform(1)
    }
}

impl StylePredictor {
    /// The predictor with the weights embedded in the binary.
    pub fn embedded(ctx: &GpuContext) -> Result<Self> {
        Self::load(
            ctx,
            &embedded("style_predict.safetensors", EMBEDDED_PREDICTOR)?,
        )
    }

    /// From a converted weights file (`predict.*` tensors, see `assets/models/README.md`).
    pub fn load(ctx: &GpuContext, file: &WeightFile) -> Result<Self> {
        let l = Layers { file, ctx };
        let conv = |name: &str, hwio: [usize; 4]| -> Result<Conv> {
            Ok(Conv {
                w: l.conv(name, hwio)?,
                b: l.bias(name, hwio[3])?,
            })
        };
        let stem = conv("predict.stem", [3, 3, 3, 32])?;
        let mut blocks = Vec::new();
        let mut cin = 32;
        for (t, c, n, s) in STAGES {
            for r in 0..n {
                let k = blocks.len();
                let cexp = t * cin;
                let stride = if r == 0 { s } else { 1 };
                blocks.push(Block {
                    expand: (t != 1)
                        .then(|| conv(&format!("predict.b{k}.expand"), [1, 1, cin, cexp]))
                        .transpose()?,
                    dw: conv(&format!("predict.b{k}.dw"), [3, 3, 1, cexp])?,
                    project: conv(&format!("predict.b{k}.project"), [1, 1, cexp, c])?,
                    channels: cexp,
                    stride,
                    residual: stride == 1 && cin == c,
                });
                cin = c;
            }
        }
        Ok(Self {
            stem,
            blocks,
            head: conv("predict.head", [1, 1, 320, 1280])?,
            bottleneck: l.matrix("predict.bottleneck", 1280, EMBEDDING_DIM)?,
        })
    }

    /// Records the embedding of `images` `[N, 3, 256, 256]`; the result is `[N, 100]`. With `trace`,
    /// named intermediates are kept there (`stem_relu6`, `block{k}_out`, `head_relu6`, `pooled`).
    pub fn record(
        &self,
        b: &mut Batch,
        images: &Tensor,
        mut trace: Option<&mut Vec<(String, Tensor)>>,
    ) -> Result<Tensor> {
        let s = images.shape();
        if s.len() != 4 || s[1] != 3 || s[2] != STYLE_SIZE || s[3] != STYLE_SIZE {
            return Err(StyleError::Input(format!(
                "the style predictor takes [N, 3, {STYLE_SIZE}, {STYLE_SIZE}] images, got {s:?}"
            )));
        }
        let tracing = trace.is_some();
        let mut keep = |name: &str, t: Tensor| {
            if let Some(v) = trace.as_deref_mut() {
                v.push((name.to_string(), t));
            }
        };
        let x = self.trunk(b, images, self.blocks.len(), &|_| tracing, &mut keep)?;
        let pointwise = |act| Conv2dOptions::new(1, 0).with_activation(act);
        let x = conv2d_map(
            b,
            &x,
            None,
            &self.head.w,
            Some(&self.head.b),
            &pointwise(Activation::Relu6),
        )?
        .to_tensor(b)?;
        if tracing {
            keep("head_relu6", x.clone());
        }
        // Global average pooling as a product with 1/(h·w): one small GEMM instead of a reduction
        // workgroup per channel.
        let &[n, c, h, w] = x.shape() else {
            unreachable!("conv2d returns NCHW")
        };
        let planes = x.reshape(&[n * c, h * w])?;
        let average = Tensor::from_f32(b.ctx(), &[1, h * w], &vec![1.0 / (h * w) as f32; h * w])?;
        let pooled = linear(b, &planes, &average, LinearOptions::default())?.reshape(&[n, c])?;
        if tracing {
            keep("pooled", pooled.clone());
        }
        let v = linear(b, &pooled, &self.bottleneck, LinearOptions::default())?;
        Ok(v.reshape(&[n, EMBEDDING_DIM])?)
    }

    /// Records the MobileNetV2 activations of `images` `[N, 3, H, W]` (values in `[0, 1]`, sides
    /// multiples of 32) at [`FEATURE_LAYERS`]: the last output at each resolution (1/2 … 1/32), the
    /// counterparts of the VGG layers style losses use. Returns one `[N, C, H/s, W/s]` per layer.
    pub fn features(&self, b: &mut Batch, images: &Tensor) -> Result<Vec<Tensor>> {
        let s = images.shape();
        if s.len() != 4
            || s[1] != 3
            || s[2] == 0
            || s[3] == 0
            || !s[2].is_multiple_of(32)
            || !s[3].is_multiple_of(32)
        {
            return Err(StyleError::Input(format!(
                "style features take [N, 3, H, W] images with H and W multiples of 32, got {s:?}"
            )));
        }
        let mut taps = Vec::new();
        let deepest = FEATURE_LAYERS
            .iter()
            .filter_map(|l| l.block)
            .max()
            .unwrap_or(0);
        let wanted = |name: &str| FEATURE_LAYERS.iter().any(|l| l.name == name);
        self.trunk(b, images, deepest + 1, &wanted, &mut |_, t| taps.push(t))?;
        Ok(taps)
    }

    /// Stem and the first `blocks` inverted-residual blocks; `keep` gets the outputs whose names
    /// (`stem_relu6`, `block{k}_out`) `wanted` picks, in buffers. On CPU adapters the activations
    /// stay in feature-map textures from one conv to the next.
    fn trunk(
        &self,
        b: &mut Batch,
        images: &Tensor,
        blocks: usize,
        wanted: &dyn Fn(&str) -> bool,
        keep: &mut dyn FnMut(&str, Tensor),
    ) -> Result<FeatureMap> {
        let relu6 = Activation::Relu6;
        let pointwise = |act| Conv2dOptions::new(1, 0).with_activation(act);
        let mut keep_map = |b: &mut Batch, name: &str, x: &FeatureMap| -> Result<()> {
            if wanted(name) {
                keep(name, x.to_tensor(b)?);
            }
            Ok(())
        };
        let mut stem = Conv2dOptions::new(2, 0).with_activation(relu6);
        stem.padding = padding(2);
        let images = FeatureMap::Buffer(images.clone());
        let mut x = conv2d_map(b, &images, None, &self.stem.w, Some(&self.stem.b), &stem)?;
        keep_map(b, "stem_relu6", &x)?;
        for (k, blk) in self.blocks.iter().take(blocks).enumerate() {
            let input = x.clone();
            if let Some(e) = &blk.expand {
                x = conv2d_map(b, &x, None, &e.w, Some(&e.b), &pointwise(relu6))?;
            }
            let mut dw = Conv2dOptions::new(blk.stride, 0)
                .with_groups(blk.channels)
                .with_activation(relu6);
            dw.padding = padding(blk.stride);
            x = conv2d_map(b, &x, None, &blk.dw.w, Some(&blk.dw.b), &dw)?;
            x = conv2d_map(
                b,
                &x,
                None,
                &blk.project.w,
                Some(&blk.project.b),
                &pointwise(Activation::None),
            )?;
            if blk.residual {
                x = channel_affine_map(b, &x, &ChannelAffine::default(), Some(&input))?;
            }
            keep_map(b, &format!("block{k}_out"), &x)?;
        }
        Ok(x)
    }

    /// The embedding of one style image (centre square crop, resized to 256²). Blocking readback
    /// (native only; in the browser, record and read the tensor asynchronously).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn embed(
        &self,
        ctx: &GpuContext,
        image: &super::RgbImage,
    ) -> Result<super::StyleEmbedding> {
        self.embed_planar(ctx, &image.style_input())
    }

    /// The embedding of an already prepared `[1, 3, 256, 256]` input in `[0, 1]` (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn embed_planar(&self, ctx: &GpuContext, input: &[f32]) -> Result<super::StyleEmbedding> {
        pollster::block_on(self.embed_planar_async(ctx, input))
    }

    /// [`embed`](Self::embed), awaiting the readback (works in the browser).
    pub async fn embed_async(
        &self,
        ctx: &GpuContext,
        image: &super::RgbImage,
    ) -> Result<super::StyleEmbedding> {
        self.embed_planar_async(ctx, &image.style_input()).await
    }

    /// [`embed_planar`](Self::embed_planar), awaiting the readback.
    pub async fn embed_planar_async(
        &self,
        ctx: &GpuContext,
        input: &[f32],
    ) -> Result<super::StyleEmbedding> {
        let x = Tensor::from_f32(ctx, &[1, 3, STYLE_SIZE, STYLE_SIZE], input)?;
        let mut b = Batch::new(ctx);
        let v = self.record(&mut b, &x, None)?;
        b.submit()?;
        let values = ctx.read_all_async(&[&v]).await?.remove(0);
        super::StyleEmbedding::new(values)
    }
}

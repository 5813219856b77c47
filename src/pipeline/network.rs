//! The paper's network end to end: unposed photos and one style image → cameras, depth and a
//! stylized Gaussian scene in one forward pass (`STYLOS-MODEL.md` §14): the token stages, the camera
//! head, the three DPT heads (view by view), unprojection, GPU voxel fusion of the raw features
//! and the Gaussian adapter. Weights come from a checkpoint folder (`config.json` +
//! `model.safetensors`), checked tensor by tensor before anything runs.
use std::path::Path;

use stylos_gpu::{Batch, GpuContext, Tensor};
use stylos_model::stylos::blocks::Loader;
use stylos_model::stylos::camera::{CameraHead, PredictedCamera};
use stylos_model::stylos::checkpoint::PREFIX;
use stylos_model::stylos::dpt::DptHead;
use stylos_model::stylos::encoder::TokenStages;
use stylos_model::stylos::gaussians::{AdapterParams, FEATURES, PixelBuffers, adapt};
use stylos_model::stylos::{CheckpointInfo, StylosConfig, StylosError};
use stylos_nn::weights::WeightFile;
use stylos_scene::{ContentView, Rgb8};
use stylos_splat::camera::{Camera, Intrinsics};
use stylos_splat::fusion::fuse;
use stylos_splat::scene::GaussianScene;

use super::{PipelineError, Result};

/// A loaded Stylos checkpoint.
pub struct StylosNetwork {
    pub config: StylosConfig,
    stages: TokenStages,
    camera: CameraHead,
    depth: DptHead,
    geometry: DptHead,
    colour: DptHead,
    /// Bytes of the weights as stored.
    pub weight_bytes: u64,
}

/// What one forward pass gives.
pub struct NetworkOutput {
    pub scene: GaussianScene,
    /// The predicted cameras of the content views, and each view with its predicted depth.
    pub views: Vec<ContentView>,
    /// Pixels before fusion.
    pub points: usize,
    /// Wall time of each stage (tokens, camera, heads, fusion), ms.
    pub stage_ms: Vec<(&'static str, f64)>,
}

fn model_err(e: StylosError) -> PipelineError {
    PipelineError::Input(e.to_string())
}

impl StylosNetwork {
    /// Opens and checks the checkpoint folder `dir`, then loads every weight.
    pub fn open(ctx: &GpuContext, dir: &Path) -> Result<Self> {
        let info = CheckpointInfo::open(dir).map_err(model_err)?;
        let file =
            WeightFile::open(&info.table.path).map_err(|e| PipelineError::Input(e.to_string()))?;
        Self::from_weights(ctx, &info.config, &file)
    }

    /// From weights already checked against `config` (for example random ones of the full-size
    /// shapes, for benchmarks).
    pub fn from_weights(
        ctx: &GpuContext,
        config: &StylosConfig,
        file: &WeightFile,
    ) -> Result<Self> {
        let l = Loader {
            ctx,
            file,
            prefix: PREFIX,
        };
        let c = config;
        let weight_bytes = file
            .names()
            .iter()
            .filter_map(|n| file.info(n))
            .map(|(d, s)| (d.bitsize() * s.iter().product::<usize>() / 8) as u64)
            .sum();
        Ok(Self {
            stages: TokenStages::load(ctx, c, file).map_err(model_err)?,
            camera: CameraHead::load(&l, &c.camera_head).map_err(model_err)?,
            depth: DptHead::load(&l, "depth_head", &c.depth_head).map_err(model_err)?,
            geometry: DptHead::load(&l, "gaussian_param_head", &c.gaussian_head)
                .map_err(model_err)?,
            colour: DptHead::load(&l, "style_gaussian_param_head", &c.style_head)
                .map_err(model_err)?,
            config: c.clone(),
            weight_bytes,
        })
    }

    /// A rough upper bound of the activations of a forward pass over `views` of `w × h` (the DPT
    /// heads run view by view): the widest per-view map of each stage, in bytes.
    pub fn activation_bytes(&self, views: usize, (w, h): (usize, usize)) -> u64 {
        let c = self.config.aggregator.embed_dim as u64;
        let p = (w / 14 * (h / 14) + 5) as u64;
        let taps = (self.config.aggregator.intermediate_layer_idx.len() + 1) as u64;
        let tokens = views as u64 * p * c * 4 * (2 * taps + 12);
        let head = (self.config.depth_head.features as u64) * (w * h) as u64 / 4 * 4 * 8;
        tokens + head
    }

    /// A clear error when a pass over `views` of `w × h` needs a buffer the adapter cannot bind:
    /// the aggregator taps `[S, P, 2C]` (all views at once) or a head's widest full-size map (one view).
    pub fn check_fits(&self, ctx: &GpuContext, views: usize, (w, h): (usize, usize)) -> Result<()> {
        let limit = ctx.max_binding_bytes();
        let c = self.config.aggregator.embed_dim;
        let p = (w / 14) * (h / 14) + 5;
        let taps = (views * p * 2 * c * 4) as u64;
        let heads = [
            &self.config.depth_head,
            &self.config.gaussian_head,
            &self.config.style_head,
        ];
        let widest = heads
            .iter()
            .map(|hc| hc.output_conv1_channels.max(hc.mid_channels))
            .max()
            .unwrap_or(0);
        let map = (widest * w * h * 4) as u64;
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        if taps > limit {
            return Err(PipelineError::Input(format!(
                "{views} views of {w}x{h} need {:.0} MiB for the aggregator's tokens in one buffer; \
                 this adapter binds at most {:.0} MiB (use at most {} views)",
                mib(taps),
                mib(limit),
                (limit / (p * 2 * c * 4) as u64).max(1)
            )));
        }
        if map > limit {
            return Err(PipelineError::Input(format!(
                "views of {w}x{h} need {:.0} MiB for a head's full-size map; this adapter binds at \
                 most {:.0} MiB (use smaller photos)",
                mib(map),
                mib(limit)
            )));
        }
        Ok(())
    }

    /// One forward pass: content views (RGB only, all one size with sides multiples of 14) and a
    /// style image of the same size.
    pub fn run(&self, ctx: &GpuContext, content: &[Rgb8], style: &Rgb8) -> Result<NetworkOutput> {
        self.run_mix(ctx, content, &[(style, 1.0)])
    }

    /// [`run`](Self::run) with a weighted mix of style images (weights summing to 1), blended in
    /// the style tokens: two styles for a blend, a content view among them for less strength.
    pub fn run_mix(
        &self,
        ctx: &GpuContext,
        content: &[Rgb8],
        styles: &[(&Rgb8, f32)],
    ) -> Result<NetworkOutput> {
        let first = content
            .first()
            .ok_or_else(|| PipelineError::Input("no content views".into()))?;
        let (w, h) = (first.width as usize, first.height as usize);
        if content
            .iter()
            .chain(styles.iter().map(|s| s.0))
            .any(|v| (v.width, v.height) != (first.width, first.height))
        {
            return Err(PipelineError::Input(
                "the content views and the style image must all have one size".into(),
            ));
        }
        let s = content.len();
        self.check_fits(ctx, s, (w, h))?;
        let planar: Vec<f32> = content.iter().flat_map(|v| v.planar()).collect();
        let style_planar: Vec<Vec<f32>> = styles.iter().map(|s| s.0.planar()).collect();
        let mix: Vec<(&[f32], f32)> = style_planar
            .iter()
            .zip(styles)
            .map(|(p, s)| (p.as_slice(), s.1))
            .collect();
        let mut stage_ms = Vec::new();
        let mut clock = std::time::Instant::now();
        let mut lap = |name: &'static str, stage_ms: &mut Vec<(&'static str, f64)>| {
            stage_ms.push((name, clock.elapsed().as_secs_f64() * 1e3));
            clock = std::time::Instant::now();
        };
        let mut b = Batch::new(ctx);
        let tokens = self
            .stages
            .forward_mix(&mut b, &planar, s, (h, w), &mix)
            .map_err(model_err)?;
        b.submit()?;
        // Waiting on the last style tap ends the token stages.
        if let Some(t) = tokens.style_taps.last() {
            t.to_f32_vec(ctx)?;
        }
        lap("tokens", &mut stage_ms);
        let mut b = Batch::new(ctx);
        let last = tokens
            .taps
            .last()
            .ok_or_else(|| PipelineError::Input("the aggregator gave no taps".into()))?;
        let poses = self.camera.forward(&mut b, last).map_err(model_err)?;
        let pose = poses
            .activated
            .last()
            .ok_or_else(|| PipelineError::Input("the camera head ran no iteration".into()))?
            .clone();
        b.submit()?;
        let enc = pose.to_f32_vec(ctx)?;
        lap("camera", &mut stage_ms);
        let cams: Vec<PredictedCamera> = enc
            .chunks(9)
            .map(|e| PredictedCamera::from_pose(e, w, h))
            .collect();
        // The heads view by view: their full-resolution maps are the largest activations.
        let grid = (h / 14, w / 14);
        let normed = &tokens.content_normalized;
        let px = PixelBuffers::new(ctx, s, (h, w)).map_err(model_err)?;
        for v in 0..s {
            let mut b = Batch::new(ctx);
            let pick = |b: &mut Batch, taps: &[Tensor]| -> Result<Vec<Tensor>> {
                taps.iter()
                    .map(|t| {
                        Ok(stylos_nn::channels::slice_channels(
                            b,
                            &t.reshape(&[1, s, t.numel() / s])?,
                            v,
                            v + 1,
                        )?
                        .reshape(&[1, t.shape()[1], t.shape()[2]])?)
                    })
                    .collect()
            };
            let taps = pick(&mut b, &tokens.taps)?;
            let style_taps = pick(&mut b, &tokens.style_taps)?;
            let plane = 3 * h * w;
            let image = Tensor::from_f32(ctx, &[1, 3, h, w], &normed[v * plane..(v + 1) * plane])?;
            let d = self
                .depth
                .forward(&mut b, &taps, grid, &image)
                .map_err(model_err)?;
            let g = self
                .geometry
                .forward(&mut b, &taps, grid, &image)
                .map_err(model_err)?;
            let c = self
                .colour
                .forward(&mut b, &style_taps, grid, &image)
                .map_err(model_err)?;
            // Depth, world points and raw features of the view, written in place for fusion.
            px.record_view(&mut b, v, [&d.raw, &g.raw, &c.raw], &cams[v])
                .map_err(model_err)?;
            b.submit()?;
        }
        // The heads' GPU work ends before the clock stops, so that fusion is timed on its own.
        ctx.wait_idle()?;
        lap("heads", &mut stage_ms);
        let n = s * h * w;
        let fused = fuse(
            ctx,
            &px.points,
            &px.conf,
            &[&px.geo_feats, &px.colour_feats],
            self.config.voxel_size,
        )?;
        let got = ctx.read_all(&[
            &fused.means,
            &fused.features[0],
            &fused.features[1],
            &px.depth,
        ])?;
        let means: Vec<[f32; 3]> = got[0].chunks(3).map(|m| [m[0], m[1], m[2]]).collect();
        let feats: Vec<f32> = got[1]
            .chunks(8)
            .zip(got[2].chunks(3))
            .flat_map(|(a, b)| a.iter().chain(b).copied())
            .collect();
        debug_assert_eq!(feats.len(), means.len() * FEATURES);
        let depth = &got[3];
        let g = adapt(&means, &feats, &AdapterParams::default());
        let scene = GaussianScene {
            means: g.means,
            scales: g.scales,
            rotations: g
                .rotations_xyzw
                .iter()
                .map(|&[x, y, z, w]| [w, x, y, z])
                .collect(),
            opacities: g.opacities,
            sh_degree: 0,
            sh: g.harmonics,
        };
        scene.validate()?;
        lap("fusion", &mut stage_ms);
        let plane = h * w;
        let views = content
            .iter()
            .zip(&cams)
            .enumerate()
            .map(|(v, (rgb, cam))| {
                let k = Intrinsics {
                    fx: cam.k[0][0],
                    fy: cam.k[1][1],
                    cx: cam.k[0][2],
                    cy: cam.k[1][2],
                    width: w as u32,
                    height: h as u32,
                };
                let r = [0, 1, 2].map(|i| [cam.w2c[i][0], cam.w2c[i][1], cam.w2c[i][2]]);
                let t = [0, 1, 2].map(|i| cam.w2c[i][3]);
                ContentView {
                    rgb: rgb.clone(),
                    depth: Some(depth[v * plane..(v + 1) * plane].to_vec()),
                    camera: Some(Camera::from_rotation_translation(k, r, t)),
                }
            })
            .collect();
        Ok(NetworkOutput {
            scene,
            views,
            points: n,
            stage_ms,
        })
    }
}

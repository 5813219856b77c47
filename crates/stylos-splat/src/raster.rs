//! The tile rasterizer: gsplat's classic forward model in WGSL (see `shaders/splat/`).
//!
//! project → exclusive scan of tile counts → (tile, depth) keys → stable radix sort → tile ranges →
//! per-tile compositing. Every count stays on the GPU; the intersection buffers have a capacity that
//! grows when a frame reports more intersections than fit (checked when the frame is read back).
use stylos_gpu::{Batch, DType, GpuError, Grid, Result, Tensor};

use crate::sort::radix_sort;

/// A pinhole camera for rendering. `world_to_camera` holds the rows of `[R | t]` in the OpenCV
/// convention (x right, y down, z forward): `p_cam = R·p_world + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterCamera {
    pub world_to_camera: [[f32; 4]; 3],
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub width: u32,
    pub height: u32,
    pub near: f32,
    pub far: f32,
}

impl RasterCamera {
    /// The camera centre in world space, `−Rᵀ·t`.
    pub fn center(&self) -> [f32; 3] {
        let m = &self.world_to_camera;
        let mut c = [0.0; 3];
        for (i, ci) in c.iter_mut().enumerate() {
            *ci = -(m[0][i] * m[0][3] + m[1][i] * m[1][3] + m[2][i] * m[2][3]);
        }
        c
    }

    // Negated comparisons on purpose: NaN must fail them.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn validate(&self) -> Result<()> {
        let finite = self
            .world_to_camera
            .iter()
            .flatten()
            .chain([&self.fx, &self.fy, &self.cx, &self.cy])
            .all(|v| v.is_finite());
        if !finite
            || self.fx <= 0.0
            || self.fy <= 0.0
            || self.width == 0
            || self.height == 0
            || !(self.near < self.far)
        {
            return Err(GpuError::Shape(format!("invalid camera: {self:?}")));
        }
        Ok(())
    }
}

/// Quaternion component order of a rotation tensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QuatOrder {
    /// w, x, y, z (3DGS PLY and gsplat).
    #[default]
    Wxyz,
    /// x, y, z, w (the Stylos network's output).
    Xyzw,
}

/// How each Gaussian's 3D covariance is given.
#[derive(Clone, Copy, Debug)]
pub enum Shape<'a> {
    /// Linear scales `[N, 3]` and quaternions `[N, 4]` (normalised in the kernel).
    ScaleRotation {
        scales: &'a Tensor,
        rotations: &'a Tensor,
        order: QuatOrder,
    },
    /// Symmetric covariances `[N, 6]` as (xx, xy, xz, yy, yz, zz).
    Covariance(&'a Tensor),
}

/// Gaussians to render: means `[N, 3]`, linear opacities `[N]`, SH `[N, (degree+1)², 3]`.
#[derive(Clone, Copy, Debug)]
pub struct Splats<'a> {
    pub means: &'a Tensor,
    pub shape: Shape<'a>,
    pub opacities: &'a Tensor,
    pub sh: &'a Tensor,
    pub sh_degree: u32,
}

impl Splats<'_> {
    pub fn len(&self) -> usize {
        self.opacities.numel()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn validate(&self) -> Result<()> {
        let n = self.len();
        let k = ((self.sh_degree + 1) * (self.sh_degree + 1)) as usize;
        let mut checks: Vec<(&Tensor, Vec<usize>, &str)> = vec![
            (self.means, vec![n, 3], "means"),
            (self.sh, vec![n, k, 3], "SH coefficients"),
        ];
        match self.shape {
            Shape::ScaleRotation {
                scales, rotations, ..
            } => {
                checks.push((scales, vec![n, 3], "scales"));
                checks.push((rotations, vec![n, 4], "rotations"));
            }
            Shape::Covariance(c) => checks.push((c, vec![n, 6], "covariances")),
        }
        if self.sh_degree > 3 {
            return Err(GpuError::Shape(format!(
                "SH degree {} (at most 3)",
                self.sh_degree
            )));
        }
        for (t, shape, what) in checks {
            if t.shape() != shape.as_slice() || t.dtype() != DType::F32 {
                return Err(GpuError::Shape(format!(
                    "{what}: {:?} {:?}, expected f32 {shape:?}",
                    t.shape(),
                    t.dtype()
                )));
            }
        }
        Ok(())
    }
}

/// A rendered frame on the GPU: premultiplied RGB over the background with alpha `[H, W, 4]`,
/// expected depth `Σ zᵢαᵢTᵢ` `[H, W]`, and `sizes = [intersections used, intersections needed]`.
pub struct Frame {
    pub rgba: Tensor,
    pub depth: Tensor,
    pub sizes: Tensor,
    /// Intersections the buffers held; when `sizes[1]` exceeds it the frame is incomplete and the
    /// rasterizer grows on the next [`Rasterizer::render`].
    pub capacity: usize,
}

/// A frame read back to the CPU.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<f32>,
    pub depth: Vec<f32>,
}

/// Which compositing kernel runs. All give the same image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RasterKernel {
    /// On CPU adapters (lavapipe) `Subgroup` where subgroups of at least 8 lanes exist, else
    /// `Direct`; `Shared` on GPUs.
    #[default]
    Auto,
    /// Each lane loads a different list entry and the subgroup shares them by broadcast; needs
    /// subgroups of at least 8 lanes (falls back to `Direct` without them). Fastest on CPU drivers.
    Subgroup,
    /// Gaussians staged 256 at a time in workgroup memory (the usual GPU design).
    Shared,
    /// No workgroup memory or barriers; each pixel walks its tile's list (faster on CPU drivers).
    Direct,
}

/// Renders Gaussians; keeps the intersection capacity between frames.
#[derive(Debug, Default)]
pub struct Rasterizer {
    capacity: usize,
    pub kernel: RasterKernel,
}

const TILE: u32 = 16;

impl Rasterizer {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn with_kernel(kernel: RasterKernel) -> Self {
        Self {
            kernel,
            ..Self::default()
        }
    }

    /// The compositing kernel this adapter runs for `self.kernel`.
    pub fn resolved_kernel(&self, ctx: &stylos_gpu::GpuContext) -> RasterKernel {
        let subgroups = ctx.caps.subgroups && ctx.caps.subgroup_min_size >= 8;
        let cpu = ctx.is_cpu();
        match self.kernel {
            RasterKernel::Auto if cpu && subgroups => RasterKernel::Subgroup,
            RasterKernel::Auto if cpu => RasterKernel::Direct,
            RasterKernel::Auto => RasterKernel::Shared,
            RasterKernel::Subgroup if !subgroups => RasterKernel::Direct,
            k => k,
        }
    }

    /// Records one frame into `b`. Nothing is read back.
    pub fn record(
        &mut self,
        b: &mut Batch,
        splats: &Splats,
        camera: &RasterCamera,
        background: [f32; 3],
    ) -> Result<Frame> {
        splats.validate()?;
        camera.validate()?;
        let ctx = b.ctx();
        let n = splats.len();
        let (w, h) = (camera.width, camera.height);
        let (tiles_x, tiles_y) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let max_entries = (ctx.max_binding_bytes() / 4) as usize;
        if self.capacity == 0 {
            self.capacity = (n * 4).clamp(1024, max_entries);
        }
        let cap = self.capacity;
        let u32s = |len: usize| Tensor::zeros(ctx, &[len.max(1)], DType::U32);
        let projected = Tensor::zeros(ctx, &[n.max(1), 16], DType::F32)?;
        let tile_counts = u32s(n)?;
        let offsets = u32s(n)?;
        let sizes = u32s(2)?;
        let (depth_keys, depth_ids) = (u32s(n)?, u32s(n)?);
        let gaussians = Tensor::from_u32(ctx, &[1], &[n as u32])?;
        let (tiles, values) = (u32s(cap)?, u32s(cap)?);
        let ranges = u32s(2 * (tiles_x * tiles_y) as usize)?;
        let rgba = Tensor::zeros(ctx, &[h as usize, w as usize, 4], DType::F32)?;
        let depth = Tensor::zeros(ctx, &[h as usize, w as usize], DType::F32)?;

        let m = camera.world_to_camera;
        let c = camera.center();
        let (cov_input, quat_xyzw) = match splats.shape {
            Shape::Covariance(_) => (1u32, 0u32),
            Shape::ScaleRotation { order, .. } => (0, (order == QuatOrder::Xyzw) as u32),
        };
        let mut words: Vec<u32> = m
            .iter()
            .flatten()
            .chain(&[c[0], c[1], c[2], 0.0])
            .map(|v| v.to_bits())
            .collect();
        words.extend([camera.fx, camera.fy, camera.cx, camera.cy].map(f32::to_bits));
        words.extend([w, h, camera.near.to_bits(), camera.far.to_bits()]);
        words.extend([
            n as u32,
            splats.sh_degree,
            cov_input,
            quat_xyzw,
            tiles_x,
            tiles_y,
            0,
            0,
        ]);
        let placeholder = ctx.placeholder();
        let (scales, rotations, covariances) = match splats.shape {
            Shape::ScaleRotation {
                scales, rotations, ..
            } => (scales, rotations, &placeholder),
            Shape::Covariance(cv) => (&placeholder, &placeholder, cv),
        };
        let k = |file: &str, entry: &str| ctx.kernel(file, entry, &[]);
        b.dispatch(
            &*k("splat/project.wgsl", "project")?,
            bytemuck::cast_slice(&words),
            &[
                splats.means,
                scales,
                rotations,
                covariances,
                splats.opacities,
                splats.sh,
                &projected,
                &tile_counts,
                &depth_keys,
                &depth_ids,
            ],
            Grid::cover(n as u64, 256),
        )?;
        // Gaussians by depth (stable, so ties keep index order); then intersections, written in that
        // order, stably by tile: the same order as one sort by (tile, depth), on far fewer bits.
        let by_depth = radix_sort(b, &depth_keys, None, &depth_ids, &gaussians, 32)?;
        let p = [n as u32, cap as u32, 0, 0];
        b.dispatch(
            &*k("splat/scan.wgsl", "scan")?,
            bytemuck::cast_slice(&p),
            &[&tile_counts, &by_depth.values, &offsets, &sizes],
            Grid::xyz(1, 1, 1),
        )?;
        let p = [n as u32, cap as u32, tiles_x, 0];
        b.dispatch(
            &*k("splat/emit.wgsl", "emit")?,
            bytemuck::cast_slice(&p),
            &[&projected, &by_depth.values, &offsets, &tiles, &values],
            Grid::cover(n as u64, 256),
        )?;
        let tile_bits = u32::BITS - (tiles_x * tiles_y).leading_zeros();
        let sorted = radix_sort(b, &tiles, None, &values, &sizes, tile_bits.max(1))?;
        let sorted_tiles = &sorted.lo;
        let args = b.indirect_args(&sizes, 0, 256)?;
        b.dispatch_indirect(
            &*k("splat/tile_ranges.wgsl", "tile_ranges")?,
            &[0; 16],
            &[&sizes, sorted_tiles, &ranges],
            &args,
            0,
        )?;
        let mut p: Vec<u32> = vec![w, h, tiles_x, 0];
        p.extend(background.iter().chain(&[0.0]).map(|v| v.to_bits()));
        let (file, entry) = match self.resolved_kernel(ctx) {
            RasterKernel::Subgroup => ("splat/rasterize_subgroup.wgsl", "rasterize_subgroup"),
            RasterKernel::Direct => ("splat/rasterize_direct.wgsl", "rasterize_direct"),
            _ => ("splat/rasterize.wgsl", "rasterize"),
        };
        b.dispatch(
            &*k(file, entry)?,
            bytemuck::cast_slice(&p),
            &[&ranges, &sorted.values, &projected, &rgba, &depth],
            Grid::xyz(tiles_x, tiles_y, 1),
        )?;
        Ok(Frame {
            rgba,
            depth,
            sizes,
            capacity: cap,
        })
    }

    /// Renders and reads the frame back; when the intersections did not fit, grows and renders again.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render(
        &mut self,
        ctx: &stylos_gpu::GpuContext,
        splats: &Splats,
        camera: &RasterCamera,
        background: [f32; 3],
    ) -> Result<Image> {
        pollster::block_on(self.render_async(ctx, splats, camera, background))
    }

    /// [`render`](Self::render), awaiting the readback (works in the browser).
    pub async fn render_async(
        &mut self,
        ctx: &stylos_gpu::GpuContext,
        splats: &Splats<'_>,
        camera: &RasterCamera,
        background: [f32; 3],
    ) -> Result<Image> {
        loop {
            let mut b = Batch::new(ctx);
            let frame = self.record(&mut b, splats, camera, background)?;
            b.submit()?;
            // One readback for the image, its depth and the intersection count.
            let words = ctx
                .read_words_async(&[&frame.rgba, &frame.depth, &frame.sizes])
                .await?;
            let needed = words[2][1] as usize;
            if needed <= frame.capacity {
                let floats = |w: &[u32], t: &Tensor| {
                    bytemuck::cast_slice::<u32, f32>(&w[..t.numel()]).to_vec()
                };
                return Ok(Image {
                    width: camera.width,
                    height: camera.height,
                    rgba: floats(&words[0], &frame.rgba),
                    depth: floats(&words[1], &frame.depth),
                });
            }
            self.grow(ctx, needed)?;
        }
    }

    /// Intersections the buffers of the next frame hold.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Sets the intersection capacity for a frame that needed `needed` (a quarter more, for
    /// slightly different views); fails when even the largest binding cannot hold them.
    pub fn grow(&mut self, ctx: &stylos_gpu::GpuContext, needed: usize) -> Result<()> {
        let max_entries = (ctx.max_binding_bytes() / 4) as usize;
        if needed > max_entries {
            return Err(GpuError::BindingTooLarge {
                what: format!("{needed} tile intersections"),
                bytes: needed as u64 * 4,
                limit: ctx.max_binding_bytes(),
            });
        }
        self.capacity = (needed + needed / 4).min(max_entries);
        Ok(())
    }
}

/// CPU reference renderer with the same forward model.
pub mod cpu {
    use super::{QuatOrder, RasterCamera};

    pub struct Gaussians<'a> {
        pub means: &'a [[f32; 3]],
        /// Either linear scales and quaternions, or covariances (xx, xy, xz, yy, yz, zz).
        pub scales: &'a [[f32; 3]],
        pub rotations: &'a [[f32; 4]],
        pub order: QuatOrder,
        pub covariances: Option<&'a [[f32; 6]]>,
        pub opacities: &'a [f32],
        /// `[N][(degree+1)²][3]` flattened.
        pub sh: &'a [f32],
        pub sh_degree: u32,
    }

    type M3 = [[f64; 3]; 3];

    fn mul(a: &M3, b: &M3) -> M3 {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        r
    }

    fn transpose(a: &M3) -> M3 {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = a[j][i];
            }
        }
        r
    }

    fn covariance(g: &Gaussians, i: usize) -> M3 {
        if let Some(c) = g.covariances {
            let c = c[i].map(|v| v as f64);
            return [[c[0], c[1], c[2]], [c[1], c[3], c[4]], [c[2], c[4], c[5]]];
        }
        let q = g.rotations[i];
        let wxyz = match g.order {
            QuatOrder::Wxyz => q,
            QuatOrder::Xyzw => [q[3], q[0], q[1], q[2]],
        };
        covariance_from_scale_rotation(g.scales[i], wxyz)
    }

    /// `R·S·Sᵀ·Rᵀ` from linear scales and a w, x, y, z quaternion (normalised here; a zero one is
    /// the identity), in f64.
    pub fn covariance_from_scale_rotation(scale: [f32; 3], wxyz: [f32; 4]) -> [[f64; 3]; 3] {
        let [w, x, y, z] = wxyz.map(|v| v as f64);
        let len = (w * w + x * x + y * y + z * z).sqrt();
        let [w, x, y, z] = if len > 0.0 {
            [w / len, x / len, y / len, z / len]
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        let r = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        let s = scale.map(|v| v as f64);
        let m: M3 = std::array::from_fn(|a| std::array::from_fn(|b| r[a][b] * s[b]));
        mul(&m, &transpose(&m))
    }

    fn sh_color(g: &Gaussians, i: usize, d: [f64; 3]) -> [f64; 3] {
        let per = ((g.sh_degree + 1) * (g.sh_degree + 1)) as usize;
        let coeff = |k: usize, ch: usize| g.sh[(i * per + k) * 3 + ch] as f64;
        let [x, y, z] = d;
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let basis = [
            0.28209479177387814,
            -0.4886025119029199 * y,
            0.4886025119029199 * z,
            -0.4886025119029199 * x,
            1.0925484305920792 * x * y,
            -1.0925484305920792 * y * z,
            0.31539156525252005 * (2.0 * zz - xx - yy),
            -1.0925484305920792 * x * z,
            0.5462742152960396 * (xx - yy),
            -0.5900435899266435 * y * (3.0 * xx - yy),
            2.890611442640554 * x * y * z,
            -0.4570457994644658 * y * (4.0 * zz - xx - yy),
            0.3731763325901154 * z * (2.0 * zz - 3.0 * xx - 3.0 * yy),
            -0.4570457994644658 * x * (4.0 * zz - xx - yy),
            1.445305721320277 * z * (xx - yy),
            -0.5900435899266435 * x * (xx - 3.0 * yy),
        ];
        std::array::from_fn(|ch| {
            ((0..per).map(|k| basis[k] * coeff(k, ch)).sum::<f64>() + 0.5).max(0.0)
        })
    }

    struct Projected {
        xy: [f64; 2],
        depth: f64,
        opacity: f64,
        conic: [f64; 3],
        color: [f64; 3],
        rect: [i64; 4],
    }

    // Negated comparisons on purpose: NaN must fail them, as in the kernel.
    #[allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]
    fn project(g: &Gaussians, i: usize, cam: &RasterCamera) -> Option<Projected> {
        let m = cam.world_to_camera.map(|r| r.map(|v| v as f64));
        let mean = g.means[i].map(|v| v as f64);
        let p: [f64; 3] = std::array::from_fn(|r| {
            m[r][0] * mean[0] + m[r][1] * mean[1] + m[r][2] * mean[2] + m[r][3]
        });
        let opacity = g.opacities[i] as f64;
        if !(p[2] > cam.near as f64 && p[2] < cam.far as f64) || !(opacity >= 1.0 / 255.0) {
            return None;
        }
        let (fx, fy, cx, cy) = (cam.fx as f64, cam.fy as f64, cam.cx as f64, cam.cy as f64);
        let (w, h) = (cam.width as f64, cam.height as f64);
        let lim_x = (
            cx / fx + 0.3 * w / (2.0 * fx),
            (w - cx) / fx + 0.3 * w / (2.0 * fx),
        );
        let lim_y = (
            cy / fy + 0.3 * h / (2.0 * fy),
            (h - cy) / fy + 0.3 * h / (2.0 * fy),
        );
        let z = p[2];
        let tx = z * (p[0] / z).clamp(-lim_x.0, lim_x.1);
        let ty = z * (p[1] / z).clamp(-lim_y.0, lim_y.1);
        let j = [
            [fx / z, 0.0, -fx * tx / (z * z)],
            [0.0, fy / z, -fy * ty / (z * z)],
            [0.0; 3],
        ];
        let rot: M3 = std::array::from_fn(|r| [m[r][0], m[r][1], m[r][2]]);
        let t = mul(&j, &rot);
        let cov = mul(&mul(&t, &covariance(g, i)), &transpose(&t));
        let (a, b, c) = (cov[0][0] + 0.3, cov[0][1], cov[1][1] + 0.3);
        let det = a * c - b * b;
        if !(det > 0.0) {
            return None;
        }
        let xy = [fx * p[0] / z + cx, fy * p[1] / z + cy];
        let e = 3.33f64.min((2.0 * (255.0 * opacity).ln()).sqrt());
        let r = [(e * a.sqrt()).ceil(), (e * c.sqrt()).ceil()];
        if xy[0] + r[0] <= 0.0 || xy[0] - r[0] >= w || xy[1] + r[1] <= 0.0 || xy[1] - r[1] >= h {
            return None;
        }
        let (tiles_x, tiles_y) = (
            cam.width.div_ceil(16) as i64,
            cam.height.div_ceil(16) as i64,
        );
        let rect = [
            (((xy[0] - r[0]) / 16.0).floor() as i64).clamp(0, tiles_x),
            (((xy[1] - r[1]) / 16.0).floor() as i64).clamp(0, tiles_y),
            (((xy[0] + r[0]) / 16.0).ceil() as i64).clamp(0, tiles_x),
            (((xy[1] + r[1]) / 16.0).ceil() as i64).clamp(0, tiles_y),
        ];
        if rect[2] <= rect[0] || rect[3] <= rect[1] {
            return None;
        }
        let cc = cam.center().map(|v| v as f64);
        let d = [mean[0] - cc[0], mean[1] - cc[1], mean[2] - cc[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let color = sh_color(g, i, d.map(|v| v / len));
        Some(Projected {
            xy,
            depth: z,
            opacity,
            conic: [c / det, -b / det, a / det],
            color,
            rect,
        })
    }

    /// RGBA `[H·W·4]` (premultiplied over `background`) and depth `[H·W]`.
    pub fn render(g: &Gaussians, cam: &RasterCamera, background: [f32; 3]) -> (Vec<f32>, Vec<f32>) {
        let mut list: Vec<(usize, Projected)> = (0..g.opacities.len())
            .filter_map(|i| project(g, i, cam).map(|p| (i, p)))
            .collect();
        list.sort_by(|a, b| a.1.depth.total_cmp(&b.1.depth).then(a.0.cmp(&b.0)));
        let (w, h) = (cam.width as usize, cam.height as usize);
        let mut rgba = vec![0.0; w * h * 4];
        let mut depth = vec![0.0; w * h];
        for py in 0..h {
            for px in 0..w {
                let (tx, ty) = ((px / 16) as i64, (py / 16) as i64);
                let mut t = 1.0f64;
                let mut col = [0.0f64; 3];
                let mut dep = 0.0;
                for (_, p) in &list {
                    if tx < p.rect[0] || tx >= p.rect[2] || ty < p.rect[1] || ty >= p.rect[3] {
                        continue;
                    }
                    let d = [p.xy[0] - (px as f64 + 0.5), p.xy[1] - (py as f64 + 0.5)];
                    let sigma = 0.5 * (p.conic[0] * d[0] * d[0] + p.conic[2] * d[1] * d[1])
                        + p.conic[1] * d[0] * d[1];
                    if sigma < 0.0 {
                        continue;
                    }
                    let alpha = (p.opacity * (-sigma).exp()).min(0.999);
                    if alpha < 1.0 / 255.0 {
                        continue;
                    }
                    let next = t * (1.0 - alpha);
                    if next <= 1e-4 {
                        break;
                    }
                    for (c, pc) in col.iter_mut().zip(p.color) {
                        *c += pc * alpha * t;
                    }
                    dep += p.depth * alpha * t;
                    t = next;
                }
                let o = py * w + px;
                for ch in 0..3 {
                    rgba[4 * o + ch] = (col[ch] + t * background[ch] as f64) as f32;
                }
                rgba[4 * o + 3] = (1.0 - t) as f32;
                depth[o] = dep as f32;
            }
        }
        (rgba, depth)
    }
}

impl crate::scene::GpuGaussians {
    /// This scene as rasterizer input (scales and w,x,y,z rotations).
    pub fn splats(&self) -> Splats<'_> {
        Splats {
            means: self.means(),
            shape: Shape::ScaleRotation {
                scales: self.scales(),
                rotations: self.rotations(),
                order: QuatOrder::Wxyz,
            },
            opacities: self.opacities(),
            sh: self.sh(),
            sh_degree: self.sh_degree(),
        }
    }
}

impl RasterCamera {
    /// A camera of `crate::camera` for rendering, with the given depth range.
    pub fn from_camera(camera: &crate::camera::Camera, near: f32, far: f32) -> Self {
        let m = camera.world_to_camera;
        let k = camera.intrinsics;
        Self {
            world_to_camera: [m[0], m[1], m[2]],
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
            width: k.width,
            height: k.height,
            near,
            far,
        }
    }
}

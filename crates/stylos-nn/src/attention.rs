//! Fused multi-head attention (flash attention with an online softmax) on strided views of q, k and v.
//!
//! `softmax(q·kᵀ·scale)·v` per (batch, head), never materialising the Lq×Lk score matrix. The kernel
//! reads q, k and v in place from head-major `[B, H, L, D]`, token-major `[B, L, H, D]` or fused
//! projection outputs `[B, L, n, H, D]` (qkv with n = 3, kv with n = 2; see [`Layout`]) and writes the
//! output head-major or token-major (`[B, L, H, D]`, which is `[B, L, H·D]` for the output
//! projection). Optional 2D RoPE ([`crate::rope`]) on q and k runs as a separate pass into head-major
//! copies. D is any multiple of 4 up to 128 (64 in the model).
//!
//! Large problems: no storage binding may pass 128 MiB (lavapipe, and WebGPU's default limit), and a
//! single `[1, 33000, 16, 64]` f32 tensor is already 135 MB. A caller holding 33k tokens keeps its
//! activations in token chunks anyway, so [`attention_chunked`] takes the keys and values as a list
//! of token chunks (for example the fused qkv projection of each activation chunk, read through
//! [`Layout::Packed`]) and accumulates over them into one output: one pass per chunk, carrying the
//! running max and sum between passes. Queries are split the same way, one call per query chunk, each
//! giving that chunk's token-major output. Keys shared by several query chunks are best rotated once
//! per chunk with [`rope::rope2d_heads`] (see the `full_self_attention_over_33k_tokens` test for the
//! whole pattern). Splitting heads into groups (one call per group) works as well.
use stylos_gpu::{Batch, DType, GpuContext, GpuError, Grid, Result, Tensor};

use crate::{params::Params, rope};

/// How a tensor holds per-head rows of `D` features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layout {
    /// `[B, H, L, D]`, or `[N, L, D]` with the batch and head axes flattened.
    #[default]
    HeadMajor,
    /// `[B, L, H, D]` (or `[L, H, D]` for B = 1): what a linear projection of tokens produces.
    TokenMajor,
    /// `[B, L, n, H, D]` (or `[L, n, H, D]`) and this operand is slot `slot` of the n: a fused qkv
    /// projection (n = 3: q, k, v) or kv projection (n = 2: k, v), read without a permute.
    Packed { slot: usize },
}

/// A tensor seen as rows of `D` features indexed by (batch, head, token).
#[derive(Clone, Copy, Debug)]
pub struct Heads<'a> {
    pub tensor: &'a Tensor,
    pub layout: Layout,
}

/// Sizes of a [`Heads`] view and its element strides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct View {
    pub batch: usize,
    pub heads: usize,
    pub tokens: usize,
    pub dim: usize,
    /// Element offset and strides of (batch, head, token); features are contiguous.
    pub strides: [usize; 4],
}

impl View {
    /// The same memory with the head axis of a 3-D head-major tensor split into `batch` × heads.
    pub fn split_batch(mut self, batch: usize, what: &str) -> Result<Self> {
        if self.batch == batch {
            return Ok(self);
        }
        let n = self.batch * self.heads;
        let contiguous_heads = self.strides[1] == self.heads * self.strides[2];
        if self.batch != 1 || !contiguous_heads || batch == 0 || !n.is_multiple_of(batch) {
            return Err(GpuError::Shape(format!(
                "{what}: {} batches × {} heads cannot be split into {batch} batches",
                self.batch, self.heads
            )));
        }
        self.batch = batch;
        self.heads = n / batch;
        // Head-major: batch stride = heads × head stride.
        self.strides[1] = self.heads * self.strides[2];
        Ok(self)
    }

    /// Strides in vec4 units (features must come in whole, aligned vec4s).
    fn vec4_strides(&self) -> [usize; 4] {
        self.strides.map(|s| s / 4)
    }
}

impl<'a> Heads<'a> {
    /// `[B, H, L, D]` or `[N, L, D]`.
    pub fn new(tensor: &'a Tensor) -> Self {
        Self {
            tensor,
            layout: Layout::HeadMajor,
        }
    }
    /// `[B, L, H, D]` or `[L, H, D]`.
    pub fn token_major(tensor: &'a Tensor) -> Self {
        Self {
            tensor,
            layout: Layout::TokenMajor,
        }
    }
    /// Slot `slot` of `[B, L, n, H, D]` or `[L, n, H, D]`.
    pub fn packed(tensor: &'a Tensor, slot: usize) -> Self {
        Self {
            tensor,
            layout: Layout::Packed { slot },
        }
    }

    pub(crate) fn view(&self, what: &str) -> Result<View> {
        self.tensor.expect_dtype(DType::F32, what)?;
        let s = self.tensor.shape();
        let bad = || {
            GpuError::Shape(format!(
                "{what}: shape {s:?} does not fit layout {:?}",
                self.layout
            ))
        };
        let v = match (self.layout, s.len()) {
            (Layout::HeadMajor, 3 | 4) => {
                let (batch, heads) = if s.len() == 4 {
                    (s[0], s[1])
                } else {
                    (1, s[0])
                };
                let (l, d) = (s[s.len() - 2], s[s.len() - 1]);
                View {
                    batch,
                    heads,
                    tokens: l,
                    dim: d,
                    strides: [0, heads * l * d, l * d, d],
                }
            }
            (Layout::TokenMajor, 3 | 4) => {
                let batch = if s.len() == 4 { s[0] } else { 1 };
                let [l, h, d] = s[s.len() - 3..] else {
                    return Err(bad());
                };
                View {
                    batch,
                    heads: h,
                    tokens: l,
                    dim: d,
                    strides: [0, l * h * d, d, h * d],
                }
            }
            (Layout::Packed { slot }, 4 | 5) => {
                let batch = if s.len() == 5 { s[0] } else { 1 };
                let [l, n, h, d] = s[s.len() - 4..] else {
                    return Err(bad());
                };
                if slot >= n {
                    return Err(GpuError::Shape(format!(
                        "{what}: slot {slot} of a packed tensor {s:?} with {n} slots"
                    )));
                }
                View {
                    batch,
                    heads: h,
                    tokens: l,
                    dim: d,
                    strides: [slot * h * d, l * n * h * d, d, n * h * d],
                }
            }
            _ => return Err(bad()),
        };
        if v.batch * v.heads * v.tokens * v.dim == 0 {
            return Err(GpuError::Shape(format!("{what}: empty shape {s:?}")));
        }
        Ok(v)
    }
}

/// Settings of [`attention`] and [`attention_chunked`].
#[derive(Clone, Copy, Debug, Default)]
pub struct AttentionOptions<'a> {
    /// Softmax scale; `None` means 1/√D.
    pub scale: Option<f32>,
    /// 2D RoPE positions of the queries, `[B, Lq, 2]` (y, x), I32 or F32; `None`: no RoPE on q.
    pub q_pos: Option<&'a Tensor>,
    /// 2D RoPE positions of the keys, `[B, Lk, 2]`; `None`: no RoPE on k. (Only for [`attention`];
    /// [`attention_chunked`] takes them per chunk.)
    pub k_pos: Option<&'a Tensor>,
    /// Output layout: `HeadMajor` gives `[B, H, Lq, D]`, `TokenMajor` gives `[B, Lq, H, D]`.
    pub out_layout: Layout,
    /// Kernel shape; `None` picks [`AttentionTuning::for_adapter`]. For benchmarks.
    pub tuning: Option<AttentionTuning>,
}

/// How the kernel spreads query rows: `rows` per invocation (1..=8) and `workgroup` invocations per
/// workgroup (1..=256). Every key and value vec4 loaded feeds `rows` multiply-adds per invocation, so
/// more rows are faster until registers run out; workgroups of `rows × workgroup` query rows that do
/// not divide Lq waste the rest of the last one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AttentionTuning {
    pub rows: usize,
    pub workgroup: usize,
}

impl AttentionTuning {
    /// For lavapipe (measured there): 8 rows per invocation up to D = 64, 4 above (the same registers
    /// per invocation), 16 invocations per workgroup.
    pub fn for_head_dim(d: usize) -> Self {
        Self {
            rows: if d <= 64 { 8 } else { 4 },
            workgroup: 16,
        }
    }

    /// What the ops pick: [`Self::for_head_dim`] on CPU adapters; on GPUs, which want few registers
    /// per invocation and many invocations, 1 row × 64 (not tuned: no GPU was at hand).
    pub fn for_adapter(ctx: &GpuContext, d: usize) -> Self {
        if ctx.is_cpu() {
            Self::for_head_dim(d)
        } else {
            Self {
                rows: 1,
                workgroup: 64,
            }
        }
    }
}

/// A token chunk of the keys and values, with its optional RoPE positions `[B, Lc, 2]`.
#[derive(Clone, Copy, Debug)]
pub struct KeyChunk<'a> {
    pub k: Heads<'a>,
    pub v: Heads<'a>,
    pub pos: Option<&'a Tensor>,
}

/// Head dims the kernel takes: multiples of 4 up to this.
pub const MAX_HEAD_DIM: usize = 128;

/// `softmax(q·kᵀ·scale)·v` for q `[B, H, Lq, D]` and k, v `[B, H, Lk, D]` (in any [`Layout`]).
/// Self-attention passes the same tensor (or the slots of one packed qkv tensor) for all three.
pub fn attention(
    b: &mut Batch,
    q: Heads,
    k: Heads,
    v: Heads,
    opts: &AttentionOptions,
) -> Result<Tensor> {
    let chunk = KeyChunk {
        k,
        v,
        pos: opts.k_pos,
    };
    let opts = AttentionOptions {
        k_pos: None,
        ..*opts
    };
    attention_chunked(b, q, &[chunk], &opts)
}

/// As [`attention`] with the keys and values given as token chunks (all with the same batch, heads and
/// D); the result equals attention over their concatenation. One pass per chunk, accumulating into the
/// output. RoPE on a chunk's keys runs as a separate pass on every call: a caller that reuses key
/// chunks for several query chunks rotates them once with [`rope::rope2d_heads`] instead.
pub fn attention_chunked(
    b: &mut Batch,
    q: Heads,
    chunks: &[KeyChunk],
    opts: &AttentionOptions,
) -> Result<Tensor> {
    if opts.k_pos.is_some() {
        return Err(GpuError::Shape(
            "attention_chunked takes key positions per chunk, not in the options".into(),
        ));
    }
    if chunks.is_empty() {
        return Err(GpuError::Shape(
            "attention needs at least one key chunk".into(),
        ));
    }
    let ctx = b.ctx();
    let mut qv = q.view("attention q")?;
    let d = qv.dim;
    if !d.is_multiple_of(4) || d > MAX_HEAD_DIM {
        return Err(GpuError::Shape(format!(
            "attention head dim {d} is not supported (a multiple of 4 up to {MAX_HEAD_DIM})"
        )));
    }
    let scale = opts.scale.unwrap_or(1.0 / (d as f32).sqrt());
    let mut views = Vec::with_capacity(chunks.len());
    for (i, c) in chunks.iter().enumerate() {
        let (kv, vv) = (c.k.view("attention k")?, c.v.view("attention v")?);
        let total = |x: &View| x.batch * x.heads;
        if kv.dim != d || vv.dim != d || total(&kv) != total(&qv) || total(&vv) != total(&qv) {
            return Err(GpuError::Shape(format!(
                "attention chunk {i}: k {:?} / v {:?} do not match q {:?} (batch·heads {}, dim {d})",
                c.k.tensor.shape(),
                c.v.tensor.shape(),
                q.tensor.shape(),
                total(&qv)
            )));
        }
        if kv.tokens != vv.tokens {
            return Err(GpuError::Shape(format!(
                "attention chunk {i}: k has {} tokens, v {}",
                kv.tokens, vv.tokens
            )));
        }
        views.push((kv, vv));
    }
    // One (batch, head) split for every operand: 3-D head-major ones (batch 1) take the batch of the
    // others or of the positions.
    let pos_batch = |p: Option<&Tensor>| p.and_then(|t| t.shape().first().copied());
    let batch = views
        .iter()
        .flat_map(|(k, v)| [k.batch, v.batch])
        .chain([qv.batch])
        .chain(pos_batch(opts.q_pos))
        .chain(chunks.iter().filter_map(|c| pos_batch(c.pos)))
        .max()
        .unwrap_or(1);
    qv = qv.split_batch(batch, "attention q")?;
    for (kv, vv) in &mut views {
        *kv = kv.split_batch(batch, "attention k")?;
        *vv = vv.split_batch(batch, "attention v")?;
    }

    // RoPE: rotated head-major copies that the kernel then reads.
    let rotated_q = match opts.q_pos {
        Some(pos) => {
            let t = rope::rope2d_view(b, q.tensor, qv, pos, Layout::HeadMajor)?;
            qv = Heads::new(&t).view("attention q")?;
            Some(t)
        }
        None => None,
    };
    let q_tensor = rotated_q.as_ref().unwrap_or(q.tensor);
    let mut kvs = Vec::with_capacity(chunks.len());
    for (c, (mut kv, vv)) in chunks.iter().zip(views) {
        let k_tensor = match c.pos {
            Some(pos) => {
                let t = rope::rope2d_view(b, c.k.tensor, kv, pos, Layout::HeadMajor)?;
                kv = Heads::new(&t).view("attention k")?;
                t
            }
            None => c.k.tensor.clone(),
        };
        kvs.push((k_tensor, kv, vv));
    }

    let (bsz, heads, lq) = (qv.batch, qv.heads, qv.tokens);
    let (out_shape, out_strides) = match opts.out_layout {
        Layout::HeadMajor => (vec![bsz, heads, lq, d], [0, heads * lq * d, lq * d, d]),
        Layout::TokenMajor => (vec![bsz, lq, heads, d], [0, lq * heads * d, d, heads * d]),
        Layout::Packed { .. } => {
            return Err(GpuError::Shape(
                "attention output is head-major or token-major, not packed".into(),
            ));
        }
    };
    let out = Tensor::zeros(ctx, &out_shape, DType::F32)?;
    let stats = if kvs.len() > 1 {
        Tensor::zeros(ctx, &[bsz * heads * lq * 2], DType::F32)?
    } else {
        ctx.placeholder()
    };
    let tuning = opts
        .tuning
        .unwrap_or_else(|| AttentionTuning::for_adapter(ctx, d));
    if !(1..=8).contains(&tuning.rows) || !(1..=256).contains(&tuning.workgroup) {
        return Err(GpuError::Shape(format!(
            "attention tuning {tuning:?} out of range"
        )));
    }
    let d4 = d / 4;
    let kernel = ctx.kernel(
        "nn/attention.wgsl",
        "attend",
        &[
            ("D4", d4 as f64),
            ("ROWS", tuning.rows as f64),
            ("WG", tuning.workgroup as f64),
        ],
    )?;
    let qblocks = lq.div_ceil(tuning.workgroup * tuning.rows);
    let groups = bsz * heads * qblocks;
    let ov = View {
        batch: bsz,
        heads,
        tokens: lq,
        dim: d,
        strides: out_strides,
    };
    let n = kvs.len();
    for (i, (k_tensor, kv, vv)) in kvs.iter().enumerate() {
        let flags = (i > 0) as usize | ((i + 1 == n) as usize) << 1;
        let mut params = Params::new().u(lq).u(kv.tokens).u(heads).u(qblocks);
        for s in [qv, *kv, *vv, ov] {
            for x in s.vec4_strides() {
                params = params.u(x);
            }
        }
        let params = params
            .f(scale * std::f32::consts::LOG2_E)
            .u(flags)
            .u(groups)
            .u(0);
        b.dispatch(
            &kernel,
            params.bytes(),
            &[q_tensor, k_tensor, chunks[i].v.tensor, &out, &stats],
            Grid::linear(groups as u64),
        )?;
    }
    Ok(out)
}

/// CPU references.
pub mod cpu {
    /// Attention on head-major data, in f64: q `[N, lq, d]`, k and v `[N, lk, d]` (N = batch·heads,
    /// taken from the lengths).
    pub fn attention(
        q: &[f32],
        k: &[f32],
        v: &[f32],
        lq: usize,
        lk: usize,
        d: usize,
        scale: f32,
    ) -> Vec<f32> {
        let n = q.len() / (lq * d);
        let mut out = vec![0.0; n * lq * d];
        for h in 0..n {
            let (kh, vh) = (&k[h * lk * d..][..lk * d], &v[h * lk * d..][..lk * d]);
            for i in 0..lq {
                let row = attention_row(&q[(h * lq + i) * d..][..d], kh, vh, scale);
                out[(h * lq + i) * d..][..d].copy_from_slice(&row);
            }
        }
        out
    }

    /// One output row: query `q` `[d]` against keys and values `[lk, d]`.
    pub fn attention_row(q: &[f32], k: &[f32], v: &[f32], scale: f32) -> Vec<f32> {
        let d = q.len();
        let scores: Vec<f64> = k
            .chunks_exact(d)
            .map(|kr| {
                q.iter()
                    .zip(kr)
                    .map(|(&a, &b)| a as f64 * b as f64)
                    .sum::<f64>()
                    * scale as f64
            })
            .collect();
        let mx = scores.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut acc = vec![0.0f64; d];
        let mut sum = 0.0;
        for (s, vr) in scores.iter().zip(v.chunks_exact(d)) {
            let e = (s - mx).exp();
            sum += e;
            for (a, &x) in acc.iter_mut().zip(vr) {
                *a += e * x as f64;
            }
        }
        acc.iter().map(|a| (a / sum) as f32).collect()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;

    use super::*;
    use crate::{rope, testing::*};

    /// One device for all tests here, so that each pipeline is built once: building one is the slow
    /// part of these tests on lavapipe (seconds).
    fn ctx() -> &'static GpuContext {
        static CTX: OnceLock<GpuContext> = OnceLock::new();
        CTX.get_or_init(test_ctx)
    }

    /// The device with the default D = 64 pipeline built (once, while parallel tests wait for it
    /// instead of each building its own).
    fn ctx64() -> &'static GpuContext {
        static WARM: OnceLock<()> = OnceLock::new();
        WARM.get_or_init(|| {
            let t = Tensor::zeros(ctx(), &[1, 1, 1, 64], DType::F32).unwrap();
            let mut b = Batch::new(ctx());
            let h = Heads::new(&t);
            attention(&mut b, h, h, h, &AttentionOptions::default()).unwrap();
        });
        ctx()
    }

    /// Head-major copy `[B·H, L, D]` of data laid out as `view` describes.
    fn gather(data: &[f32], v: View) -> Vec<f32> {
        let mut out = Vec::with_capacity(v.batch * v.heads * v.tokens * v.dim);
        for b in 0..v.batch {
            for h in 0..v.heads {
                for l in 0..v.tokens {
                    let at = v.strides[0] + b * v.strides[1] + h * v.strides[2] + l * v.strides[3];
                    out.extend_from_slice(&data[at..at + v.dim]);
                }
            }
        }
        out
    }

    fn upload(shape: &[usize], data: &[f32]) -> Tensor {
        Tensor::from_f32(ctx(), shape, data).unwrap()
    }

    /// Runs `attention` on head-major tensors and compares with the CPU reference.
    #[allow(clippy::too_many_arguments)]
    fn check_head_major(
        r: &mut rand::rngs::StdRng,
        (b, h, lq, lk, d): (usize, usize, usize, usize, usize),
        q_scale: f32,
        scale: Option<f32>,
        tuning: Option<AttentionTuning>,
    ) {
        let q = random_vec(r, b * h * lq * d, q_scale);
        let k = random_vec(r, b * h * lk * d, 1.0);
        let v = random_vec(r, b * h * lk * d, 1.0);
        let (tq, tk, tv) = (
            upload(&[b, h, lq, d], &q),
            upload(&[b, h, lk, d], &k),
            upload(&[b, h, lk, d], &v),
        );
        let opts = AttentionOptions {
            scale,
            tuning,
            ..Default::default()
        };
        let mut batch = Batch::new(ctx());
        let out = attention(
            &mut batch,
            Heads::new(&tq),
            Heads::new(&tk),
            Heads::new(&tv),
            &opts,
        )
        .unwrap();
        batch.submit().unwrap();
        assert_eq!(out.shape(), [b, h, lq, d]);
        let got = out.to_f32_vec(ctx()).unwrap();
        let s = scale.unwrap_or(1.0 / (d as f32).sqrt());
        let want = cpu::attention(&q, &k, &v, lq, lk, d, s);
        let what = format!("b {b} h {h} lq {lq} lk {lk} d {d} q×{q_scale} {tuning:?}");
        assert_close(&got, &want, 2e-5, 1e-4, &what);
    }

    #[test]
    fn attention_matches_the_cpu_reference_on_edge_shapes() {
        ctx64();
        let mut r = rng(11);
        for shape in [
            (1, 1, 1, 1, 64),
            (1, 2, 37, 37, 64),
            (2, 3, 70, 5, 64),
            // 129 rows: one past a whole workgroup of 16 × 8 rows.
            (1, 1, 129, 130, 64),
            (1, 1, 3, 301, 64),
        ] {
            check_head_major(&mut r, shape, 3.0, None, None);
        }
        // Peaked softmax (scores spread over hundreds): the running max must be exact.
        check_head_major(&mut r, (1, 2, 17, 200, 64), 40.0, None, None);
        // Scale override.
        check_head_major(&mut r, (1, 1, 9, 33, 64), 1.0, Some(0.9), None);
    }

    #[test]
    fn attention_with_head_dim_32() {
        check_head_major(&mut rng(12), (1, 2, 21, 19, 32), 3.0, None, None);
    }

    #[test]
    fn attention_with_head_dim_128() {
        check_head_major(&mut rng(13), (1, 1, 33, 40, 128), 3.0, None, None);
    }

    #[test]
    fn attention_with_any_multiple_of_4_and_other_tunings() {
        // D = 20 (not a multiple of 16), 3 rows per invocation, 5 invocations per workgroup.
        let small = AttentionTuning {
            rows: 3,
            workgroup: 5,
        };
        check_head_major(&mut rng(14), (2, 1, 23, 7, 20), 3.0, None, Some(small));
    }

    #[test]
    fn attention_reads_a_fused_qkv_projection_and_writes_token_major() {
        ctx64();
        let mut r = rng(13);
        let (b, l, h, d) = (2, 45, 3, 64);
        let qkv = random_vec(&mut r, b * l * 3 * h * d, 2.0);
        let t = upload(&[b, l, 3, h, d], &qkv);
        let opts = AttentionOptions {
            out_layout: Layout::TokenMajor,
            ..Default::default()
        };
        let mut batch = Batch::new(ctx());
        let out = attention(
            &mut batch,
            Heads::packed(&t, 0),
            Heads::packed(&t, 1),
            Heads::packed(&t, 2),
            &opts,
        )
        .unwrap();
        batch.submit().unwrap();
        assert_eq!(out.shape(), [b, l, h, d]);
        let got = out.to_f32_vec(ctx()).unwrap();
        let part = |slot| gather(&qkv, Heads::packed(&t, slot).view("").unwrap());
        let want = cpu::attention(&part(0), &part(1), &part(2), l, l, d, 0.125);
        // The CPU result is head-major: compare it against the token-major output read back by view.
        let got_hm = gather(&got, Heads::token_major(&out).view("").unwrap());
        assert_close(&got_hm, &want, 2e-5, 1e-4, "packed qkv → token-major");
    }

    #[test]
    fn cross_attention_with_rope_on_both_sides_matches_rope_then_attention() {
        ctx64();
        let mut r = rng(14);
        let (b, h, lq, lk, d) = (2, 2, 30, 26, 64);
        // q token-major [B, Lq, H, D]; k, v from a fused kv projection [B, Lk, 2, H, D].
        let q = random_vec(&mut r, b * lq * h * d, 2.0);
        let kv = random_vec(&mut r, b * lk * 2 * h * d, 1.0);
        let q_pos: Vec<i32> = (0..b * lq * 2)
            .map(|_| rand::Rng::random_range(&mut r, 0..40))
            .collect();
        let k_pos: Vec<f32> = (0..b * lk * 2).map(|i| (i % 37) as f32).collect();
        let (tq, tkv) = (upload(&[b, lq, h, d], &q), upload(&[b, lk, 2, h, d], &kv));
        let tqp = Tensor::from_i32(ctx(), &[b, lq, 2], &q_pos).unwrap();
        let tkp = upload(&[b, lk, 2], &k_pos);
        let opts = AttentionOptions {
            q_pos: Some(&tqp),
            k_pos: Some(&tkp),
            ..Default::default()
        };
        let mut batch = Batch::new(ctx());
        let out = attention(
            &mut batch,
            Heads::token_major(&tq),
            Heads::packed(&tkv, 0),
            Heads::packed(&tkv, 1),
            &opts,
        )
        .unwrap();
        batch.submit().unwrap();
        assert_eq!(out.shape(), [b, h, lq, d]);
        let got = out.to_f32_vec(ctx()).unwrap();

        let qh = gather(&q, Heads::token_major(&tq).view("").unwrap());
        let kh = gather(&kv, Heads::packed(&tkv, 0).view("").unwrap());
        let vh = gather(&kv, Heads::packed(&tkv, 1).view("").unwrap());
        let q_pos: Vec<f32> = q_pos.iter().map(|&p| p as f32).collect();
        let qr = rope::cpu::rope2d(&qh, b, h, lq, d, &q_pos);
        let kr = rope::cpu::rope2d(&kh, b, h, lk, d, &k_pos);
        let want = cpu::attention(&qr, &kr, &vh, lq, lk, d, 0.125);
        assert_close(&got, &want, 2e-5, 2e-4, "cross attention with RoPE");
    }

    #[test]
    fn flattened_heads_are_split_by_the_positions_batch() {
        ctx64();
        // q, k, v as [B·H, L, D]; only the keys have positions [B, Lk, 2], so the heads of k must be
        // split into B batches and q and v must follow.
        let mut r = rng(19);
        let (b, h, lq, lk, d) = (3, 2, 6, 11, 64);
        let q = random_vec(&mut r, b * h * lq * d, 3.0);
        let k = random_vec(&mut r, b * h * lk * d, 1.0);
        let v = random_vec(&mut r, b * h * lk * d, 1.0);
        let k_pos: Vec<i32> = (0..b * lk * 2).map(|i| (i * 7 % 30) as i32).collect();
        let (tq, tk, tv) = (
            upload(&[b * h, lq, d], &q),
            upload(&[b * h, lk, d], &k),
            upload(&[b * h, lk, d], &v),
        );
        let tp = Tensor::from_i32(ctx(), &[b, lk, 2], &k_pos).unwrap();
        let opts = AttentionOptions {
            k_pos: Some(&tp),
            ..Default::default()
        };
        let mut batch = Batch::new(ctx());
        let out = attention(
            &mut batch,
            Heads::new(&tq),
            Heads::new(&tk),
            Heads::new(&tv),
            &opts,
        )
        .unwrap();
        batch.submit().unwrap();
        assert_eq!(out.shape(), [b, h, lq, d]);
        let got = out.to_f32_vec(ctx()).unwrap();
        let k_pos: Vec<f32> = k_pos.iter().map(|&p| p as f32).collect();
        let kr = rope::cpu::rope2d(&k, b, h, lk, d, &k_pos);
        let want = cpu::attention(&q, &kr, &v, lq, lk, d, 0.125);
        assert_close(&got, &want, 2e-5, 1e-4, "[B·H, L, D] with key positions");
    }

    #[test]
    fn key_chunks_accumulate_to_attention_over_all_keys() {
        ctx64();
        let mut r = rng(15);
        let (b, h, lq, d) = (1, 3, 41, 64);
        let sizes = [17usize, 1, 64, 9];
        let lk: usize = sizes.iter().sum();
        let q = random_vec(&mut r, b * h * lq * d, 3.0);
        // Each chunk is a token-major kv projection [B, Lc, 2, H, D] with its own positions.
        let chunks: Vec<(Vec<f32>, Vec<i32>)> = sizes
            .iter()
            .map(|&n| {
                let pos = (0..b * n * 2)
                    .map(|_| rand::Rng::random_range(&mut r, 0..20))
                    .collect();
                (random_vec(&mut r, b * n * 2 * h * d, 1.0), pos)
            })
            .collect();
        let tensors: Vec<(Tensor, Tensor)> = chunks
            .iter()
            .zip(sizes)
            .map(|((kv, pos), n)| {
                (
                    upload(&[b, n, 2, h, d], kv),
                    Tensor::from_i32(ctx(), &[b, n, 2], pos).unwrap(),
                )
            })
            .collect();
        let key_chunks: Vec<KeyChunk> = tensors
            .iter()
            .map(|(kv, pos)| KeyChunk {
                k: Heads::packed(kv, 0),
                v: Heads::packed(kv, 1),
                pos: Some(pos),
            })
            .collect();
        let tq = upload(&[b, h, lq, d], &q);
        let mut batch = Batch::new(ctx());
        let out = attention_chunked(
            &mut batch,
            Heads::new(&tq),
            &key_chunks,
            &Default::default(),
        )
        .unwrap();
        batch.submit().unwrap();
        let got = out.to_f32_vec(ctx()).unwrap();

        // Reference: rotate each chunk's keys, then concatenate per head.
        let mut k_all = vec![Vec::new(); h];
        let mut v_all = vec![Vec::new(); h];
        for (((kv, pos), n), (t, _)) in chunks.iter().zip(sizes).zip(&tensors) {
            let kh = gather(kv, Heads::packed(t, 0).view("").unwrap());
            let vh = gather(kv, Heads::packed(t, 1).view("").unwrap());
            let pos: Vec<f32> = pos.iter().map(|&p| p as f32).collect();
            let kr = rope::cpu::rope2d(&kh, b, h, n, d, &pos);
            for hh in 0..h {
                k_all[hh].extend_from_slice(&kr[hh * n * d..][..n * d]);
                v_all[hh].extend_from_slice(&vh[hh * n * d..][..n * d]);
            }
        }
        let (k_all, v_all) = (k_all.concat(), v_all.concat());
        let want = cpu::attention(&q, &k_all, &v_all, lq, lk, d, 0.125);
        assert_close(&got, &want, 2e-5, 1e-4, "chunked keys");
    }

    #[test]
    fn full_self_attention_of_a_frame() {
        ctx64();
        // 4 heads of one 448² view's frame attention (1029 tokens), every row checked.
        let mut r = rng(16);
        let (h, l, d) = (4, 1029, 64);
        let x: Vec<Vec<f32>> = (0..3)
            .map(|i| random_vec(&mut r, h * l * d, [2.0, 1.0, 1.0][i]))
            .collect();
        let t: Vec<Tensor> = x.iter().map(|x| upload(&[1, h, l, d], x)).collect();
        let mut batch = Batch::new(ctx());
        let out = attention(
            &mut batch,
            Heads::new(&t[0]),
            Heads::new(&t[1]),
            Heads::new(&t[2]),
            &Default::default(),
        )
        .unwrap();
        batch.submit().unwrap();
        let got = out.to_f32_vec(ctx()).unwrap();
        let want = cpu::attention(&x[0], &x[1], &x[2], l, l, d, 0.125);
        assert_close(&got, &want, 2e-5, 1e-4, "1029-token self-attention");
    }

    #[test]
    fn bad_shapes_are_refused() {
        let c = ctx();
        let z = |shape: &[usize]| Tensor::zeros(c, shape, DType::F32).unwrap();
        let mut b = Batch::new(c);
        let d = Default::default();
        let (q6, q132) = (z(&[1, 1, 4, 6]), z(&[1, 1, 4, 132]));
        for q in [&q6, &q132] {
            let h = Heads::new(q);
            assert!(matches!(
                attention(&mut b, h, h, h, &d),
                Err(GpuError::Shape(_))
            ));
        }
        let (q, k3, k5) = (z(&[1, 2, 4, 8]), z(&[1, 3, 4, 8]), z(&[1, 2, 5, 8]));
        let (hq, hk3, hk5) = (Heads::new(&q), Heads::new(&k3), Heads::new(&k5));
        assert!(attention(&mut b, hq, hk3, hk3, &d).is_err(), "heads differ");
        assert!(
            attention(&mut b, hq, hq, hk5, &d).is_err(),
            "k and v lengths differ"
        );
        let packed = z(&[1, 4, 2, 2, 8]);
        assert!(
            attention(&mut b, hq, Heads::packed(&packed, 2), hq, &d).is_err(),
            "slot 2 of 2"
        );
        let packed_out = AttentionOptions {
            out_layout: Layout::Packed { slot: 0 },
            ..Default::default()
        };
        assert!(attention(&mut b, hq, hq, hq, &packed_out).is_err());
        assert!(attention_chunked(&mut b, hq, &[], &d).is_err(), "no chunks");
        let bad_tuning = AttentionOptions {
            tuning: Some(AttentionTuning {
                rows: 9,
                workgroup: 16,
            }),
            ..Default::default()
        };
        assert!(attention(&mut b, hq, hq, hq, &bad_tuning).is_err());
        let pos = Tensor::from_i32(c, &[1, 3, 2], &[0; 6]).unwrap();
        let wrong_pos = AttentionOptions {
            q_pos: Some(&pos),
            ..Default::default()
        };
        assert!(
            attention(&mut b, hq, hq, hq, &wrong_pos).is_err(),
            "positions for 3 tokens, not 4"
        );
        let ints = Tensor::from_i32(c, &[1, 1, 4, 8], &[0; 32]).unwrap();
        assert!(matches!(
            attention(&mut b, Heads::new(&ints), hq, hq, &d),
            Err(GpuError::DType(_))
        ));
    }

    /// What WebGPU guarantees and lavapipe allows per storage binding.
    const BINDING_LIMIT: u64 = 128 << 20;

    /// Attention of 16 heads over 33,000 keys (32 views of 448²), which no single `[1, 33000, 16,
    /// 64]` tensor could hold: the keys come as three token chunks of a fused kv projection. 256
    /// query rows (a query chunk, as the caller would pass) are computed and 24 sampled (row, head)
    /// pairs compared with the CPU.
    #[test]
    fn attention_over_33k_keys_in_chunks() {
        ctx64();
        let (h, d, lq, chunk, n_chunks) = (16, 64, 256, 11_000, 3);
        let lk = chunk * n_chunks;
        let mut r = rng(17);
        let q = random_vec(&mut r, lq * h * d, 2.0);
        let kvs: Vec<Vec<f32>> = (0..n_chunks)
            .map(|_| random_vec(&mut r, chunk * 2 * h * d, 1.0))
            .collect();
        let tq = upload(&[1, lq, h, d], &q);
        let tkv: Vec<Tensor> = kvs
            .iter()
            .map(|kv| upload(&[1, chunk, 2, h, d], kv))
            .collect();
        let chunks: Vec<KeyChunk> = tkv
            .iter()
            .map(|t| KeyChunk {
                k: Heads::packed(t, 0),
                v: Heads::packed(t, 1),
                pos: None,
            })
            .collect();
        let opts = AttentionOptions {
            out_layout: Layout::TokenMajor,
            ..Default::default()
        };
        let mut batch = Batch::new(ctx());
        let out = attention_chunked(&mut batch, Heads::token_major(&tq), &chunks, &opts).unwrap();
        batch.submit().unwrap();
        for t in tkv.iter().chain([&tq, &out]) {
            assert!(
                t.buffer().size() <= BINDING_LIMIT,
                "{:?} is over 128 MiB",
                t.shape()
            );
        }
        let got = out.to_f32_vec(ctx()).unwrap();

        for s in 0..24 {
            let (row, head) = ((s * 89 + 7) % lq, (s * 5) % h);
            let (mut k, mut v) = (Vec::with_capacity(lk * d), Vec::with_capacity(lk * d));
            for kv in &kvs {
                for j in 0..chunk {
                    let at = ((j * 2) * h + head) * d;
                    k.extend_from_slice(&kv[at..at + d]);
                    let at = ((j * 2 + 1) * h + head) * d;
                    v.extend_from_slice(&kv[at..at + d]);
                }
            }
            let qr = &q[(row * h + head) * d..][..d];
            let want = cpu::attention_row(qr, &k, &v, 0.125);
            let g = &got[(row * h + head) * d..][..d];
            assert_close(g, &want, 2e-5, 1e-4, &format!("row {row} head {head}"));
        }
    }

    /// Global self-attention with RoPE over 32 views at the model's real size (16 heads × 33,000
    /// tokens × 64): the fused qkv projection in four token chunks, keys rotated once per chunk, one
    /// call per query chunk, token-major output chunks; it is what proves the memory plan. Each call
    /// takes the first 1,024 queries of its chunk against all 33,000 keys (0.55 TFLOP; all queries
    /// took about three minutes on one lavapipe machine and over twenty on a slower one).
    #[test]
    fn full_self_attention_over_33k_tokens() {
        ctx64();
        let (h, d, chunk, n_chunks) = (16, 64, 8250, 4);
        let l = chunk * n_chunks;
        let mut r = rng(18);
        let qkv: Vec<Vec<f32>> = (0..n_chunks)
            .map(|_| random_vec(&mut r, chunk * 3 * h * d, 1.0))
            .collect();
        // Positions of a 32 × 32 patch grid, repeated per view, as the model has them.
        let pos: Vec<i32> = (0..l)
            .flat_map(|t| [((t % 1024) / 32 + 1) as i32, (t % 32 + 1) as i32])
            .collect();
        let tqkv: Vec<Tensor> = qkv
            .iter()
            .map(|x| upload(&[1, chunk, 3, h, d], x))
            .collect();
        let tpos: Vec<Tensor> = pos
            .chunks(chunk * 2)
            .map(|p| Tensor::from_i32(ctx(), &[1, chunk, 2], p).unwrap())
            .collect();
        let mut batch = Batch::new(ctx());
        let keys: Vec<Tensor> = tqkv
            .iter()
            .zip(&tpos)
            .map(|(t, p)| {
                rope::rope2d_heads(&mut batch, Heads::packed(t, 1), p, Layout::HeadMajor).unwrap()
            })
            .collect();
        batch.submit().unwrap();
        let chunks: Vec<KeyChunk> = keys
            .iter()
            .zip(&tqkv)
            .map(|(k, t)| KeyChunk {
                k: Heads::new(k),
                v: Heads::packed(t, 2),
                pos: None,
            })
            .collect();
        // The first `queries` tokens of each chunk, sharing its buffers.
        let queries = 1024;
        let first = |t: &Tensor, shape: &[usize]| {
            let rows = t.reshape(&shape[1..]).unwrap().leading(queries).unwrap();
            let mut s = shape.to_vec();
            s[1] = queries;
            rows.reshape(&s).unwrap()
        };
        let mut outs = Vec::new();
        for (t, p) in tqkv.iter().zip(&tpos) {
            let qp = first(p, &[1, chunk, 2]);
            let opts = AttentionOptions {
                q_pos: Some(&qp),
                out_layout: Layout::TokenMajor,
                ..Default::default()
            };
            let qt = first(t, &[1, chunk, 3, h, d]);
            let mut batch = Batch::new(ctx());
            outs.push(
                attention_chunked(&mut batch, Heads::packed(&qt, 0), &chunks, &opts).unwrap(),
            );
            batch.submit().unwrap();
            ctx().wait_idle().unwrap();
        }
        for t in tqkv.iter().chain(&keys).chain(&outs) {
            assert!(
                t.buffer().size() <= BINDING_LIMIT,
                "{:?} is over 128 MiB",
                t.shape()
            );
        }
        let fpos: Vec<f32> = pos.iter().map(|&p| p as f32).collect();
        for head in [0, 7, 15] {
            // This head's rotated keys and values over all tokens.
            let (mut k, mut v, mut q) = (Vec::new(), Vec::new(), Vec::new());
            for x in &qkv {
                for j in 0..chunk {
                    let at = |slot: usize| ((j * 3 + slot) * h + head) * d;
                    q.extend_from_slice(&x[at(0)..at(0) + d]);
                    k.extend_from_slice(&x[at(1)..at(1) + d]);
                    v.extend_from_slice(&x[at(2)..at(2) + d]);
                }
            }
            let q = rope::cpu::rope2d(&q, 1, 1, l, d, &fpos);
            let k = rope::cpu::rope2d(&k, 1, 1, l, d, &fpos);
            for row in [0, 4, 1023, chunk, 2 * chunk + 700, 3 * chunk + 1023] {
                let got = outs[row / chunk].to_f32_vec(ctx()).unwrap();
                let g = &got[((row % chunk) * h + head) * d..][..d];
                let want = cpu::attention_row(&q[row * d..][..d], &k, &v, 0.125);
                assert_close(g, &want, 2e-5, 1e-4, &format!("row {row} head {head}"));
            }
        }
    }
}

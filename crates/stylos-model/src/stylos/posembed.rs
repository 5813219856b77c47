//! The two position embeddings of the model, computed once per image size on the CPU:
//!
//! * DINOv2's learned table (cls entry + a g×g grid, g = 37) resized to the image's patch grid with
//!   anti-aliased bicubic by output size (PyTorch `interpolate(mode="bicubic", antialias=True)`,
//!   `STYLOS-MODEL.md` §13.4), skipped only when the grid is already g×g;
//! * the DPT heads' fixed sin/cos embedding of a feature map (reference README, "DPT heads").

/// Keys' cubic convolution kernel with a = −0.5 (PIL's and PyTorch's bicubic).
fn cubic(x: f64) -> f64 {
    const A: f64 = -0.5;
    let x = x.abs();
    if x < 1.0 {
        ((A + 2.0) * x - (A + 3.0)) * x * x + 1.0
    } else if x < 2.0 {
        A * (((x - 5.0) * x + 8.0) * x - 4.0)
    } else {
        0.0
    }
}

/// The `[output, input]` weight matrix of an anti-aliased bicubic resize along one axis (align
/// corners off): each output sample's taps cover twice the scale when downsampling, normalised to 1.
pub fn aa_bicubic_weights(input: usize, output: usize) -> Vec<f64> {
    let scale = input as f64 / output as f64;
    let (support, inv) = if scale >= 1.0 {
        (2.0 * scale, 1.0 / scale)
    } else {
        (2.0, 1.0)
    };
    let mut m = vec![0.0; output * input];
    for i in 0..output {
        let center = scale * (i as f64 + 0.5);
        let lo = ((center - support + 0.5) as i64).max(0) as usize;
        let hi = ((center + support + 0.5) as i64).min(input as i64).max(0) as usize;
        let taps: Vec<f64> = (lo..hi)
            .map(|j| cubic((j as f64 - center + 0.5) * inv))
            .collect();
        let total: f64 = taps.iter().sum();
        for (k, w) in taps.iter().enumerate() {
            m[i * input + lo + k] = if total != 0.0 { w / total } else { 0.0 };
        }
    }
    m
}

/// DINOv2's position table `[1 + g², C]` (cls entry first, then the g×g grid row-major) for a
/// patch grid of `rows × cols`: `[1 + rows·cols, C]`, the grid resized separably (rows, then
/// columns) in f64 and rounded to f32.
pub fn resize_pos_embed(table: &[f32], channels: usize, rows: usize, cols: usize) -> Vec<f32> {
    let n = table.len() / channels.max(1);
    let g = ((n.saturating_sub(1)) as f64).sqrt().round() as usize;
    if rows == g && cols == g {
        return table.to_vec();
    }
    let (wr, wc) = (aa_bicubic_weights(g, rows), aa_bicubic_weights(g, cols));
    let grid = &table[channels..];
    // Rows first: [rows, g, C].
    let mut tmp = vec![0.0f64; rows * g * channels];
    for r in 0..rows {
        for (j, &w) in wr[r * g..(r + 1) * g].iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for x in 0..g {
                let src = &grid[(j * g + x) * channels..(j * g + x + 1) * channels];
                let dst = &mut tmp[(r * g + x) * channels..(r * g + x + 1) * channels];
                for (d, &s) in dst.iter_mut().zip(src) {
                    *d += w * s as f64;
                }
            }
        }
    }
    let mut out = table[..channels].to_vec();
    out.reserve(rows * cols * channels);
    for r in 0..rows {
        for c in 0..cols {
            let mut acc = vec![0.0f64; channels];
            for (x, &w) in wc[c * g..(c + 1) * g].iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                let src = &tmp[(r * g + x) * channels..(r * g + x + 1) * channels];
                for (a, &s) in acc.iter_mut().zip(src) {
                    *a += w * s;
                }
            }
            out.extend(acc.iter().map(|&v| v as f32));
        }
    }
    out
}

/// `torch.linspace(start, end, n)` in f32 (the first half counted from the start, the second from
/// the end, as PyTorch does).
fn linspace(start: f32, end: f32, n: usize) -> Vec<f32> {
    if n == 1 {
        return vec![start];
    }
    let step = (end - start) / (n - 1) as f32;
    (0..n)
        .map(|i| {
            if i < n / 2 {
                start + step * i as f32
            } else {
                end - step * (n - 1 - i) as f32
            }
        })
        .collect()
}

/// The DPT heads' position embedding of a `rows × cols` feature map of an image `height × width`:
/// `[rows, cols, dim]` (before the heads' ×0.1). Coordinates span ±a/√(a²+1) across the columns and
/// ±1/√(a²+1) down the rows (a = width / height, shrunk by (n − 1)/n); channels are
/// `[sin(x·ω), cos(x·ω), sin(y·ω), cos(y·ω)]`, each `dim / 4` wide, ω_k = 100^(−k/(dim/4)).
pub fn dpt_pos_embed(
    dim: usize,
    rows: usize,
    cols: usize,
    height: usize,
    width: usize,
) -> Vec<f32> {
    let a = width as f32 / height as f32;
    let norm = (a * a + 1.0).sqrt();
    let (span_x, span_y) = (a / norm, 1.0 / norm);
    let xs = linspace(
        -span_x * (cols - 1) as f32 / cols as f32,
        span_x * (cols - 1) as f32 / cols as f32,
        cols,
    );
    let ys = linspace(
        -span_y * (rows - 1) as f32 / rows as f32,
        span_y * (rows - 1) as f32 / rows as f32,
        rows,
    );
    let q = dim / 4;
    let omega: Vec<f64> = (0..q)
        .map(|k| 1.0 / 100f64.powf(k as f64 / q as f64))
        .collect();
    let mut out = Vec::with_capacity(rows * cols * dim);
    for &y in &ys {
        for &x in &xs {
            for (pos, f) in [(x, 0), (x, 1), (y, 0), (y, 1)] {
                for &w in &omega {
                    let t = pos as f64 * w;
                    out.push(if f == 0 { t.sin() } else { t.cos() } as f32);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_identity_is_kept() {
        for (i, o) in [(37, 32), (37, 4), (37, 5), (37, 40), (5, 3)] {
            let m = aa_bicubic_weights(i, o);
            for r in 0..o {
                let s: f64 = m[r * i..(r + 1) * i].iter().sum();
                assert!((s - 1.0).abs() < 1e-12, "{i}→{o} row {r}: {s}");
            }
        }
        let table: Vec<f32> = (0..(1 + 9) * 2).map(|v| v as f32).collect();
        assert_eq!(resize_pos_embed(&table, 2, 3, 3), table);
    }

    #[test]
    fn linspace_is_symmetric() {
        let v = linspace(-0.5, 0.5, 5);
        assert_eq!(v, vec![-0.5, -0.25, 0.0, 0.25, 0.5]);
        assert_eq!(linspace(0.3, 0.3, 1), vec![0.3]);
    }
}

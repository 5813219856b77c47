//! Reading the converted weight files (`assets/models/*.safetensors`, written by
//! `tools/convert_default_style.py`): conv weights in HWIO, int8 with one f32 scale per output channel
//! (`w = f32(q) · scale`, the exact rule of the original graphs) or plain f32; biases f32. They are
//! dequantized and reordered to the OIHW layout of `stylos-nn`'s conv once, when loading.
use stylos_gpu::{GpuContext, Tensor};
use stylos_nn::weights::{WeightFile, WeightsError};

use super::Result;

/// The style predictor's weights, embedded in the binary.
pub const EMBEDDED_PREDICTOR: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/models/style_predict.safetensors"
));
/// The style transformer's weights, embedded in the binary.
pub const EMBEDDED_TRANSFORMER: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/models/style_transform.safetensors"
));
/// The 26-style network's weights, embedded in the binary.
pub const EMBEDDED_MULTISTYLE26: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/models/multistyle26.safetensors"
));

/// Opens embedded weights under a name that error messages use.
pub(crate) fn embedded(name: &str, bytes: &[u8]) -> Result<WeightFile> {
    Ok(WeightFile::from_bytes(
        format!("embedded {name}"),
        bytes.to_vec(),
    )?)
}

/// Typed access to one weights file.
pub(crate) struct Layers<'a> {
    pub file: &'a WeightFile,
    pub ctx: &'a GpuContext,
}

impl Layers<'_> {
    fn shape_err(&self, name: &str, expected: &[usize], got: &[usize]) -> WeightsError {
        WeightsError::Shape {
            file: self.file.path().to_path_buf(),
            name: name.into(),
            expected: expected.to_vec(),
            got: got.to_vec(),
        }
    }

    /// HWIO values of `<layer>.w` (`[kh, kw, cin_g, cout]`) as f32, dequantized when stored as int8.
    pub fn hwio(&self, layer: &str, hwio: [usize; 4]) -> Result<Vec<f32>> {
        let name = format!("{layer}.w");
        let cout = hwio[3];
        match self.file.info(&name) {
            Some((safetensors::Dtype::I8, _)) => {
                let (_, q) = self.file.i8(&name, Some(&hwio))?;
                let scale_name = format!("{layer}.w_scale");
                let (_, scale) = self.file.f32(&scale_name, Some(&[cout]))?;
                Ok(q.iter()
                    .enumerate()
                    .map(|(i, &v)| v as f32 * scale[i % cout])
                    .collect())
            }
            _ => Ok(self.file.f32(&name, Some(&hwio))?.1),
        }
    }

    /// A conv weight uploaded as OIHW `[cout, cin_g, kh, kw]`.
    pub fn conv(&self, layer: &str, hwio: [usize; 4]) -> Result<Tensor> {
        let [kh, kw, cin, cout] = hwio;
        let oihw = self.oihw(layer, hwio)?;
        Ok(Tensor::from_f32(self.ctx, &[cout, cin, kh, kw], &oihw)?.into_constant())
    }

    /// The values of `<layer>.w` (stored HWIO, `hwio` its shape) in OIHW order; for a 1×1 conv on a
    /// vector (`[1, 1, k, n]`) that is the row-major linear weight `[n, k]`.
    pub fn oihw(&self, layer: &str, hwio: [usize; 4]) -> Result<Vec<f32>> {
        let v = self.hwio(layer, hwio)?;
        let [kh, kw, cin, cout] = hwio;
        let mut oihw = vec![0.0f32; v.len()];
        for y in 0..kh {
            for x in 0..kw {
                for i in 0..cin {
                    for o in 0..cout {
                        oihw[((o * cin + i) * kh + y) * kw + x] =
                            v[((y * kw + x) * cin + i) * cout + o];
                    }
                }
            }
        }
        Ok(oihw)
    }

    /// A 1×1 conv on a vector (`[1, 1, k, n]` HWIO) uploaded as a linear weight `[n, k]`.
    pub fn matrix(&self, layer: &str, k: usize, n: usize) -> Result<Tensor> {
        let t = self.conv(layer, [1, 1, k, n])?;
        Ok(t.reshape(&[n, k])?)
    }

    /// `<layer>.b`, `[c]`.
    pub fn bias(&self, layer: &str, c: usize) -> Result<Tensor> {
        Ok(Tensor::from_f32(
            self.ctx,
            &[c],
            &self.bias_values(layer, c)?,
        )?)
    }

    /// The values of `<layer>.b`, `[c]`.
    pub fn bias_values(&self, layer: &str, c: usize) -> Result<Vec<f32>> {
        Ok(self.file.f32(&format!("{layer}.b"), Some(&[c]))?.1)
    }

    /// A `[rows, c]` f32 table uploaded transposed, `[c, rows]` (a linear weight for mixing rows).
    pub fn table_transposed(&self, name: &str, rows: usize, c: usize) -> Result<Tensor> {
        let (shape, v) = self.file.f32(name, None)?;
        if shape != [rows, c] {
            return Err(self.shape_err(name, &[rows, c], &shape).into());
        }
        let t: Vec<f32> = (0..c)
            .flat_map(|j| (0..rows).map(move |i| (i, j)))
            .map(|(i, j)| v[i * c + j])
            .collect();
        Ok(Tensor::from_f32(self.ctx, &[c, rows], &t)?)
    }
}

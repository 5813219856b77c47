//! Building blocks of the DPT heads (`STYLOS-MODEL.md` §3.3) on the GPU: the residual conv unit with
//! the original's in-place-ReLU quirk, and the feature fusion block.
use stylos_gpu::{Batch, Tensor};
use stylos_nn::Activation;
use stylos_nn::conv2d::{Conv2dOptions, conv2d};
use stylos_nn::elementwise::{activate, add};
use stylos_nn::resize::resize_bilinear;

use super::Result;

/// A conv layer's weight `[out, in, kh, kw]` and bias.
pub struct Conv {
    pub weight: Tensor,
    pub bias: Option<Tensor>,
}

impl Conv {
    /// Stride 1, zero padding that keeps the size (odd kernels), optional fused activation.
    fn same(&self, b: &mut Batch, x: &Tensor, act: Activation) -> Result<Tensor> {
        let k = self.weight.shape().get(2).copied().unwrap_or(1);
        let o = Conv2dOptions::new(1, k / 2).with_activation(act);
        Ok(conv2d(b, x, &self.weight, self.bias.as_ref(), &o)?)
    }
}

/// `conv2(relu(conv1(relu(x)))) + relu(x)`: the residual is the *rectified* input, because the
/// original's first ReLU works in place on the tensor it later adds (reference quirk 1).
pub fn residual_unit(b: &mut Batch, x: &Tensor, conv1: &Conv, conv2: &Conv) -> Result<Tensor> {
    let r = activate(b, x, Activation::Relu)?;
    let h = conv1.same(b, &r, Activation::Relu)?;
    let h = conv2.same(b, &h, Activation::None)?;
    Ok(add(b, &h, &r)?)
}

/// The two residual units of a fusion block (the deepest block has no first one).
pub struct FusionBlock {
    pub unit1: Option<(Conv, Conv)>,
    pub unit2: (Conv, Conv),
    pub out_conv: Conv,
}

impl FusionBlock {
    /// `out_conv(resize(unit2(x + unit1(skip))))`, resized bilinearly (align corners) to `size`, or
    /// to twice the size when `None`.
    pub fn forward(
        &self,
        b: &mut Batch,
        x: &Tensor,
        skip: Option<&Tensor>,
        size: Option<(usize, usize)>,
    ) -> Result<Tensor> {
        let mut out = x.clone();
        if let (Some(s), Some((c1, c2))) = (skip, &self.unit1) {
            let r = residual_unit(b, s, c1, c2)?;
            out = add(b, &out, &r)?;
        }
        let out = residual_unit(b, &out, &self.unit2.0, &self.unit2.1)?;
        let s = out.shape();
        let (h, w) = (s[s.len() - 2], s[s.len() - 1]);
        let size = size.unwrap_or((2 * h, 2 * w));
        let out = resize_bilinear(b, &out, size, true)?;
        self.out_conv.same(b, &out, Activation::None)
    }
}

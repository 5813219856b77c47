/// Builds a kernel's uniform parameter block: a sequence of 32-bit words.
#[derive(Default)]
pub(crate) struct Params(Vec<u32>);

impl Params {
    pub(crate) fn new() -> Self {
        Self::default()
    }
    pub(crate) fn u(mut self, v: usize) -> Self {
        self.0
            .push(u32::try_from(v).expect("kernel sizes fit in u32"));
        self
    }
    pub(crate) fn f(mut self, v: f32) -> Self {
        self.0.push(v.to_bits());
        self
    }
    pub(crate) fn bytes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.0)
    }
}

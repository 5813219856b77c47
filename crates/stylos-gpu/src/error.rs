use thiserror::Error;

/// Everything that can go wrong in the GPU runtime.
#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found (tried {tried}); install a Vulkan driver (on Debian/Ubuntu: `apt-get install mesa-vulkan-drivers`, which includes lavapipe for CPU-only machines)"
    )]
    NoAdapter { tried: String },
    #[error("could not open the GPU device on {adapter}: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error(
        "{what} needs {bytes} bytes, over this adapter's storage binding limit of {limit} bytes"
    )]
    BindingTooLarge {
        what: String,
        bytes: u64,
        limit: u64,
    },
    #[error("unknown shader file `{0}` (not under shaders/)")]
    UnknownShader(String),
    #[error("shader `{file}` entry `{entry}` failed to compile: {message}")]
    Pipeline {
        file: String,
        entry: String,
        message: String,
    },
    #[error("shape mismatch: {0}")]
    Shape(String),
    #[error("dtype mismatch: {0}")]
    DType(String),
    #[error("data has {got} elements but shape {shape:?} needs {expected}")]
    DataLength {
        shape: Vec<usize>,
        expected: usize,
        got: usize,
    },
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
    #[error("GPU validation error: {0}")]
    Validation(String),
}

pub type Result<T, E = GpuError> = std::result::Result<T, E>;

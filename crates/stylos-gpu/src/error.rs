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
    /// An error the GPU reported outside any error scope (out of memory, a lost device, ...),
    /// surfaced by the next readback.
    #[error("the GPU failed earlier in this job: {0}")]
    Device(String),
}

/// Words of the messages that mean "the GPU could not hold or finish this much work".
const TOO_MUCH_WORK: [&str; 5] = [
    OUT_OF_MEMORY,
    DEVICE_LOST,
    "storage binding limit",
    "maximum buffer size",
    "max_buffer_size",
];
/// How an out-of-memory error is named.
pub(crate) const OUT_OF_MEMORY: &str = "out of GPU memory";
/// How a lost device is named.
pub(crate) const DEVICE_LOST: &str = "the GPU device was lost";

impl GpuError {
    /// Whether an error message (of this crate's errors, however wrapped) says that the GPU ran
    /// out of memory, lost its device or refused a binding as too large: work that asking for
    /// less (fewer views, smaller images) may fix.
    pub fn suggests_less_work(message: &str) -> bool {
        TOO_MUCH_WORK.iter().any(|w| message.contains(w))
    }
}

pub type Result<T, E = GpuError> = std::result::Result<T, E>;

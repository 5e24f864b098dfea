//! The one error type of the `lanterna` crate.

use ash::vk;

/// Everything that can go wrong in `lanterna`, with the context a person needs
/// to act on it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan loader (`libvulkan.so.1`) could not be loaded.
    #[error(
        "could not load the Vulkan loader from {path}: {reason}. \
         Install it with `apt-get install libvulkan1` (Debian/Ubuntu), \
         or point LANTERNA_VULKAN_LIBRARY at a libvulkan.so.1"
    )]
    LoaderMissing {
        /// The library that was tried.
        path: String,
        /// What the dynamic loader said.
        reason: String,
    },

    /// The loader works but offers no Vulkan 1.3 instance.
    #[error(
        "the Vulkan loader supports only Vulkan {found}, Lanterna needs 1.3; \
         update libvulkan1"
    )]
    InstanceVersionTooOld {
        /// The version the loader reported, as `major.minor.patch`.
        found: String,
    },

    /// A layer that was asked for is not installed.
    #[error(
        "the Vulkan layer {layer} is not installed: install `{package}` \
         (apt-get install {package}), or set LANTERNA_VALIDATION=0"
    )]
    LayerMissing {
        /// The layer name.
        layer: String,
        /// The Debian package that provides it.
        package: &'static str,
    },

    /// No physical device fits Lanterna's needs.
    #[error(
        "no usable Vulkan device: {details}. Install a Vulkan driver: \
         `apt-get install mesa-vulkan-drivers` gives lavapipe, a CPU device \
         that always works"
    )]
    NoDevice {
        /// Every device that was seen and why it was passed over, or that
        /// none was seen at all.
        details: String,
    },

    /// A Vulkan call failed.
    #[error("{call} failed: {result:?}")]
    Vulkan {
        /// The Vulkan function that failed.
        call: &'static str,
        /// Its result code.
        result: vk::Result,
    },

    /// The memory allocator refused an allocation.
    #[error("could not allocate {size} bytes for '{name}': {source}")]
    Allocation {
        /// The name given to the allocation.
        name: String,
        /// The size asked for, in bytes.
        size: u64,
        /// What gpu-allocator said.
        #[source]
        source: gpu_allocator::AllocationError,
    },

    /// A value passed to the library is not valid.
    #[error("invalid {what}: {why}")]
    InvalidInput {
        /// What was invalid (a buffer size, an image extent, a SPIR-V module).
        what: String,
        /// Why, and what would be valid.
        why: String,
    },

    /// A SPIR-V module could not be reflected.
    #[error("SPIR-V module '{module}': {reason}")]
    Reflect {
        /// The module's name (its file, usually).
        module: String,
        /// What is wrong with it.
        reason: String,
    },

    /// The vertex shader's inputs and the vertex types do not fit.
    #[error("vertex input of shader '{shader}': {reason}")]
    VertexLayout {
        /// The vertex shader (module name or entry point).
        shader: String,
        /// What does not fit, naming the input and the field.
        reason: String,
    },

    /// Two shader stages, or a shader and its attachments, disagree.
    #[error("pipeline '{pipeline}': {reason}")]
    Interface {
        /// The pipeline.
        pipeline: String,
        /// What disagrees, naming both sides, the location and the types.
        reason: String,
    },

    /// A render graph could not be compiled or executed.
    #[error("render graph: {reason}")]
    Graph {
        /// What is wrong, naming the passes and resources.
        reason: String,
    },

    /// The device was lost (a driver reset, a hang, a removed GPU): nothing
    /// made from its context works any more.
    #[error(
        "the Vulkan device was lost during {call}: drop everything made from \
         the context (it tears down cleanly) and create a new one"
    )]
    DeviceLost {
        /// The call that reported it.
        call: &'static str,
    },

    /// Device memory ran out.
    #[error(
        "out of device memory: {size} bytes asked for '{what}', about {available} bytes \
         left in the largest heap that fits"
    )]
    OutOfMemory {
        /// What the memory was for.
        what: String,
        /// Bytes asked for.
        size: u64,
        /// Bytes the heap still had (its size less what this context holds).
        available: u64,
    },

    /// The window's surface is gone (the window was closed or its display
    /// went away): make a new surface and swapchain, or stop presenting.
    #[error("the window's surface was lost (the window closed, or its display went away)")]
    SurfaceLost,

    /// A window surface or swapchain cannot be made or used.
    #[error("presenting to a window: {reason}")]
    Presentation {
        /// What is missing or failed, and what to do about it.
        reason: String,
    },

    /// Specialization values that do not fit the pipeline's shaders.
    #[error(transparent)]
    Specialize(Box<SpecializeError>),

    /// A data size does not match what it is written into or read from.
    #[error("{what}: {given} bytes given, {expected} bytes expected")]
    SizeMismatch {
        /// What was written or read.
        what: String,
        /// Bytes given.
        given: u64,
        /// Bytes the destination holds.
        expected: u64,
    },
}

impl From<Box<SpecializeError>> for Error {
    fn from(e: Box<SpecializeError>) -> Self {
        Error::Specialize(e)
    }
}

/// `Result` with [`enum@Error`] as its error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Turns a `vk::Result` error into [`Error::Vulkan`] naming the call.
pub(crate) trait VkContext<T> {
    /// Attaches the name of the Vulkan function that produced this result.
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost { call },
            result => Error::Vulkan { call, result },
        })
    }
}

/// Why a specialization does not fit a pipeline's shaders.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecializeError {
    /// No shader of the pipeline has a constant of this name.
    #[error(
        "pipeline '{pipeline}': no specialization constant named '{name}' in its shaders; \
         they declare {}", list(.known)
    )]
    UnknownName {
        /// The pipeline.
        pipeline: String,
        /// The name asked for.
        name: String,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// No shader of the pipeline has a constant with this `constant_id`.
    #[error(
        "pipeline '{pipeline}': no specialization constant has constant_id {id}; \
         its shaders declare {}", list(.known)
    )]
    UnknownId {
        /// The pipeline.
        pipeline: String,
        /// The id asked for.
        id: u32,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// The value's type is not the constant's.
    #[error(
        "pipeline '{pipeline}': specialization constant {constant} of shader '{shader}' is a \
         {expected}, but the value given is a {given} ({value}); pass a {expected}"
    )]
    WrongType {
        /// The pipeline.
        pipeline: String,
        /// The shader that declares the constant.
        shader: String,
        /// The constant, as `NAME (id N)`.
        constant: String,
        /// Its declared type.
        expected: String,
        /// The value's type.
        given: String,
        /// The value.
        value: String,
    },
}

fn list(known: &[String]) -> String {
    if known.is_empty() {
        "none".to_string()
    } else {
        known.join(", ")
    }
}

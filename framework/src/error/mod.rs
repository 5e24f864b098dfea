//! The one error type of the `lanterna` crate.

use ash::vk;

mod graph;
mod interface;
mod reflect;
mod specialize;
mod vertex_layout;

pub use graph::GraphError;
pub use interface::InterfaceError;
pub use reflect::ReflectError;
pub use specialize::SpecializeError;
pub use vertex_layout::{Misfit, VertexLayoutError};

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

    /// The device lacks a feature the program required
    /// ([`ContextDesc::require`](crate::ContextDesc::require)).
    #[error(
        "the Vulkan device '{device}' lacks {missing}, which this program requires \
         ({vulkan}); run it on a device or driver that offers it (lavapipe of Mesa 25 \
         offers every feature Lanterna knows: ci/setup installs it)",
        vulkan = .missing.iter().map(|f| f.vulkan_name()).collect::<Vec<_>>().join("; ")
    )]
    MissingFeatures {
        /// The device that fit best otherwise.
        device: String,
        /// What it lacks of the required features.
        missing: crate::context::Features,
    },

    /// A shader module declares a SPIR-V capability that needs a device
    /// feature the context did not enable.
    #[error(
        "shader '{module}' declares the SPIR-V capability {capability}, which needs the \
         device feature {feature} ({vulkan}); the device '{device}' lacks it. Check \
         Context::features() before taking this path, or run on a device that offers it",
        vulkan = .feature.vulkan_name()
    )]
    ShaderNeedsFeature {
        /// The module's name.
        module: String,
        /// The capability, as SPIR-V names it.
        capability: &'static str,
        /// The feature it needs.
        feature: crate::context::Feature,
        /// The device.
        device: String,
    },

    /// A shader declares a capability whose device feature Lanterna never
    /// enables.
    #[error(
        "shader '{module}' declares the SPIR-V capability {capability}, which needs {needs}: \
         Lanterna does not enable that feature; rewrite the shader without it"
    )]
    UnsupportedCapability {
        /// The module's name.
        module: String,
        /// The capability, as SPIR-V names it.
        capability: &'static str,
        /// The device feature it needs, as Vulkan names it.
        needs: &'static str,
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

    /// Strict mode: the validation layer reported an error while this
    /// submission was recorded or submitted. The work was submitted (and
    /// its resources are kept until it ends); what it computed is not to be
    /// trusted.
    #[error(
        "the validation layer reported {count} error(s) during {during}; the first: {vuid}: \
         {message}"
    )]
    Validation {
        /// What was being submitted (`Context::submit`, `graph frame`, ...).
        during: String,
        /// The first error's message id, usually a VUID.
        vuid: String,
        /// The first error's text.
        message: String,
        /// How many errors arrived.
        count: u64,
    },

    /// An input file that is not a regular file, too large, or unreadable.
    #[error(transparent)]
    File(Box<crate::files::FileError>),

    /// GLSL that did not compile (see [`ShaderModule::from_glsl`](crate::ShaderModule::from_glsl)):
    /// the file, line and column, and naga's message.
    #[cfg(feature = "glsl")]
    #[error(transparent)]
    Compile(Box<lanterna_glsl::CompileError>),

    /// A value passed to the library is not valid.
    #[error("invalid {what}: {why}")]
    InvalidInput {
        /// What was invalid (a buffer size, an image extent, a SPIR-V module).
        what: String,
        /// Why, and what would be valid.
        why: String,
    },

    /// A watched shader's new source was not taken
    /// ([`WatchedShader::poll`](crate::reload::WatchedShader::poll)): the
    /// old one stays in use.
    #[error("reloading '{file}': {why}")]
    Reload {
        /// The shader file.
        file: String,
        /// What is wrong with the new source.
        why: String,
    },

    /// A SPIR-V module could not be reflected.
    #[error(transparent)]
    Reflect(Box<ReflectError>),

    /// The vertex shader's inputs and the vertex types do not fit.
    #[error(transparent)]
    VertexLayout(Box<VertexLayoutError>),

    /// Two shader stages, or a shader and its attachments, disagree.
    #[error(transparent)]
    Interface(Box<InterfaceError>),

    /// A render graph could not be declared, compiled or executed.
    #[error("render graph: {0}")]
    Graph(Box<GraphError>),

    /// A pass of a frame failed: the error keeps its kind, with the pass
    /// named.
    #[error("pass '{pass}': {source}")]
    InPass {
        /// The pass.
        pass: String,
        /// What failed in it.
        #[source]
        source: Box<Error>,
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

impl From<ReflectError> for Error {
    fn from(e: ReflectError) -> Self {
        Error::Reflect(Box::new(e))
    }
}

impl From<VertexLayoutError> for Error {
    fn from(e: VertexLayoutError) -> Self {
        Error::VertexLayout(Box::new(e))
    }
}

impl From<InterfaceError> for Error {
    fn from(e: InterfaceError) -> Self {
        Error::Interface(Box::new(e))
    }
}

impl From<Box<InterfaceError>> for Error {
    fn from(e: Box<InterfaceError>) -> Self {
        Error::Interface(e)
    }
}

impl From<GraphError> for Error {
    fn from(e: GraphError) -> Self {
        Error::Graph(Box::new(e))
    }
}

impl Error {
    /// The reflection error inside, through any [`Error::InPass`].
    pub fn reflect_error(&self) -> Option<&ReflectError> {
        match self.root() {
            Error::Reflect(e) => Some(e),
            _ => None,
        }
    }

    /// The vertex-layout error inside, through any [`Error::InPass`].
    pub fn vertex_layout_error(&self) -> Option<&VertexLayoutError> {
        match self.root() {
            Error::VertexLayout(e) => Some(e),
            _ => None,
        }
    }

    /// The interface error inside, through any [`Error::InPass`].
    pub fn interface_error(&self) -> Option<&InterfaceError> {
        match self.root() {
            Error::Interface(e) => Some(e),
            _ => None,
        }
    }

    /// The graph error inside, through any [`Error::InPass`].
    pub fn graph_error(&self) -> Option<&GraphError> {
        match self {
            Error::Graph(g) => Some(g),
            Error::InPass { source, .. } => source.graph_error(),
            _ => None,
        }
    }

    /// This error without the passes it happened in.
    pub fn root(&self) -> &Error {
        match self {
            Error::InPass { source, .. } => source.root(),
            e => e,
        }
    }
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

#[cfg(feature = "glsl")]
impl From<lanterna_glsl::CompileError> for Error {
    fn from(e: lanterna_glsl::CompileError) -> Self {
        Error::Compile(Box::new(e))
    }
}

impl From<crate::files::FileError> for Error {
    fn from(e: crate::files::FileError) -> Self {
        Error::File(Box::new(e))
    }
}

//! Lanterna: a render-graph framework over raw Vulkan.
//!
//! This crate holds the layer everything else stands on: the Vulkan
//! [`Context`] (instance, validation, device, queue, allocator), device
//! [`memory`] (buffers, images, staging uploads, readback), shader modules,
//! graphics pipelines and offscreen render targets. Every `unsafe` Vulkan
//! call of the project lives here, behind a safe API.
//!
//! ```
//! use lanterna::{Context, RenderTarget};
//!
//! # fn main() -> lanterna::Result<()> {
//! // Validation follows LANTERNA_VALIDATION (on in debug builds).
//! let ctx = Context::new()?;
//! let mut target = RenderTarget::new(&ctx, 64, 32)?;
//! // Clear to a color; a real frame binds a pipeline and draws inside.
//! target.render(&ctx, [1.0, 0.5, 0.0, 1.0], |_rendering| Ok(()))?;
//! let image = target.read_color(&ctx)?;
//! assert_eq!(image.dimensions(), (64, 32));
//! assert_eq!(image.get_pixel(10, 10).0, [255, 128, 0, 255]);
//! assert_eq!(ctx.validation_log().problems(), 0);
//! # Ok(())
//! # }
//! ```
//!
//! Environment variables: `LANTERNA_VALIDATION=0|1|sync` sets the validation
//! level, `LANTERNA_DEVICE=substring` picks a device by name, and
//! `LANTERNA_VULKAN_LIBRARY=path` loads another Vulkan loader.

#![warn(missing_docs)]

pub mod commands;
pub mod context;
pub mod descriptors;
mod error;
pub mod fault;
pub mod graph;
mod layers;
mod lru;
pub mod memory;
pub mod mesh;
pub mod pipeline;
pub mod present;
pub mod reflect;
pub mod shader;
pub mod target;
#[cfg(feature = "testing")]
pub mod testing;
pub mod vertex;

pub use ash::vk;
pub use commands::{Compute, Recorder, Rendering, ResourceState};
pub use context::{
    Context, ContextDesc, DeviceInfo, Severity, Validation, ValidationFailure, ValidationLog,
    ValidationMessage,
};
pub use descriptors::{BindableSet, DescriptorSet, FrameSet, Slot};
pub use error::{Error, Result};
pub use glam;
pub use memory::{
    Buffer, BufferDesc, Image, ImageDesc, MemoryBlock, MemoryLocation, Sampler, SamplerDesc,
};
pub use mesh::{Indices, Primitive, Topology};
pub use pipeline::{ComputePipeline, GraphicsPipeline, GraphicsPipelineDesc, PipelineCache};
pub use shader::{ShaderModule, Stage};
pub use target::{RenderTarget, COLOR_FORMAT, DEPTH_FORMAT};
pub use vertex::{Vertex, VertexBinding, VertexLayout};

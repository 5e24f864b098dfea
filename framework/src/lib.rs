//! Lanterna: a render-graph framework over raw Vulkan.
//!
//! A frame is a [`RenderGraph`]: passes say what they read and write, the
//! graph orders them, culls what no output needs, places every barrier and
//! layout transition, allocates (and aliases) its transient images, and a
//! [`GraphRunner`] records and submits it. Pipelines come from SPIR-V
//! reflection: a declared [`Draw`](graph::Draw) names its shaders and mesh and binds its
//! resources by name, and a declared [`Dispatch`](graph::Dispatch) does the same for a
//! compute pass, sized from the shader's workgroup size. GLSL compiles in
//! the library ([`ShaderModule::from_glsl`], with `#include`) or at build time
//! ([`glsl::build::Shaders`]); every module is checked before a driver sees it.
//!
//! ```
//! use lanterna::prelude::*;
//! use lanterna::vk;
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?; // validation follows LANTERNA_VALIDATION
//! let vs = ShaderModule::from_glsl(&ctx, "#version 450
//!     layout(location = 0) out vec2 uv;
//!     void main() {
//!         uv = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
//!         gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
//!     }", Stage::Vertex, "fullscreen.vert")?;
//! let glsl = "#version 450
//!     layout(location = 0) in vec2 uv;
//!     layout(location = 0) out vec4 color;
//!     void main() { color = vec4(uv, 0.0, 1.0); }";
//! let fs = ShaderModule::from_glsl(&ctx, glsl, Stage::Fragment, "uv.frag")?;
//! let triangle = Mesh::procedural(3, Topology::TRIANGLE_LIST); // fullscreen
//! let mut runner = GraphRunner::new(&ctx)?;
//!
//! let mut g = RenderGraph::new();
//! let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 64, 32));
//! g.add_pass("draw")
//!     .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
//!     .draw(Draw::new(&vs, &fs, &triangle));
//! g.output(color, Output::Readback);
//! let image = runner.run(g)?.rgba8(color)?; // compiled, recorded, submitted, read back
//! assert_eq!(image.dimensions(), (64, 32));
//! assert!(image.get_pixel(60, 2).0[0] > 200); // uv.x near 1 on the right
//! assert_eq!(ctx.validation_log().problems(), 0);
//! # Ok(())
//! # }
//! ```
//!
//! Features, both on by default: `glsl` (GLSL and WGSL compiled in the
//! program by naga: [`ShaderModule::from_glsl`] and its kin, [`reload`],
//! [`glsl`]; the example above needs it) and `window` ([`present`],
//! [`ContextDesc::presenting_to`]). With `default-features = false` a
//! program is headless and takes SPIR-V ([`ShaderModule::new`],
//! [`ShaderModule::from_spv`]).
//!
//! The layers, lowest first (`layers.rs` holds the code to them): the device
//! ([`context`], [`memory`]), shaders and pipelines ([`reflect`],
//! [`shader`], [`vertex`], [`mesh`], [`pipeline`], [`descriptors`]),
//! recording ([`commands`], [`target`]), and the render [`graph`] with
//! [`present`] beside it. Every `unsafe` Vulkan call of the project lives in
//! this crate, behind a safe API.
//!
//! Environment variables: `LANTERNA_VALIDATION=0|1|sync|strict` sets the
//! validation level (`strict`: on, and a validation error during a
//! submission is that submission's [`Error::Validation`]), `LANTERNA_DEVICE=substring` picks a device by name, and
//! `LANTERNA_VULKAN_LIBRARY=path` loads another Vulkan loader.

#![warn(missing_docs)]

pub mod commands;
pub mod context;
pub mod descriptors;
mod error;
pub mod fault;
mod file_circles;
pub mod files;
pub mod graph;
mod layers;
mod lru;
pub mod memory;
pub mod mesh;
pub mod mesh_pool;
pub mod pipeline;
pub mod prelude;
#[cfg(feature = "window")]
pub mod present;
pub mod reflect;
#[cfg(feature = "glsl")]
pub mod reload;
pub mod shader;
mod stage;
pub mod target;
#[cfg(feature = "testing")]
pub mod testing;
pub mod vertex;

pub use ash::vk;
pub use commands::{
    AccelerationFlags, AccelerationInstance, CommandCounts, Compute, Recorder, Rendering,
    ResourceState, TriangleInput, MAX_ACCELERATION_PRIMITIVES,
};
pub use context::{
    Context, ContextDesc, DeviceInfo, Feature, Features, Severity, Validation, ValidationFailure,
    ValidationLog, ValidationMessage,
};
pub use descriptors::{
    BindableSet, BindlessHeap, DescriptorSet, FrameSet, HeapIndex, Slot, HEAP_CAPACITY,
};
pub use error::{
    Error, GraphError, InterfaceError, Misfit, ReflectError, Result, VertexLayoutError,
};
pub use glam;
pub use graph::{GraphRunner, RenderGraph};
/// Half-precision floats (`half::f16`) for 16-bit vertex attributes.
pub use half;
pub use image;
/// GLSL → SPIR-V (naga) with `#include` and a build-script helper: the
/// `lanterna-glsl` crate, for [`ShaderModule::from_glsl_with`] and build scripts.
#[cfg(feature = "glsl")]
pub use lanterna_glsl as glsl;
pub use memory::{
    AccelerationLevel, AccelerationStructure, Buffer, BufferDesc, Image, ImageDesc, MemoryBlock,
    MemoryLocation, Sampler, SamplerDesc,
};
pub use mesh::{IndexBuffer, Indices, Mesh, Primitive, Topology};
pub use mesh_pool::{MeshPool, MeshSlice, MAX_POOL_ELEMENTS};
pub use pipeline::{
    Blend, ComputePipeline, GraphicsPipeline, GraphicsPipelineDesc, HitGroup, PipelineCache,
    RayTracingPipeline, RayTracingPipelineDesc,
};
pub use shader::{ShaderModule, Stage};
pub use target::{RenderTarget, COLOR_FORMAT, DEPTH_FORMAT};
pub use vertex::{Vertex, VertexBinding, VertexLayout};

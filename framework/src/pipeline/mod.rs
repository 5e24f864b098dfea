//! Graphics pipelines built from reflection: the vertex input state, the
//! pipeline layout and the interface checks all come from the shaders and
//! the Rust vertex types; the topology comes with the mesh.
//!
//! ```
//! use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
//! use lanterna::{Context, ShaderModule, Topology, COLOR_FORMAT};
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let vs = ShaderModule::new(&ctx, "triangle.vert", lanterna_shaders::TRIANGLE_VERT)?;
//! let fs = ShaderModule::new(&ctx, "triangle.frag", lanterna_shaders::TRIANGLE_FRAG)?;
//! // No vertex type given: the inputs are packed tightly in location order.
//! let desc = GraphicsPipelineDesc::new("triangle", &vs, &fs)
//!     .topology(Topology::TRIANGLE_LIST)
//!     .color(COLOR_FORMAT);
//! let pipeline = GraphicsPipeline::new(&ctx, &desc)?;
//! assert_eq!(pipeline.vertex_layout().bindings[0].stride, 20);
//! # Ok(())
//! # }
//! ```

mod binding_table;
mod cache;
mod compute;
mod create;
mod interface;
mod layout;
mod limits;
mod objects;
mod ray_tracing;
mod specialize;

use std::sync::Arc;

use ash::vk;

pub use crate::reflect::SpecValue;
pub use binding_table::{RayTracingProperties, ShaderBindingTable, TableLayout, TableRegion};
pub use cache::{PipelineCache, DEFAULT_PIPELINE_LIMIT};
pub use compute::ComputePipeline;
pub use layout::{LayoutBinding, PushRange, ResourceLayout, HEAP_CAPACITY};
pub use ray_tracing::{HitGroup, RayTracingPipeline, RayTracingPipelineDesc};
pub use specialize::{SpecKey, Specialization, SpecializeError};

use crate::context::{Context, Shared};
use crate::error::{InterfaceError, Result};
use crate::mesh::Topology;
use crate::shader::{ShaderModule, Stage};
use crate::vertex::{Vertex, VertexBinding, VertexLayout};

/// How to build a [`GraphicsPipeline`]: shaders, vertex types, topology and
/// attachment formats. Everything else is derived.
#[derive(Debug, Clone)]
pub struct GraphicsPipelineDesc<'a> {
    /// A name for error messages.
    pub name: &'a str,
    /// The vertex shader (its first entry point).
    pub vertex: &'a ShaderModule,
    /// The fragment shader (its first entry point).
    pub fragment: &'a ShaderModule,
    /// The vertex buffers' types; empty: inputs packed from the shader.
    pub vertex_bindings: Vec<VertexBinding>,
    /// Primitive and restart.
    pub topology: Topology,
    /// Formats of the color attachments, by location.
    pub color_formats: Vec<vk::Format>,
    /// Format of the depth attachment; when present, depth test (`LESS`)
    /// and write are on.
    pub depth_format: Option<vk::Format>,
    /// Face culling (of the faces `front_face` does not name front).
    pub cull_mode: vk::CullModeFlags,
    /// Which winding faces the camera: counter-clockwise unless a mirrored
    /// transform (negative determinant) turned the mesh inside out.
    pub front_face: vk::FrontFace,
    /// How fragments combine with the colour attachments.
    pub blend: Blend,
    /// Whether depth is written (when a depth attachment is present; the
    /// test is on either way). Off for blended, see-through surfaces.
    pub depth_write: bool,
    /// Values of the shaders' specialization constants (by name or id);
    /// the others keep their defaults.
    pub specialization: Specialization,
    /// Uniform blocks (by name) bound with a dynamic offset
    /// (`UNIFORM_BUFFER_DYNAMIC`): per-draw data in one buffer.
    pub dynamic_uniforms: Vec<String>,
    /// Samples a texel of the attachments (`TYPE_1`: no multisampling).
    pub samples: vk::SampleCountFlags,
    /// Alpha-to-coverage (with more than one sample).
    pub alpha_to_coverage: bool,
}

impl<'a> GraphicsPipelineDesc<'a> {
    /// A triangle-list pipeline with no attachments yet, no culling.
    pub fn new(name: &'a str, vertex: &'a ShaderModule, fragment: &'a ShaderModule) -> Self {
        GraphicsPipelineDesc {
            name,
            vertex,
            fragment,
            vertex_bindings: Vec::new(),
            topology: Topology::TRIANGLE_LIST,
            color_formats: Vec::new(),
            depth_format: None,
            cull_mode: vk::CullModeFlags::NONE,
            front_face: vk::FrontFace::COUNTER_CLOCKWISE,
            blend: Blend::Opaque,
            depth_write: true,
            specialization: Specialization::new(),
            dynamic_uniforms: Vec::new(),
            samples: vk::SampleCountFlags::TYPE_1,
            alpha_to_coverage: false,
        }
    }

    /// Binds the uniform block named `name` with a dynamic offset
    /// (`UNIFORM_BUFFER_DYNAMIC`), so that one buffer serves every draw's
    /// data at its own offset. Naming a block the shaders do not declare
    /// as a uniform block is an error when the pipeline is built.
    pub fn dynamic_uniform(mut self, name: &str) -> Self {
        if !self.dynamic_uniforms.iter().any(|n| n == name) {
            self.dynamic_uniforms.push(name.to_string());
        }
        self
    }

    /// Sets the specialization constant named `key` (a `&str`) or numbered
    /// `key` (a `u32` constant_id) in either shader to `value`. Checked when
    /// the pipeline is built: see [`SpecializeError`].
    pub fn specialize(mut self, key: impl Into<SpecKey>, value: impl Into<SpecValue>) -> Self {
        self.specialization.insert(key, value);
        self
    }

    /// Feeds the next binding from `T`, per vertex.
    pub fn vertex<T: Vertex>(mut self) -> Self {
        let binding = self.vertex_bindings.len() as u32;
        self.vertex_bindings
            .push(VertexBinding::per_vertex::<T>(binding));
        self
    }

    /// Feeds the next binding from `T`, per instance.
    pub fn instance<T: Vertex>(mut self) -> Self {
        let binding = self.vertex_bindings.len() as u32;
        self.vertex_bindings
            .push(VertexBinding::per_instance::<T>(binding));
        self
    }

    /// Sets the topology.
    pub fn topology(mut self, topology: Topology) -> Self {
        self.topology = topology;
        self
    }

    /// Adds a color attachment of `format`.
    pub fn color(mut self, format: vk::Format) -> Self {
        self.color_formats.push(format);
        self
    }

    /// Sets the depth attachment's format.
    pub fn depth(mut self, format: vk::Format) -> Self {
        self.depth_format = Some(format);
        self
    }

    /// Sets face culling.
    pub fn cull(mut self, mode: vk::CullModeFlags) -> Self {
        self.cull_mode = mode;
        self
    }

    /// Sets which winding is the front face.
    pub fn front_face(mut self, face: vk::FrontFace) -> Self {
        self.front_face = face;
        self
    }

    /// Sets blending, and depth writes off for [`Blend::Alpha`].
    pub fn blend(mut self, blend: Blend) -> Self {
        self.blend = blend;
        self.depth_write = blend == Blend::Opaque;
        self
    }
}

/// How a pipeline's fragments combine with what the attachment holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Blend {
    /// The fragment replaces the pixel.
    #[default]
    Opaque,
    /// "Over" with straight (not premultiplied) alpha: colour
    /// `a·src + (1 − a)·dst`, alpha `a + (1 − a)·dst_a` (glTF's BLEND).
    Alpha,
}

/// A graphics pipeline for dynamic rendering (viewport and scissor are
/// dynamic), with its derived vertex layout and resource layout.
pub struct GraphicsPipeline {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Pipeline,
    objects: objects::LayoutObjects,
    vertex_layout: VertexLayout,
    resources: ResourceLayout,
    topology: Topology,
    name: String,
    color_formats: Vec<vk::Format>,
    depth_format: Option<vk::Format>,
}

impl std::fmt::Debug for GraphicsPipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraphicsPipeline")
            .field("vertex_layout", &self.vertex_layout)
            .field("resources", &self.resources)
            .finish_non_exhaustive()
    }
}

/// What descriptor sets are written against: a pipeline's reflected layout.
pub trait LayoutSource {
    /// The merged descriptor sets and push constants.
    fn resources(&self) -> &ResourceLayout;
    /// The Vulkan layout of set `set` (null past the last).
    #[doc(hidden)]
    fn set_layout(&self, set: u32) -> vk::DescriptorSetLayout;
    /// The pipeline's name, for messages.
    fn pipeline_name(&self) -> &str;
    /// The Vulkan pipeline layout.
    #[doc(hidden)]
    fn raw_layout(&self) -> vk::PipelineLayout;
}

objects::layout_source!(GraphicsPipeline);

/// Everything derived from a description before any Vulkan object is made.
pub(crate) struct Derived {
    pub vertex_layout: VertexLayout,
    pub resources: ResourceLayout,
    pub topology: (vk::PrimitiveTopology, bool),
    /// Specialization of the vertex and the fragment stage.
    pub specialization: [specialize::StageSpecialization; 2],
}

/// Derives and checks: vertex layout, stage interface, color outputs,
/// resource layout, topology. Plain data; no device needed.
pub(crate) fn derive(desc: &GraphicsPipelineDesc<'_>, list_restart: bool) -> Result<Derived> {
    let vs = desc.vertex.reflection();
    let fs = desc.fragment.reflection();
    for (r, stage) in [(vs, Stage::Vertex), (fs, Stage::Fragment)] {
        if r.stage != stage {
            return Err(InterfaceError::WrongStage {
                pipeline: desc.name.to_string(),
                shader: r.module.clone(),
                found: r.stage,
                expected: stage,
            }
            .into());
        }
    }
    let vertex_layout = if desc.vertex_bindings.is_empty() {
        VertexLayout::packed(vs)?
    } else {
        VertexLayout::derive(vs, &desc.vertex_bindings)?
    };
    interface::check_stage_interface(desc.name, vs, fs)?;
    interface::check_color_outputs(desc.name, fs, &desc.color_formats)?;
    let mut resources = ResourceLayout::merge(desc.name, &[vs, fs])?;
    resources.make_dynamic(desc.name, &desc.dynamic_uniforms)?;
    let topology = desc.topology.to_vk(list_restart)?;
    let mut stages = specialize::resolve(desc.name, &desc.specialization, &[vs, fs])?;
    let fs_spec = stages.pop().unwrap_or_default();
    let vs_spec = stages.pop().unwrap_or_default();
    Ok(Derived {
        vertex_layout,
        resources,
        topology,
        specialization: [vs_spec, fs_spec],
    })
}

impl GraphicsPipeline {
    /// Builds the pipeline, deriving everything it can from reflection.
    pub fn new(ctx: &Context, desc: &GraphicsPipelineDesc<'_>) -> Result<Self> {
        Self::build(ctx, desc, ctx.shared.pipeline_cache)
    }

    pub(crate) fn build(
        ctx: &Context,
        desc: &GraphicsPipelineDesc<'_>,
        cache: vk::PipelineCache,
    ) -> Result<Self> {
        let mut parts = [create::Parts::new(ctx, desc)?];
        create::create_all(&ctx.shared, cache, &mut parts)?;
        let [parts] = parts;
        Ok(parts.pipeline)
    }

    pub(crate) fn raw(&self) -> vk::Pipeline {
        self.raw
    }

    /// The vertex input state it was built with.
    pub fn vertex_layout(&self) -> &VertexLayout {
        &self.vertex_layout
    }

    /// The descriptor sets and push constants, merged over its stages.
    pub fn resources(&self) -> &ResourceLayout {
        &self.resources
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The attachment formats it renders to: colors, then depth.
    pub fn attachment_formats(&self) -> (&[vk::Format], Option<vk::Format>) {
        (&self.color_formats, self.depth_format)
    }

    /// The topology it draws.
    pub fn topology(&self) -> Topology {
        self.topology
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        objects::destroy_pipeline(&self.shared, self.born, self.raw);
    }
}

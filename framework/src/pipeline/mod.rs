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

mod cache;
mod compute;
mod interface;
mod layout;
mod objects;
mod specialize;

use std::sync::Arc;

use ash::vk;

pub use crate::reflect::SpecValue;
pub use cache::PipelineCache;
pub use compute::ComputePipeline;
pub use layout::{LayoutBinding, PushRange, ResourceLayout};
pub use specialize::{SpecKey, Specialization, SpecializeError};

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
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
    /// Face culling (counter-clockwise faces are front faces).
    pub cull_mode: vk::CullModeFlags,
    /// Values of the shaders' specialization constants (by name or id);
    /// the others keep their defaults.
    pub specialization: Specialization,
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
            specialization: Specialization::new(),
        }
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
}

/// A graphics pipeline for dynamic rendering (viewport and scissor are
/// dynamic), with its derived vertex layout and resource layout.
pub struct GraphicsPipeline {
    shared: Arc<Shared>,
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

impl LayoutSource for GraphicsPipeline {
    fn resources(&self) -> &ResourceLayout {
        &self.resources
    }
    fn set_layout(&self, set: u32) -> vk::DescriptorSetLayout {
        self.objects.set_layout(set)
    }
    fn pipeline_name(&self) -> &str {
        &self.name
    }
    fn raw_layout(&self) -> vk::PipelineLayout {
        self.objects.layout
    }
}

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
    let fail = |reason: String| Error::Interface {
        pipeline: desc.name.to_string(),
        reason,
    };
    let vs = desc.vertex.reflection();
    let fs = desc.fragment.reflection();
    for (r, stage) in [(vs, Stage::Vertex), (fs, Stage::Fragment)] {
        if r.stage != stage {
            return Err(fail(format!(
                "shader '{}' is a {} shader, given as the {stage} shader",
                r.module, r.stage
            )));
        }
    }
    let vertex_layout = if desc.vertex_bindings.is_empty() {
        VertexLayout::packed(vs)?
    } else {
        VertexLayout::derive(vs, &desc.vertex_bindings)?
    };
    interface::check_stage_interface(vs, fs).map_err(fail)?;
    interface::check_color_outputs(fs, &desc.color_formats).map_err(fail)?;
    let resources = ResourceLayout::merge(desc.name, &[vs, fs])?;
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
        let derived = derive(desc, ctx.device_info().list_restart)?;
        let shared = ctx.shared.clone();
        let device = shared.device();
        let limit = shared.info.limits.max_push_constants_size;
        if let Some((offset, size, _)) = derived.resources.push_constants {
            if offset + size > limit {
                return Err(Error::Interface {
                    pipeline: desc.name.to_string(),
                    reason: format!(
                        "push constants take bytes {offset}..{} but the device allows {limit}",
                        offset + size
                    ),
                });
            }
        }
        // Owns whatever is created from here, so an error frees it.
        let mut pipeline = GraphicsPipeline {
            shared: shared.clone(),
            raw: vk::Pipeline::null(),
            objects: objects::LayoutObjects::new(&shared, &derived.resources)?,
            vertex_layout: derived.vertex_layout,
            resources: derived.resources,
            topology: desc.topology,
            name: desc.name.to_string(),
            color_formats: desc.color_formats.clone(),
            depth_format: desc.depth_format,
        };

        let entry = |m: &ShaderModule| {
            std::ffi::CString::new(m.reflection().entry_point.as_str()).unwrap_or_default()
        };
        let (vs_entry, fs_entry) = (entry(desc.vertex), entry(desc.fragment));
        let [vs_parts, fs_parts] = derived.specialization.each_ref().map(|s| s.info_parts());
        let infos = [&vs_parts, &fs_parts].map(|(entries, data)| {
            vk::SpecializationInfo::default()
                .map_entries(entries)
                .data(data)
        });
        let mut stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(desc.vertex.raw())
                .name(&vs_entry),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(desc.fragment.raw())
                .name(&fs_entry),
        ];
        for (stage, (info, (entries, _))) in stages
            .iter_mut()
            .zip(infos.iter().zip([&vs_parts, &fs_parts]))
        {
            if !entries.is_empty() {
                *stage = stage.specialization_info(info);
            }
        }
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&pipeline.vertex_layout.bindings)
            .vertex_attribute_descriptions(&pipeline.vertex_layout.attributes);
        let (topology, restart) = derived.topology;
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(topology)
            .primitive_restart_enable(restart);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull_mode)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_format.is_some())
            .depth_write_enable(desc.depth_format.is_some())
            .depth_compare_op(vk::CompareOp::LESS);
        let blend_attachments: Vec<_> = desc
            .color_formats
            .iter()
            .map(|_| {
                vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(vk::ColorComponentFlags::RGBA)
            })
            .collect();
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&desc.color_formats)
            .depth_attachment_format(desc.depth_format.unwrap_or(vk::Format::UNDEFINED));
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(pipeline.objects.layout)
            .push_next(&mut rendering);
        // SAFETY: every pointer in `info` refers to locals alive for the call;
        // modules, layout and cache are live objects of this device.
        let result = unsafe { device.create_graphics_pipelines(cache, &[info], None) };
        // One create info, so on failure nothing was made.
        pipeline.raw = result.map_err(|(_, r)| r).vk("vkCreateGraphicsPipelines")?[0];
        Ok(pipeline)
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
        // SAFETY: submissions complete before `submit` returns, so no command
        // buffer in flight uses the pipeline (its layouts go with `objects`).
        unsafe {
            if self.raw != vk::Pipeline::null() {
                self.shared.device().destroy_pipeline(self.raw, None);
            }
        }
    }
}

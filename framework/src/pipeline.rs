//! Graphics pipelines for dynamic rendering.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::shader::{ShaderModule, Stage};

/// The vertex input state: bindings and attributes, exactly as Vulkan takes
/// them.
#[derive(Debug, Clone, Default)]
pub struct VertexLayout {
    /// One entry per vertex buffer binding.
    pub bindings: Vec<vk::VertexInputBindingDescription>,
    /// One entry per shader input location.
    pub attributes: Vec<vk::VertexInputAttributeDescription>,
}

/// Primitive topology.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    /// Independent triangles, three vertices each.
    TriangleList,
    /// A strip: each vertex after the second makes a triangle.
    TriangleStrip,
}

/// How to build a [`GraphicsPipeline`].
#[derive(Debug)]
pub struct GraphicsPipelineDesc<'a> {
    /// A name for error messages.
    pub name: &'a str,
    /// The vertex shader (entry point `main`).
    pub vertex: &'a ShaderModule,
    /// The fragment shader (entry point `main`).
    pub fragment: &'a ShaderModule,
    /// The vertex input state.
    pub vertex_layout: VertexLayout,
    /// The primitive topology.
    pub topology: Topology,
    /// Formats of the color attachments, in order.
    pub color_formats: &'a [vk::Format],
    /// Format of the depth attachment; depth testing (`LESS`) and writing are
    /// on when present.
    pub depth_format: Option<vk::Format>,
    /// Face culling.
    pub cull_mode: vk::CullModeFlags,
}

/// A graphics pipeline and its layout, for dynamic rendering, with dynamic
/// viewport and scissor.
pub struct GraphicsPipeline {
    shared: Arc<Shared>,
    raw: vk::Pipeline,
    layout: vk::PipelineLayout,
}

impl std::fmt::Debug for GraphicsPipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraphicsPipeline").finish_non_exhaustive()
    }
}

impl GraphicsPipeline {
    /// Builds the pipeline.
    pub fn new(ctx: &Context, desc: &GraphicsPipelineDesc<'_>) -> Result<Self> {
        for (module, stage) in [
            (desc.vertex, Stage::Vertex),
            (desc.fragment, Stage::Fragment),
        ] {
            if module.stage() != stage {
                return Err(Error::InvalidInput {
                    what: format!("pipeline '{}'", desc.name),
                    why: format!(
                        "shader '{}' is a {:?} shader, given as the {stage:?} shader",
                        module.name(),
                        module.stage()
                    ),
                });
            }
        }
        let shared = ctx.shared.clone();
        let device = shared.device();
        // SAFETY: an empty layout on a live device.
        let layout = unsafe {
            device.create_pipeline_layout(&vk::PipelineLayoutCreateInfo::default(), None)
        }
        .vk("vkCreatePipelineLayout")?;
        // Owns the layout from here, so an error below frees it.
        let mut pipeline = GraphicsPipeline {
            shared: shared.clone(),
            raw: vk::Pipeline::null(),
            layout,
        };

        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(desc.vertex.raw())
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(desc.fragment.raw())
                .name(c"main"),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&desc.vertex_layout.bindings)
            .vertex_attribute_descriptions(&desc.vertex_layout.attributes);
        let topology = match desc.topology {
            Topology::TriangleList => vk::PrimitiveTopology::TRIANGLE_LIST,
            Topology::TriangleStrip => vk::PrimitiveTopology::TRIANGLE_STRIP,
        };
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(topology);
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
            .color_attachment_formats(desc.color_formats)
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
            .layout(layout)
            .push_next(&mut rendering);
        // SAFETY: every pointer in `info` refers to locals alive for the call;
        // the modules and layout are live objects of this device.
        let result =
            unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
        pipeline.raw = match result {
            Ok(p) => p[0],
            Err((_, result)) => {
                return Err(Error::Vulkan {
                    call: "vkCreateGraphicsPipelines",
                    result,
                })
            }
        };
        Ok(pipeline)
    }

    pub(crate) fn raw(&self) -> vk::Pipeline {
        self.raw
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        // SAFETY: submissions complete before `submit` returns, so no command
        // buffer in flight uses the pipeline.
        unsafe {
            if self.raw != vk::Pipeline::null() {
                self.shared.device().destroy_pipeline(self.raw, None);
            }
            self.shared
                .device()
                .destroy_pipeline_layout(self.layout, None);
        }
    }
}

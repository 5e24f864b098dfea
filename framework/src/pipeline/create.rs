//! Creating graphics pipelines, one or many in one
//! `vkCreateGraphicsPipelines` call: everything derived and checked first
//! ([`Parts::new`]), then the create infos of every pipeline built side by
//! side and handed to the driver together ([`create_all`]).

use std::ffi::CString;
use std::sync::Arc;

use ash::vk;

use super::{
    derive, objects, specialize::StageSpecialization, GraphicsPipeline, GraphicsPipelineDesc,
};
use crate::context::{Context, Shared};
use crate::error::{InterfaceError, Result, VertexLayoutError, VkContext};
use crate::shader::ShaderModule;

/// One pipeline ready to be created: its derived state and its (not yet
/// created) pipeline, which owns the layout objects, so that an error
/// frees them.
pub(crate) struct Parts<'d> {
    desc: &'d GraphicsPipelineDesc<'d>,
    topology: (vk::PrimitiveTopology, bool),
    specialization: [StageSpecialization; 2],
    pub pipeline: GraphicsPipeline,
}

impl<'d> Parts<'d> {
    /// Derives and checks `desc` and makes its layout objects.
    pub fn new(ctx: &Context, desc: &'d GraphicsPipelineDesc<'d>) -> Result<Self> {
        let derived = derive(desc, ctx.features().contains(crate::Feature::ListRestart))?;
        super::interface::check_locations(
            desc.name,
            (desc.vertex.reflection(), desc.fragment.reflection()),
            &ctx.shared.info.limits,
        )?;
        let shared = ctx.shared.clone();
        for a in &derived.vertex_layout.attributes {
            // SAFETY: a plain query of the context's physical device.
            let features = unsafe {
                shared
                    .instance
                    .instance
                    .get_physical_device_format_properties(shared.physical, a.format)
            }
            .buffer_features;
            let faulted = shared
                .faults
                .check(crate::fault::FaultPoint::VertexFormat)
                .is_some();
            if faulted || !features.contains(vk::FormatFeatureFlags::VERTEX_BUFFER) {
                return Err(VertexLayoutError::FormatUnsupported {
                    pipeline: desc.name.to_string(),
                    device: shared.info.name.clone(),
                    location: a.location,
                    format: a.format,
                }
                .into());
            }
        }
        let limit = shared.info.limits.max_push_constants_size;
        if let Some((offset, size, _)) = derived.resources.push_constants {
            if offset + size > limit {
                return Err(InterfaceError::PushConstantsTooLarge {
                    pipeline: desc.name.to_string(),
                    offset,
                    end: offset + size,
                    limit,
                }
                .into());
            }
        }
        super::limits::check(desc.name, &derived.resources, &shared.info.limits)?;
        let objects = objects::LayoutObjects::new(&shared, &derived.resources)?;
        Ok(Parts {
            desc,
            topology: derived.topology,
            specialization: derived.specialization,
            pipeline: GraphicsPipeline {
                born: shared.born(),
                shared,
                raw: vk::Pipeline::null(),
                objects,
                vertex_layout: derived.vertex_layout,
                resources: derived.resources,
                topology: desc.topology,
                name: desc.name.to_string(),
                color_formats: desc.color_formats.clone(),
                depth_format: desc.depth_format,
            },
        })
    }
}

fn entry(m: &ShaderModule) -> CString {
    CString::new(m.reflection().entry_point.as_str()).unwrap_or_default()
}

/// Creates every pipeline of `parts` in one call through `cache`. On
/// failure, the pipelines the driver did make are kept in their parts (and
/// destroyed with them).
pub(crate) fn create_all(
    shared: &Arc<Shared>,
    cache: vk::PipelineCache,
    parts: &mut [Parts<'_>],
) -> Result<()> {
    if parts.is_empty() {
        return Ok(());
    }
    // Everything the create infos point at, built first and kept in place.
    let entries: Vec<[CString; 2]> = parts
        .iter()
        .map(|p| [entry(p.desc.vertex), entry(p.desc.fragment)])
        .collect();
    let spec_parts: Vec<[(Vec<vk::SpecializationMapEntry>, Vec<u8>); 2]> = parts
        .iter()
        .map(|p| p.specialization.each_ref().map(|s| s.info_parts()))
        .collect();
    let spec_infos: Vec<[vk::SpecializationInfo<'_>; 2]> = spec_parts
        .iter()
        .map(|stages| {
            stages.each_ref().map(|(entries, data)| {
                vk::SpecializationInfo::default()
                    .map_entries(entries)
                    .data(data)
            })
        })
        .collect();
    // Each stage's module for its values (a GLSL module with constants has
    // words written for them) and whether the values still go in a
    // specialization info.
    let modules: Vec<[(vk::ShaderModule, bool); 2]> = parts
        .iter()
        .map(|p| {
            Ok([
                p.desc.vertex.raw_for(&p.specialization[0].values)?,
                p.desc.fragment.raw_for(&p.specialization[1].values)?,
            ])
        })
        .collect::<Result<_>>()?;
    let stages: Vec<[vk::PipelineShaderStageCreateInfo<'_>; 2]> = (0..parts.len())
        .map(|i| shader_stages(&entries[i], &modules[i], &spec_parts[i], &spec_infos[i]))
        .collect();
    let fixed: Vec<FixedFunction<'_>> = parts.iter().map(FixedFunction::of).collect();
    let blend_attachments: Vec<Vec<_>> = parts
        .iter()
        .map(|p| {
            p.desc
                .color_formats
                .iter()
                .map(|_| blend_state(p.desc.blend))
                .collect()
        })
        .collect();
    let blends: Vec<_> = blend_attachments
        .iter()
        .map(|a| vk::PipelineColorBlendStateCreateInfo::default().attachments(a))
        .collect();
    let mut renderings: Vec<_> = parts
        .iter()
        .map(|p| {
            vk::PipelineRenderingCreateInfo::default()
                .color_attachment_formats(&p.desc.color_formats)
                .depth_attachment_format(p.desc.depth_format.unwrap_or(vk::Format::UNDEFINED))
        })
        .collect();
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let infos: Vec<vk::GraphicsPipelineCreateInfo<'_>> = renderings
        .iter_mut()
        .enumerate()
        .map(|(i, rendering)| {
            vk::GraphicsPipelineCreateInfo::default()
                .stages(&stages[i])
                .vertex_input_state(&fixed[i].vertex_input)
                .input_assembly_state(&fixed[i].input_assembly)
                .viewport_state(&viewport)
                .rasterization_state(&fixed[i].raster)
                .multisample_state(&fixed[i].multisample)
                .depth_stencil_state(&fixed[i].depth)
                .color_blend_state(&blends[i])
                .dynamic_state(&dynamic)
                .layout(parts[i].pipeline.objects.layout)
                .push_next(rendering)
        })
        .collect();
    // SAFETY: every pointer in `infos` refers to the vectors above, alive
    // for the call; modules, layouts and the cache are live objects of
    // this device.
    let result = unsafe {
        shared
            .device()
            .create_graphics_pipelines(cache, &infos, None)
    };
    let (made, error) = match result {
        Ok(made) => (made, None),
        Err((made, e)) => (made, Some(e)),
    };
    for (p, raw) in parts.iter_mut().zip(made) {
        p.pipeline.raw = raw;
    }
    match error {
        Some(e) => Err(e).vk("vkCreateGraphicsPipelines"),
        None => Ok(()),
    }
}

/// A pipeline's vertex and fragment stages: each stage's module (written
/// for its constants, or with `spec_info` when its values still go in a
/// specialization info) and entry point.
fn shader_stages<'a>(
    entries: &'a [CString; 2],
    modules: &[(vk::ShaderModule, bool); 2],
    spec_parts: &[(Vec<vk::SpecializationMapEntry>, Vec<u8>); 2],
    spec_info: &'a [vk::SpecializationInfo<'_>; 2],
) -> [vk::PipelineShaderStageCreateInfo<'a>; 2] {
    let mut stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(modules[0].0)
            .name(&entries[0]),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(modules[1].0)
            .name(&entries[1]),
    ];
    for (k, stage) in stages.iter_mut().enumerate() {
        if modules[k].1 && !spec_parts[k].0.is_empty() {
            *stage = stage.specialization_info(&spec_info[k]);
        }
    }
    stages
}

/// One pipeline's fixed-function states, from its description.
struct FixedFunction<'a> {
    vertex_input: vk::PipelineVertexInputStateCreateInfo<'a>,
    input_assembly: vk::PipelineInputAssemblyStateCreateInfo<'a>,
    raster: vk::PipelineRasterizationStateCreateInfo<'a>,
    depth: vk::PipelineDepthStencilStateCreateInfo<'a>,
    multisample: vk::PipelineMultisampleStateCreateInfo<'a>,
}

impl<'a> FixedFunction<'a> {
    fn of(p: &'a Parts<'_>) -> Self {
        let on = p.desc.depth_format.is_some();
        FixedFunction {
            vertex_input: vk::PipelineVertexInputStateCreateInfo::default()
                .vertex_binding_descriptions(&p.pipeline.vertex_layout.bindings)
                .vertex_attribute_descriptions(&p.pipeline.vertex_layout.attributes),
            input_assembly: vk::PipelineInputAssemblyStateCreateInfo::default()
                .topology(p.topology.0)
                .primitive_restart_enable(p.topology.1),
            raster: vk::PipelineRasterizationStateCreateInfo::default()
                .polygon_mode(vk::PolygonMode::FILL)
                .cull_mode(p.desc.cull_mode)
                .front_face(p.desc.front_face)
                .line_width(1.0),
            depth: vk::PipelineDepthStencilStateCreateInfo::default()
                .depth_test_enable(on)
                .depth_write_enable(on && p.desc.depth_write)
                .depth_compare_op(vk::CompareOp::LESS),
            multisample: vk::PipelineMultisampleStateCreateInfo::default()
                .rasterization_samples(p.desc.samples)
                .alpha_to_coverage_enable(
                    p.desc.alpha_to_coverage && p.desc.samples != vk::SampleCountFlags::TYPE_1,
                ),
        }
    }
}

/// The attachment blend state of `blend`.
fn blend_state(blend: super::Blend) -> vk::PipelineColorBlendAttachmentState {
    let state = vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA);
    match blend {
        super::Blend::Opaque => state,
        super::Blend::Alpha => state
            .blend_enable(true)
            .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD),
    }
}

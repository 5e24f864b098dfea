//! Recording one pass: its barriers, the rendering scope over its
//! attachments, its declared draws (pipelines by reflection, cached) and its
//! record closure.

use ash::vk;

use crate::commands::{ColorLoad, ColorTarget, DepthLoadOp, DepthTarget, Recorder};
use crate::error::{Error, GraphError, Result};
use crate::graph::declare::access::{Access, DepthLoad, LoadOp};
use crate::graph::declare::desc::{GraphDesc, ResourceId};
use crate::graph::declare::draw::Draw;
use crate::graph::declare::pass_context::RecordFn;
use crate::graph::declare::pass_context::{PassContext, Physical, Target};
use crate::graph::run::draw_inputs::draw_desc;
use crate::graph::run::draw_list::{DrawCmd, DrawList};
use crate::graph::run::draw_record::record_draws;
use crate::pipeline::PipelineCache;

pub(crate) fn record_barriers(
    rec: &mut Recorder<'_>,
    barriers: &[crate::graph::compile::barriers::Barrier],
    physical: &[Physical<'_>],
    desc: &GraphDesc,
) -> Result<()> {
    let mut images = Vec::new();
    let mut buffers = Vec::new();
    for b in barriers {
        let (src_family, dst_family) = b
            .queue_families
            .unwrap_or((vk::QUEUE_FAMILY_IGNORED, vk::QUEUE_FAMILY_IGNORED));
        match physical[b.resource] {
            Physical::Image(img) => images.push(
                vk::ImageMemoryBarrier2::default()
                    .src_stage_mask(b.src_stage)
                    .src_access_mask(b.src_access)
                    .dst_stage_mask(b.dst_stage)
                    .dst_access_mask(b.dst_access)
                    .old_layout(b.old_layout)
                    .new_layout(b.new_layout)
                    .src_queue_family_index(src_family)
                    .dst_queue_family_index(dst_family)
                    .image(img.raw())
                    .subresource_range(vk::ImageSubresourceRange {
                        aspect_mask: img.full_range().aspect_mask,
                        base_mip_level: b.range.base_mip,
                        level_count: b.range.mip_count,
                        base_array_layer: b.range.base_layer,
                        layer_count: b.range.layer_count,
                    }),
            ),
            Physical::Buffer(buf) => buffers.push(
                vk::BufferMemoryBarrier2::default()
                    .src_stage_mask(b.src_stage)
                    .src_access_mask(b.src_access)
                    .dst_stage_mask(b.dst_stage)
                    .dst_access_mask(b.dst_access)
                    .src_queue_family_index(src_family)
                    .dst_queue_family_index(dst_family)
                    .buffer(buf.raw())
                    .offset(0)
                    .size(vk::WHOLE_SIZE),
            ),
            Physical::Unused => {
                return Err(GraphError::NoPhysical {
                    resource: desc.resources[b.resource].name.clone(),
                }
                .into())
            }
        }
    }
    rec.pipeline_barrier(&images, &buffers, &[]);
    Ok(())
}

/// The color formats (in order), the depth format and the sample count a
/// graphics pass renders with, as [`record_graphics`] binds them;
/// `format_of` gives an image resource's format and samples.
pub(crate) fn attachment_formats(
    pass: &crate::graph::declare::desc::PassDesc,
    format_of: &dyn Fn(ResourceId) -> Option<(vk::Format, u32)>,
) -> (Vec<vk::Format>, Option<vk::Format>, u32) {
    let mut colors = Vec::new();
    let mut depth = None;
    let mut samples = None;
    for u in &pass.uses {
        let Some((format, n)) = format_of(u.resource) else {
            continue;
        };
        match u.access {
            Access::ColorAttachment(_) => {
                colors.push(format);
                samples.get_or_insert(n);
            }
            Access::DepthAttachment(_) | Access::DepthRead if depth.is_none() => {
                depth = Some(format);
                samples.get_or_insert(n);
            }
            _ => {}
        }
    }
    (colors, depth, samples.unwrap_or(1))
}

/// Creates, in one call, every pipeline the declared draws of `passes`
/// need that `cache` does not hold yet; `format_of` gives an image
/// resource's format.
pub(crate) fn prepare_pipelines(
    cache: &PipelineCache,
    passes: &[&crate::graph::declare::desc::PassDesc],
    draws: &[&[Draw<'_>]],
    format_of: &dyn Fn(ResourceId) -> Option<(vk::Format, u32)>,
) -> Result<usize> {
    let mut descs = Vec::new();
    for (pass, draws) in passes.iter().zip(draws) {
        if draws.is_empty() {
            continue;
        }
        let (colors, depth, samples) = attachment_formats(pass, format_of);
        for (i, draw) in draws.iter().enumerate() {
            // A run of draws that share a pipeline asks for it once.
            if i > 0 && draws[i - 1].same_pipeline(draw) {
                continue;
            }
            descs.push(draw_desc(pass, draw, (&colors, depth, samples)));
        }
    }
    cache.graphics_batch(&descs)
}

/// The extent a graphics pass renders (its first attachment's, at the
/// mip level it renders), as [`record_graphics`] finds it.
pub(crate) fn render_extent(
    pass: &crate::graph::declare::desc::PassDesc,
    physical: &[Physical<'_>],
) -> Option<vk::Extent2D> {
    pass.uses.iter().find_map(|u| {
        let Physical::Image(img) = physical[u.resource] else {
            return None;
        };
        match u.access {
            Access::ColorAttachment(_) | Access::DepthAttachment(_) | Access::DepthRead => {
                let size = img.extent_2d();
                Some(vk::Extent2D {
                    width: (size.width >> u.range.base_mip).max(1),
                    height: (size.height >> u.range.base_mip).max(1),
                })
            }
            _ => None,
        }
    })
}

/// Begins rendering over the pass's attachments, runs its closure, ends.
#[allow(clippy::too_many_arguments)]
pub(crate) fn record_graphics(
    rec: &mut Recorder<'_>,
    graph: u64,
    pass: &crate::graph::declare::desc::PassDesc,
    physical: &[Physical<'_>],
    history_valid: &[bool],
    desc: &GraphDesc,
    record: Option<RecordFn<'_>>,
    retained: &mut Vec<vk::DescriptorPool>,
    draws: (&DrawList, &[DrawCmd]),
    secondaries: &[vk::CommandBuffer],
) -> Result<()> {
    let mut colors = Vec::new();
    let mut depth = None;
    let mut extent = None;
    for u in &pass.uses {
        let Physical::Image(img) = physical[u.resource] else {
            continue;
        };
        let range = vk::ImageSubresourceRange {
            aspect_mask: img.full_range().aspect_mask,
            base_mip_level: u.range.base_mip,
            level_count: u.range.mip_count,
            base_array_layer: u.range.base_layer,
            layer_count: u.range.layer_count,
        };
        let size = img.extent_2d();
        let mip_extent = vk::Extent2D {
            width: (size.width >> u.range.base_mip).max(1),
            height: (size.height >> u.range.base_mip).max(1),
        };
        match u.access {
            Access::ColorAttachment(load) => {
                colors.push(ColorTarget {
                    view: img.range_view(range)?,
                    format: img.format(),
                    load: match load {
                        LoadOp::Clear(c) => ColorLoad::Clear(c),
                        LoadOp::Load => ColorLoad::Load,
                        LoadOp::DontCare => ColorLoad::DontCare,
                    },
                    resolve: None,
                });
                extent.get_or_insert(mip_extent);
            }
            Access::ResolveTarget => {
                // The multisampled attachment declared just before.
                if let Some(c) = colors.last_mut() {
                    c.resolve = Some(img.range_view(range)?);
                }
            }
            Access::DepthAttachment(_) | Access::DepthRead if depth.is_none() => {
                let load = match u.access {
                    Access::DepthAttachment(DepthLoad::Clear(v)) => DepthLoadOp::Clear(v),
                    Access::DepthAttachment(DepthLoad::DontCare) => DepthLoadOp::DontCare,
                    _ => DepthLoadOp::Load,
                };
                // Stored when a later pass uses it.
                let store = desc.passes.iter().any(|q| {
                    q.uses
                        .iter()
                        .any(|v| v.resource == u.resource && !std::ptr::eq(q, pass))
                }) || desc.resources[u.resource].output.is_some();
                depth = Some(DepthTarget {
                    view: img.range_view(range)?,
                    format: img.format(),
                    load,
                    store,
                });
                extent.get_or_insert(mip_extent);
            }
            _ => {}
        }
    }
    let extent = extent.ok_or_else(|| GraphError::NoAttachment {
        pass: pass.name.clone(),
    })?;
    let mut rendering = rec.begin_rendering_with(&colors, depth, extent, !secondaries.is_empty());
    if !secondaries.is_empty() {
        // The draws were recorded on the recording threads.
        rendering.execute_secondaries(secondaries);
    } else if !draws.1.is_empty() {
        let (device, cmd, state) = rendering.raw_state();
        record_draws(device, cmd, state, draws.0, draws.1);
    }
    let mut cx = PassContext {
        graph,
        name: &pass.name,
        physical,
        history_valid,
        declared: &pass.uses,
        resources: &desc.resources,
        target: Target::Rendering(rendering),
        retained,
    };
    match record {
        Some(f) => f(&mut cx),
        None => Ok(()),
    }
}

/// Graph errors name their pass already; anything else keeps its kind and
/// gains the pass.
pub(in crate::graph) fn in_pass(e: Error, pass: &str) -> Error {
    match e {
        Error::Graph(_) | Error::InPass { .. } => e,
        other => Error::InPass {
            pass: pass.to_string(),
            source: Box::new(other),
        },
    }
}

//! What one declared draw asks of the frame, read off the draw alone: the
//! pipeline it needs, its vertex and index buffers, its share of the
//! uniform arena, how many sets it binds, and whether it fills its sets as
//! the draw before it did. The draw list's compiler (`draw_list`) puts
//! these together with the pipeline and descriptor caches.

use ash::vk;

use crate::error::{Error, Result};
use crate::graph::declare::desc::PassDesc;
use crate::graph::declare::draw::Draw;
use crate::pipeline::GraphicsPipelineDesc;

/// The most descriptor sets a declared draw's pipeline may use (Vulkan's
/// guaranteed `maxBoundDescriptorSets`).
pub const MAX_DRAW_SETS: usize = 4;
/// The most vertex buffers a declared draw's mesh may have.
pub const MAX_DRAW_VERTEX_BUFFERS: usize = 4;

/// Bytes a frame's per-draw uniform data takes in the arena, each draw's
/// window aligned to `align`.
pub(crate) fn arena_bytes<'d>(draws: impl Iterator<Item = &'d Draw<'d>>, align: u64) -> u64 {
    draws
        .filter_map(|d| d.uniform.as_ref())
        .map(|(_, data)| (data.len() as u64).div_ceil(align) * align)
        .sum()
}

/// The pipeline a declared draw of `pass` needs, given the pass's
/// attachment formats and sample count.
pub(crate) fn draw_desc<'d>(
    pass: &'d PassDesc,
    draw: &Draw<'d>,
    (colors, depth, samples): (&[vk::Format], Option<vk::Format>, u32),
) -> GraphicsPipelineDesc<'d> {
    let mut desc = GraphicsPipelineDesc::new(&pass.name, draw.vertex, draw.fragment)
        .topology(draw.mesh.topology)
        .cull(draw.cull)
        .front_face(draw.front_face);
    desc.vertex_bindings = draw.mesh.bindings.clone();
    desc.color_formats = colors.to_vec();
    desc.depth_format = depth;
    desc.samples = crate::graph::declare::desc::sample_flag(samples);
    desc.alpha_to_coverage = draw.alpha_to_coverage;
    desc.specialization = draw.specialization.clone();
    desc.blend = draw.blend;
    desc.depth_write = draw.depth_write;
    if let Some((name, _)) = &draw.uniform {
        desc.dynamic_uniforms.push(name.to_string());
    }
    desc
}

/// A declared draw binds at most [`MAX_DRAW_SETS`] sets.
#[inline]
pub(crate) fn check_set_count(
    layout: &crate::pipeline::ResourceLayout,
    pass: &PassDesc,
) -> Result<()> {
    if layout.sets.len() > MAX_DRAW_SETS {
        return Err(Error::InvalidInput {
            what: format!("a declared draw of pass '{}'", pass.name),
            why: format!(
                "its shaders use {} descriptor sets; a declared draw binds at most \
                 {MAX_DRAW_SETS} (merge sets, or record the draw in the pass's closure)",
                layout.sets.len()
            ),
        });
    }
    Ok(())
}

/// Whether `draw` fills its sets as `before` did: neither has uniform
/// data or a row, and both bind the same names to the same resources, in
/// order.
#[inline]
pub(crate) fn same_sets_source(before: &Draw<'_>, draw: &Draw<'_>) -> bool {
    before.uniform.is_none()
        && draw.uniform.is_none()
        && before.row.is_none()
        && draw.row.is_none()
        && before.bindings.len() == draw.bindings.len()
        && before
            .bindings
            .iter()
            .zip(draw.bindings.iter())
            .all(|((a, x), (b, y))| x.same_resource(y) && a == b)
}

/// The draw's mesh as vertex buffers (at most [`MAX_DRAW_VERTEX_BUFFERS`]),
/// index buffer and count.
pub(crate) type VertexInput = (
    [vk::Buffer; MAX_DRAW_VERTEX_BUFFERS],
    Option<(vk::Buffer, vk::IndexType)>,
    u32,
);

/// The draw's vertex and index buffers and its count.
#[inline]
pub(crate) fn vertex_input(draw: &Draw<'_>, pass: &PassDesc) -> Result<VertexInput> {
    let mesh = draw.mesh;
    if mesh.buffers.len() > MAX_DRAW_VERTEX_BUFFERS {
        return Err(Error::InvalidInput {
            what: format!("mesh '{}' of a draw in pass '{}'", mesh.name, pass.name),
            why: format!(
                "it has {} vertex buffers; a declared draw binds at most \
                 {MAX_DRAW_VERTEX_BUFFERS}",
                mesh.buffers.len()
            ),
        });
    }
    let mut vertex = [vk::Buffer::null(); MAX_DRAW_VERTEX_BUFFERS];
    for (v, b) in vertex.iter_mut().zip(&mesh.buffers) {
        *v = b.raw();
    }
    let (index, count) = match &mesh.indices {
        Some(i) => (Some((i.buffer.raw(), i.index_type)), i.count),
        None => (None, mesh.vertex_count),
    };
    Ok((vertex, index, count))
}

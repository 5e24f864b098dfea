//! Writing a declared draw's or dispatch's bindings, by name, into
//! descriptor sets of its pipeline's layout, kept until the frame ends.

use ash::vk;

use super::declare::ResourceId;
use super::declare::{BufferHandle, ImageHandle};
use super::pass_context::Physical;
use crate::context::Context;
use crate::descriptors::{DescriptorSetBuilder, FrameSet};
use crate::error::{Error, GraphError, Result};
use crate::memory::{Buffer, Image, Sampler};
use crate::pipeline::{LayoutSource, ResourceLayout};

/// What a named shader resource of a declared draw or dispatch is bound to.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Bound<'a> {
    /// A graph image (sampled or storage, as the shader declares it).
    GraphImage(ImageHandle),
    /// One mip level of a graph image, as a storage image.
    GraphImageLevel(ImageHandle, u32),
    /// A graph buffer (uniform or storage, read).
    GraphBuffer(BufferHandle),
    /// An image the application owns, sampled (in `SHADER_READ_ONLY_OPTIMAL`).
    Image(&'a Image),
    /// A buffer the application owns.
    Buffer(&'a Buffer),
    /// A sampler.
    Sampler(&'a Sampler),
}

/// The names `layout` declares, for an error that lists them.
pub(crate) fn declared_names(layout: &ResourceLayout) -> Vec<String> {
    layout
        .sets
        .iter()
        .flatten()
        .filter_map(|b| b.name.clone())
        .collect()
}

/// One descriptor set per set number the bindings name, written and
/// detached (its pool goes to `retained`, freed when the frame has ended).
pub(crate) fn write_sets(
    ctx: &Context,
    source: &dyn LayoutSource,
    pass: &str,
    bindings: &[(String, Bound<'_>)],
    physical: &[Physical<'_>],
    graph: u64,
    retained: &mut Vec<vk::DescriptorPool>,
) -> Result<Vec<FrameSet>> {
    let layout = source.resources();
    let mut sets: Vec<u32> = Vec::new();
    for (name, _) in bindings {
        let (set, _) = layout
            .find(name)
            .ok_or_else(|| GraphError::UnknownBinding {
                pass: pass.to_string(),
                name: name.clone(),
                declared: declared_names(layout),
            })?;
        if !sets.contains(&set) {
            sets.push(set);
        }
    }
    let lookup = |h_graph: u64, id: ResourceId| {
        if h_graph == graph {
            physical.get(id).copied()
        } else {
            None
        }
    };
    let foreign = |name: &str| -> Error {
        GraphError::ForeignBinding {
            pass: pass.to_string(),
            name: name.to_string(),
        }
        .into()
    };
    let mut out = Vec::with_capacity(sets.len());
    for set in sets {
        let mut builder = DescriptorSetBuilder::new(ctx, source, set);
        for (name, bound) in bindings {
            if layout.find(name).map(|(s, _)| s) != Some(set) {
                continue;
            }
            let name = name.as_str();
            builder = match *bound {
                Bound::GraphImage(h) => match lookup(h.graph, h.id) {
                    Some(Physical::Image(img)) => builder.image(name, img)?,
                    _ => return Err(foreign(name)),
                },
                Bound::GraphImageLevel(h, level) => match lookup(h.graph, h.id) {
                    Some(Physical::Image(img)) => builder.storage_level(name, img, level)?,
                    _ => return Err(foreign(name)),
                },
                Bound::GraphBuffer(h) => match lookup(h.graph, h.id) {
                    Some(Physical::Buffer(b)) => builder.buffer(name, b)?,
                    _ => return Err(foreign(name)),
                },
                Bound::Image(img) => builder.image(name, img)?,
                Bound::Buffer(b) => builder.buffer(name, b)?,
                Bound::Sampler(s) => builder.sampler(name, s)?,
            };
        }
        let (pool, frame_set) = builder.build()?.detach();
        retained.push(pool);
        out.push(frame_set);
    }
    Ok(out)
}

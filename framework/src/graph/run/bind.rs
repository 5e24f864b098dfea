//! Writing a declared draw's or dispatch's bindings, by name, into
//! descriptor sets of its pipeline's layout, kept until the frame ends.

use crate::context::Context;
use crate::descriptors::{DescriptorSetBuilder, FrameSet};
use crate::error::{Error, GraphError, Result};
use crate::graph::declare::bound::{declared_names, Bound, Named};
use crate::graph::declare::desc::ResourceId;
use crate::graph::declare::pass_context::Physical;
use crate::graph::run::descriptor_cache::{DescriptorCache, ResourceKey};
use crate::memory::{AccelerationStructure, Buffer, Image, Sampler};
use crate::pipeline::LayoutSource;

/// A binding with its graph handles resolved to this frame's resources.
#[derive(Clone, Copy)]
pub(crate) enum Resolved<'p> {
    Image(&'p Image),
    Level(&'p Image, u32),
    Buffer(&'p Buffer),
    /// A dynamic uniform buffer and the window its offsets move.
    Dynamic(&'p Buffer, u64),
    Sampler(&'p Sampler),
    Acceleration(&'p AccelerationStructure),
}

impl<'p> Resolved<'p> {
    /// What the persistent descriptor cache keys it by.
    pub(crate) fn key(&self) -> ResourceKey {
        match *self {
            Resolved::Image(i) => ResourceKey::Image(i.uid()),
            Resolved::Level(i, l) => ResourceKey::Level(i.uid(), l),
            Resolved::Buffer(b) => ResourceKey::Buffer(b.uid()),
            Resolved::Dynamic(b, r) => ResourceKey::Dynamic(b.uid(), r),
            Resolved::Sampler(s) => ResourceKey::Sampler(s.uid()),
            Resolved::Acceleration(a) => ResourceKey::Acceleration(a.uid()),
        }
    }

    /// Adds it to `builder` as `name`.
    pub(crate) fn write<'b>(
        &self,
        builder: DescriptorSetBuilder<'b>,
        name: &'b str,
    ) -> Result<DescriptorSetBuilder<'b>>
    where
        'p: 'b,
    {
        match *self {
            Resolved::Image(i) => builder.image(name, i),
            Resolved::Level(i, l) => builder.storage_level(name, i, l),
            Resolved::Buffer(b) => builder.buffer(name, b),
            Resolved::Dynamic(b, r) => builder.dynamic_buffer(name, b, r),
            Resolved::Sampler(s) => builder.sampler(name, s),
            Resolved::Acceleration(a) => builder.acceleration_structure(name, a),
        }
    }
}

/// `bound`, with graph handles looked up in this frame's `physical`
/// resources (of graph `graph`); `name` and `pass` for the error.
pub(crate) fn resolve<'p>(
    bound: &Bound<'p>,
    physical: &[Physical<'p>],
    graph: u64,
    pass: &str,
    name: &str,
) -> Result<Resolved<'p>> {
    let lookup = |h_graph: u64, id: ResourceId| {
        if h_graph == graph {
            physical.get(id).copied()
        } else {
            None
        }
    };
    let foreign = || -> Error {
        GraphError::ForeignBinding {
            pass: pass.to_string(),
            name: name.to_string(),
        }
        .into()
    };
    Ok(match *bound {
        Bound::GraphImage(h) => match lookup(h.graph, h.id) {
            Some(Physical::Image(img)) => Resolved::Image(img),
            _ => return Err(foreign()),
        },
        Bound::GraphImageLevel(h, level) => match lookup(h.graph, h.id) {
            Some(Physical::Image(img)) => Resolved::Level(img, level),
            _ => return Err(foreign()),
        },
        Bound::GraphBuffer(h) => match lookup(h.graph, h.id) {
            Some(Physical::Buffer(b)) => Resolved::Buffer(b),
            _ => return Err(foreign()),
        },
        Bound::Image(img) => Resolved::Image(img),
        Bound::Buffer(b) => Resolved::Buffer(b),
        Bound::Sampler(s) => Resolved::Sampler(s),
        Bound::Acceleration(a) => Resolved::Acceleration(a),
    })
}

/// One descriptor set per set number the bindings name, from the
/// runner's persistent cache (written when it holds none), marked used by
/// `frame`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn cached_sets(
    ctx: &Context,
    cache: &mut DescriptorCache,
    frame: u64,
    source: &dyn LayoutSource,
    pass: &str,
    bindings: &[Named<'_>],
    physical: &[Physical<'_>],
    graph: u64,
) -> Result<Vec<FrameSet>> {
    let layout = source.resources();
    let mut sets: Vec<u32> = Vec::new();
    for (name, _) in bindings {
        let (set, _) = layout
            .find(name)
            .ok_or_else(|| GraphError::UnknownBinding {
                pass: pass.to_string(),
                name: name.to_string(),
                declared: declared_names(layout),
            })?;
        if !sets.contains(&set) {
            sets.push(set);
        }
    }
    let mut out = Vec::with_capacity(sets.len());
    for set in sets {
        let mut resolved = Vec::new();
        let mut keys = Vec::new();
        for (name, bound) in bindings {
            match layout.find(name) {
                Some((s, b)) if s == set => {
                    let r = resolve(bound, physical, graph, pass, name)?;
                    keys.push((b.binding, r.key()));
                    resolved.push((name.as_str(), r));
                }
                _ => {}
            }
        }
        let declared = &layout.sets[set as usize];
        let raw = cache.get_or_write(declared, &keys, frame, |allocate| {
            let mut builder = DescriptorSetBuilder::new(ctx, source, set);
            for (name, r) in &resolved {
                builder = r.write(builder, name)?;
            }
            builder.build_with(|set_layout, _| allocate(set_layout))
        })?;
        out.push(FrameSet::new(raw, set, declared.clone()));
    }
    Ok(out)
}

//! What a pass needs of each subresource (all its uses of it combined),
//! and what the frame's end needs of each resource: shared by the barrier
//! placement and the verifier that checks it.

use std::collections::HashMap;

use ash::vk;

use crate::error::{GraphError, Result};
use crate::graph::declare::access::Access;
use crate::graph::declare::desc::{
    GraphDesc, Origin, Output, PassDesc, ResourceKind, ResourceState,
};

/// One subresource's use by a pass, its uses combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Need {
    pub(crate) stage: vk::PipelineStageFlags2,
    pub(crate) access: vk::AccessFlags2,
    pub(crate) layout: vk::ImageLayout,
    pub(crate) reads: bool,
    pub(crate) writes: bool,
}

impl Need {
    /// One use's need.
    pub(crate) fn of(a: Access) -> Need {
        Need {
            stage: a.stage(),
            access: a.access(),
            layout: a.layout(),
            reads: a.reads(),
            writes: a.writes(),
        }
    }
}

/// Per resource: mip levels, layers, and whether it is an image.
pub(crate) type Dims = (u32, u32, bool);

/// Every resource's [`Dims`] (a buffer is one subresource).
pub(crate) fn dims(desc: &GraphDesc) -> Vec<Dims> {
    desc.resources
        .iter()
        .map(|r| match r.kind {
            ResourceKind::Image(i) => (i.mip_levels, i.layers, true),
            ResourceKind::Buffer(_) => (1, 1, false),
        })
        .collect()
}

/// Each subresource `pass` uses, with its uses combined, into `out`
/// (cleared; `seen` is scratch): a scan of the few so far, or for a pass
/// of many uses a map, so thousands stay linear. Two layouts of one image
/// subresource in one pass are an error.
pub(crate) fn per_subresource(
    desc: &GraphDesc,
    pass: &PassDesc,
    dims: &[Dims],
    out: &mut Vec<(usize, usize, Need)>,
    seen: &mut HashMap<(usize, usize), usize>,
) -> Result<()> {
    out.clear();
    seen.clear();
    let many = pass.uses.len() > 16;
    for u in &pass.uses {
        let (mips, _, is_image) = dims[u.resource];
        let n = Need::of(u.access);
        for layer in u.range.base_layer..u.range.base_layer + u.range.layer_count {
            for mip in u.range.base_mip..u.range.base_mip + u.range.mip_count {
                let sub = (layer * mips + mip) as usize;
                let found = if many {
                    seen.get(&(u.resource, sub)).copied()
                } else {
                    out.iter()
                        .position(|(r, s, _)| *r == u.resource && *s == sub)
                };
                match found.map(|i| &mut out[i]) {
                    Some((_, _, m)) => {
                        if is_image && m.layout != n.layout {
                            return Err(GraphError::TwoLayouts {
                                pass: pass.name.clone(),
                                resource: desc.resources[u.resource].name.clone(),
                                mip,
                                layer,
                                first: m.layout,
                                second: n.layout,
                            }
                            .into());
                        }
                        m.stage |= n.stage;
                        m.access |= n.access;
                        m.reads |= n.reads;
                        m.writes |= n.writes;
                    }
                    None => {
                        if many {
                            seen.insert((u.resource, sub), out.len());
                        }
                        out.push((u.resource, sub, n));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Where the frame leaves resource `r` (`None`: wherever its last pass
/// did): a readback's copy source, a presented image, an export's state,
/// an import as it came (one imported as `UNDEFINED`, contents not wanted,
/// stays put, since no image can be moved to `UNDEFINED`), a history image
/// in its pair's boundary state (`history`).
pub(crate) fn frame_end(
    desc: &GraphDesc,
    r: usize,
    is_image: bool,
    history: &[ResourceState],
) -> Option<ResourceState> {
    let res = &desc.resources[r];
    match (res.output, res.origin) {
        (Some(Output::Readback), _) => Some(ResourceState {
            layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            stage: vk::PipelineStageFlags2::COPY,
            access: vk::AccessFlags2::TRANSFER_READ,
        }),
        (Some(Output::Present), _) => Some(ResourceState {
            layout: vk::ImageLayout::PRESENT_SRC_KHR,
            stage: vk::PipelineStageFlags2::NONE,
            access: vk::AccessFlags2::NONE,
        }),
        (Some(Output::Export(s)), _) => s,
        (None, Origin::Imported(s)) if is_image && s.layout == vk::ImageLayout::UNDEFINED => None,
        (None, Origin::Imported(s)) => Some(s),
        (_, Origin::History(pair, _)) => Some(history[pair]),
        (None, Origin::Transient) => None,
    }
}

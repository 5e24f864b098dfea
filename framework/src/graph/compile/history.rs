//! History images across the frame boundary: the one state both images of
//! a pair are left in at the end of every frame, and found in at the start
//! of the next, so that a graph of one shape compiles to one plan every
//! frame.

use ash::vk;

use crate::graph::declare::desc::{GraphDesc, PassId, ResourceState};

/// Per history pair, the state both its images end each frame in (and so
/// start the next in): the layout of the first read of `previous`, with
/// the stages and accesses of every read of it, so the next frame's reads
/// need no barrier and its first write waits for all of them. A pair whose
/// `previous` no pass reads keeps `current` in the layout and stage of its
/// last use, as a read (`GENERAL`, all commands, when it is not used
/// either).
pub fn boundary_states(desc: &GraphDesc, order: &[PassId]) -> Vec<ResourceState> {
    desc.histories
        .iter()
        .map(|h| {
            let mut state: Option<ResourceState> = None;
            let mut last_current = None;
            for &p in order {
                for u in &desc.passes[p].uses {
                    if u.resource == h.previous {
                        let s = state.get_or_insert(ResourceState {
                            layout: u.access.layout(),
                            stage: vk::PipelineStageFlags2::NONE,
                            access: vk::AccessFlags2::NONE,
                        });
                        s.stage |= u.access.stage();
                        s.access |= u.access.access();
                    } else if u.resource == h.current {
                        last_current = Some(u.access);
                    }
                }
            }
            state.unwrap_or_else(|| match last_current {
                Some(a) => ResourceState {
                    layout: a.layout(),
                    stage: a.stage(),
                    access: if a.writes() {
                        vk::AccessFlags2::NONE
                    } else {
                        a.access()
                    },
                },
                None => ResourceState {
                    layout: vk::ImageLayout::GENERAL,
                    stage: vk::PipelineStageFlags2::ALL_COMMANDS,
                    access: vk::AccessFlags2::NONE,
                },
            })
        })
        .collect()
}

/// Per history pair, the stages and accesses of the first use of
/// `current` (the image that is `previous` now, next frame): a transition
/// of `previous` back to the boundary layout at the frame's end is made
/// visible to them too, so next frame's first write does not race it.
pub fn first_current_uses(
    desc: &GraphDesc,
    order: &[PassId],
) -> Vec<(vk::PipelineStageFlags2, vk::AccessFlags2)> {
    desc.histories
        .iter()
        .map(|h| {
            order
                .iter()
                .find_map(|&p| {
                    let uses = desc.passes[p]
                        .uses
                        .iter()
                        .filter(|u| u.resource == h.current);
                    uses.fold(None, |acc: Option<(_, _)>, u| {
                        let (s, a) = acc.unwrap_or_default();
                        Some((s | u.access.stage(), a | u.access.access()))
                    })
                })
                .unwrap_or_default()
        })
        .collect()
}

//! The synchronization2 barriers between uses: per resource, and per
//! subresource range for images, batched into one list per pass.
//!
//! Rules: a layout change, or anything after a write, needs a barrier from
//! the last write (or, for a layout change, also the reads since) to the new
//! use; two reads in the same layout need none (unless the write before
//! them was not yet made visible to the second reader's stage); a write
//! after reads needs an execution dependency only. A transient's first use
//! starts from `UNDEFINED`; when it reuses another transient's bytes, its
//! barrier waits for that one's last use (the aliasing barrier).

use ash::vk;

use crate::error::Result;
use crate::graph::compile::memory::{Lifetime, Occupancy, Placement};
use crate::graph::declare::desc::{GraphDesc, HistoryRole, Origin, PassId, ResourceState};

/// The tracked state of one subresource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SubState {
    layout: vk::ImageLayout,
    write_stage: vk::PipelineStageFlags2,
    write_access: vk::AccessFlags2,
    read_stages: vk::PipelineStageFlags2,
    /// Stages the last write has been made visible to.
    visible: vk::PipelineStageFlags2,
    defined: bool,
    /// The stages that the last layout transition (by a read since the
    /// last write) is ordered before: a later reader in another stage
    /// waits for them too, or it could race the transition.
    transition_chain: vk::PipelineStageFlags2,
}

use crate::graph::compile::needs::{self, Need};

use crate::graph::compile::barrier::merge;
pub use crate::graph::compile::barrier::Barrier;
use crate::graph::compile::queues::{Key, Lane, LaneTracker, Point, Queues};

/// Every access bit that writes.
pub(crate) const WRITE_BITS: vk::AccessFlags2 = vk::AccessFlags2::from_raw(
    vk::AccessFlags2::SHADER_WRITE.as_raw()
        | vk::AccessFlags2::SHADER_STORAGE_WRITE.as_raw()
        | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::TRANSFER_WRITE.as_raw()
        | vk::AccessFlags2::HOST_WRITE.as_raw()
        | vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR.as_raw()
        | vk::AccessFlags2::MEMORY_WRITE.as_raw(),
);

fn initial(origin: Origin, history: &[ResourceState]) -> SubState {
    match origin {
        Origin::History(pair, _) => initial(Origin::Imported(history[pair]), history),
        Origin::Transient => SubState {
            layout: vk::ImageLayout::UNDEFINED,
            write_stage: vk::PipelineStageFlags2::NONE,
            write_access: vk::AccessFlags2::NONE,
            read_stages: vk::PipelineStageFlags2::NONE,
            visible: vk::PipelineStageFlags2::NONE,
            defined: false,
            transition_chain: vk::PipelineStageFlags2::NONE,
        },
        Origin::Imported(s) => {
            let writes = s.access.intersects(WRITE_BITS);
            SubState {
                layout: s.layout,
                write_stage: if writes {
                    s.stage
                } else {
                    vk::PipelineStageFlags2::NONE
                },
                write_access: s.access & WRITE_BITS,
                read_stages: if writes {
                    vk::PipelineStageFlags2::NONE
                } else {
                    s.stage
                },
                visible: vk::PipelineStageFlags2::NONE,
                defined: true,
                transition_chain: vk::PipelineStageFlags2::NONE,
            }
        }
    }
}

/// The barrier one subresource needs before `need`, if any.
fn barrier_for(s: &SubState, need: &Need, is_image: bool) -> Option<Key> {
    let layout_change = is_image && s.layout != need.layout;
    let written =
        s.write_access != vk::AccessFlags2::NONE || s.write_stage != vk::PipelineStageFlags2::NONE;
    if layout_change {
        return Some((
            s.write_stage | s.read_stages,
            s.write_access,
            need.stage,
            need.access,
            s.layout,
            need.layout,
            None,
        ));
    }
    let layout = if is_image {
        need.layout
    } else {
        vk::ImageLayout::UNDEFINED
    };
    if need.writes {
        if s.read_stages != vk::PipelineStageFlags2::NONE {
            if need.reads && written && !s.visible.contains(need.stage) {
                // A read-write after reads in other stages: its read needs
                // the write visible, its write waits for the reads.
                return Some((
                    s.write_stage | s.read_stages | s.transition_chain,
                    s.write_access,
                    need.stage,
                    need.access,
                    layout,
                    layout,
                    None,
                ));
            }
            // Write after read: an execution dependency is enough.
            return Some((
                s.read_stages,
                vk::AccessFlags2::NONE,
                need.stage,
                vk::AccessFlags2::NONE,
                layout,
                layout,
                None,
            ));
        }
        if written {
            return Some((
                s.write_stage,
                s.write_access,
                need.stage,
                need.access,
                layout,
                layout,
                None,
            ));
        }
        return None;
    }
    // A layout transition by a read since the last write is a write too:
    // a reader in another stage waits for it (a compute read's transition
    // to GENERAL, then a ray-tracing read in GENERAL).
    let transitioned = s.transition_chain != vk::PipelineStageFlags2::NONE;
    if (written || transitioned) && !s.visible.contains(need.stage) {
        return Some((
            s.write_stage | s.transition_chain,
            s.write_access,
            need.stage,
            need.access,
            layout,
            layout,
            None,
        ));
    }
    None
}

fn apply(s: &mut SubState, need: &Need, is_image: bool) {
    let layout_changed = is_image && s.layout != need.layout;
    if is_image {
        s.layout = need.layout;
    }
    s.defined = true;
    if need.writes {
        s.write_stage = need.stage;
        s.write_access = need.access & WRITE_BITS;
        s.read_stages = vk::PipelineStageFlags2::NONE;
        s.visible = vk::PipelineStageFlags2::NONE;
        s.transition_chain = vk::PipelineStageFlags2::NONE;
    } else {
        if layout_changed {
            // The transition is a write, made visible to this reader only.
            s.visible = need.stage;
            s.transition_chain = need.stage;
        } else {
            s.visible |= need.stage;
        }
        s.read_stages |= need.stage;
    }
}

/// Per pass (in `order`), the barriers recorded before it; then the barriers
/// that leave outputs where they go (readback, present, export) and history
/// images in their boundary state (`history`, per pair:
/// [`history::boundary_states`](crate::graph::compile::history::boundary_states)).
///
/// With an async lane (`queues`, `lanes` per position), it also returns
/// the dependencies that cross lanes and, between queue families, moves
/// ownership: a release after the other lane's last use, an acquire in
/// place of the barrier.
pub fn compute(
    desc: &GraphDesc,
    order: &[PassId],
    lifetimes: &[Option<Lifetime>],
    placements: &[Option<Placement>],
    history: &[ResourceState],
    (lanes, queues): (&[Lane], &Queues),
) -> Result<Computed> {
    let dims = needs::dims(desc);
    let mut states: Vec<Vec<SubState>> = desc
        .resources
        .iter()
        .zip(&dims)
        .map(|(r, &(m, l, _))| vec![initial(r.origin, history); (m * l) as usize])
        .collect();
    // The last use of each resource: its stages and the writes among them.
    let mut last_use: Vec<(vk::PipelineStageFlags2, vk::AccessFlags2)> =
        vec![(vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE); desc.resources.len()];
    let mut occupancy = Occupancy::default();
    let mut started = vec![false; desc.resources.len()];
    // Per transient, whose bytes it reuses: every subresource's first use
    // waits for them.
    let mut occupants_of: Vec<Vec<usize>> = vec![Vec::new(); desc.resources.len()];
    let mut per_pass = Vec::with_capacity(order.len());
    let sub_counts: Vec<usize> = dims.iter().map(|&(m, l, _)| (m * l) as usize).collect();
    let mut tracker = LaneTracker::new(desc, &sub_counts, order.len(), queues);
    let next_writes = if desc.histories.is_empty() {
        Vec::new()
    } else {
        crate::graph::compile::history::first_current_uses(desc, order)
    };
    // Reused by every pass.
    let mut needs: Vec<(usize, usize, Need)> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    let mut keyed: Vec<(usize, usize, Key)> = Vec::new();
    for (pos, &p) in order.iter().enumerate() {
        let pass = &desc.passes[p];
        let lane = lanes.get(pos).copied().unwrap_or_default();
        needs::per_subresource(desc, pass, &dims, &mut needs, &mut seen)?;
        keyed.clear();
        for (r, sub, need) in &needs {
            let is_image = dims[*r].2;
            let state = &mut states[*r][*sub];
            let mut key = barrier_for(state, need, is_image);
            // First use of a transient that reuses another's bytes.
            let first_use = !started[*r] && desc.resources[*r].origin == Origin::Transient;
            if let (true, Some(place)) = (first_use, placements[*r]) {
                started[*r] = true;
                occupants_of[*r] = occupancy.take_over(*r, place);
                tracker.handover(&occupants_of[*r], Point::Pass(pos), lane);
            }
            let occupants = &occupants_of[*r];
            let transient = desc.resources[*r].origin == Origin::Transient;
            if !state.defined && transient && !occupants.is_empty() {
                let (stage, access) = occupants.iter().fold(
                    (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE),
                    |(s, a), &q| (s | last_use[q].0, a | last_use[q].1),
                );
                let layout = if is_image {
                    need.layout
                } else {
                    vk::ImageLayout::UNDEFINED
                };
                key = Some((
                    stage,
                    access,
                    need.stage,
                    need.access,
                    vk::ImageLayout::UNDEFINED,
                    layout,
                    None,
                ));
            }
            if tracker.needs_transfer(*r, *sub, lane) {
                // The acquire makes everything visible on the new queue.
                key = Some(match key {
                    Some(k) => (k.0, k.1, need.stage, need.access, k.4, k.5, k.6),
                    None => transfer_only(state, need, is_image),
                });
            }
            let pending = (
                state.write_stage | state.read_stages | state.transition_chain,
                state.write_access,
            );
            let key = tracker.access(
                (*r, *sub),
                Point::Pass(pos),
                lane,
                (need.writes, pending),
                key,
            );
            if let Some(k) = key {
                keyed.push((*r, *sub, k));
            }
            apply(state, need, is_image);
            if key.is_some_and(|k| k.6.is_some()) && !need.writes {
                // On this queue the data arrived with the acquire, ordered
                // before this use's stages only: later readers chain
                // through them, as after a layout transition; what the
                // other queue's readers saw is not visible here.
                state.transition_chain |= need.stage;
                state.visible = need.stage;
            }
            // What a transient taking over these bytes waits for: the last
            // write (the reads before it are ordered before it), or every
            // read since it, whatever its stage (the first read is ordered
            // after the write, so its stage covers the write; reads in two
            // stages need no barrier between them, so the later one's
            // stage alone would not cover the earlier).
            let (stages, writes) = last_use[*r];
            last_use[*r] = if need.writes {
                (need.stage, need.access & WRITE_BITS)
            } else if writes.is_empty() {
                (stages | need.stage, vk::AccessFlags2::NONE)
            } else {
                (need.stage, vk::AccessFlags2::NONE)
            };
        }
        per_pass.push(merge(&mut keyed, &dims));
    }
    // Outputs.
    let mut keyed = Vec::new();
    for (r, res) in desc.resources.iter().enumerate() {
        if lifetimes[r].is_none() {
            continue;
        }
        let target = needs::frame_end(desc, r, dims[r].2, history);
        let Some(t) = target else { continue };
        let is_image = dims[r].2;
        for (sub, state) in states[r].iter_mut().enumerate() {
            let need = Need {
                stage: t.stage,
                access: t.access,
                layout: if is_image {
                    t.layout
                } else {
                    vk::ImageLayout::UNDEFINED
                },
                reads: true,
                writes: t.access.intersects(WRITE_BITS),
            };
            let mut key = barrier_for(state, &need, is_image);
            if let Some(k) = &mut key {
                if let (Origin::History(pair, HistoryRole::Previous), true) =
                    (res.origin, k.4 != k.5)
                {
                    // This image is next frame's `current`: its first
                    // write must not race the transition.
                    k.2 |= next_writes[pair].0;
                    k.3 |= next_writes[pair].1;
                }
            }
            if tracker.needs_transfer(r, sub, Lane::Main) {
                key = Some(match key {
                    Some(k) => (k.0, k.1, need.stage, need.access, k.4, k.5, k.6),
                    None => transfer_only(state, &need, is_image),
                });
            }
            let pending = (
                state.write_stage | state.read_stages | state.transition_chain,
                state.write_access,
            );
            let key = tracker.access(
                (r, sub),
                Point::End,
                Lane::Main,
                (need.writes, pending),
                key,
            );
            if let Some(k) = key {
                keyed.push((r, sub, k));
            }
            apply(state, &need, is_image);
        }
    }
    let final_barriers = merge(&mut keyed, &dims);
    let releases = tracker
        .releases
        .iter_mut()
        .map(|k| merge(k, &dims))
        .collect();
    let start_releases = merge(&mut tracker.start_releases, &dims);
    Ok(Computed {
        per_pass,
        final_barriers,
        releases,
        start_releases,
        deps: tracker.deps,
    })
}

/// What [`compute`] finds.
#[derive(Debug, Clone, PartialEq)]
pub struct Computed {
    /// Per position, the barriers before the pass.
    pub per_pass: Vec<Vec<Barrier>>,
    /// After the last pass, on the main lane.
    pub final_barriers: Vec<Barrier>,
    /// Per position, the ownership releases after the pass (empty without
    /// an async lane of another family).
    pub releases: Vec<Vec<Barrier>>,
    /// Releases at the frame's start, on the main lane.
    pub start_releases: Vec<Barrier>,
    /// Dependencies between accesses on different lanes.
    pub deps: Vec<(Point, Point)>,
}

/// The barrier an ownership transfer rides on when the use needed none:
/// an execution dependency from the subresource's last accesses.
fn transfer_only(s: &SubState, need: &Need, is_image: bool) -> Key {
    let layout = if is_image {
        s.layout
    } else {
        vk::ImageLayout::UNDEFINED
    };
    (
        s.write_stage | s.read_stages,
        s.write_access,
        need.stage,
        need.access,
        layout,
        layout,
        None,
    )
}

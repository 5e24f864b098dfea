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
    let mut walk = Walk::new(desc, &dims, history, order.len(), queues);
    let next_writes = if desc.histories.is_empty() {
        Vec::new()
    } else {
        crate::graph::compile::history::first_current_uses(desc, order)
    };
    let mut per_pass = Vec::with_capacity(order.len());
    // Reused by every pass.
    let mut needs: Vec<(usize, usize, Need)> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    let mut keyed: Vec<(usize, usize, Key)> = Vec::new();
    for (pos, &p) in order.iter().enumerate() {
        let lane = lanes.get(pos).copied().unwrap_or_default();
        needs::per_subresource(desc, &desc.passes[p], &dims, &mut needs, &mut seen)?;
        keyed.clear();
        for (r, sub, need) in &needs {
            if let Some(k) = walk.pass_use((*r, *sub), need, (pos, lane), placements[*r]) {
                keyed.push((*r, *sub, k));
            }
        }
        per_pass.push(merge(&mut keyed, &dims));
    }
    let mut keyed = walk.frame_end(lifetimes, history, &next_writes);
    let final_barriers = merge(&mut keyed, &dims);
    let mut tracker = walk.tracker;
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

/// The walk over the order: every subresource's state, what each
/// resource's last use was, whose bytes each transient took over, and the
/// lanes' ownership.
struct Walk<'d> {
    desc: &'d GraphDesc,
    /// Per resource: mip levels, array layers, whether an image.
    dims: &'d [(u32, u32, bool)],
    states: Vec<Vec<SubState>>,
    /// The last use of each resource: its stages and the writes among them.
    last_use: Vec<(vk::PipelineStageFlags2, vk::AccessFlags2)>,
    occupancy: Occupancy,
    started: Vec<bool>,
    /// Per transient, whose bytes it reuses: every subresource's first use
    /// waits for them.
    occupants_of: Vec<Vec<usize>>,
    tracker: LaneTracker,
}

impl<'d> Walk<'d> {
    fn new(
        desc: &'d GraphDesc,
        dims: &'d [(u32, u32, bool)],
        history: &[ResourceState],
        passes: usize,
        queues: &Queues,
    ) -> Self {
        let states = desc
            .resources
            .iter()
            .zip(dims)
            .map(|(r, &(m, l, _))| vec![initial(r.origin, history); (m * l) as usize])
            .collect();
        let sub_counts: Vec<usize> = dims.iter().map(|&(m, l, _)| (m * l) as usize).collect();
        let n = desc.resources.len();
        Walk {
            desc,
            dims,
            states,
            last_use: vec![(vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE); n],
            occupancy: Occupancy::default(),
            started: vec![false; n],
            occupants_of: vec![Vec::new(); n],
            tracker: LaneTracker::new(desc, &sub_counts, passes, queues),
        }
    }

    /// The barrier before the pass at `pos` (on `lane`) uses subresource
    /// `(r, sub)` as `need`, if one is needed; the state moves on.
    fn pass_use(
        &mut self,
        (r, sub): (usize, usize),
        need: &Need,
        (pos, lane): (usize, Lane),
        placement: Option<Placement>,
    ) -> Option<Key> {
        let is_image = self.dims[r].2;
        let transient = self.desc.resources[r].origin == Origin::Transient;
        // First use of a transient that reuses another's bytes.
        if let (true, Some(place)) = (!self.started[r] && transient, placement) {
            self.started[r] = true;
            self.occupants_of[r] = self.occupancy.take_over(r, place);
            self.tracker
                .handover(&self.occupants_of[r], Point::Pass(pos), lane);
        }
        let state = &self.states[r][sub];
        let mut key = barrier_for(state, need, is_image);
        if !state.defined && transient && !self.occupants_of[r].is_empty() {
            key = Some(self.takeover(r, need, is_image));
        }
        let key = self.transfer_and_track((r, sub), need, (Point::Pass(pos), lane), key);
        let state = &mut self.states[r][sub];
        apply(state, need, is_image);
        if key.is_some_and(|k| k.6.is_some()) && !need.writes {
            // On this queue the data arrived with the acquire, ordered
            // before this use's stages only: later readers chain through
            // them, as after a layout transition; what the other queue's
            // readers saw is not visible here.
            state.transition_chain |= need.stage;
            state.visible = need.stage;
        }
        // What a transient taking over these bytes waits for: the last
        // write (the reads before it are ordered before it), or every read
        // since it, whatever its stage (the first read is ordered after the
        // write, so its stage covers the write; reads in two stages need no
        // barrier between them, so the later one's stage alone would not
        // cover the earlier).
        let (stages, writes) = self.last_use[r];
        self.last_use[r] = if need.writes {
            (need.stage, need.access & WRITE_BITS)
        } else if writes.is_empty() {
            (stages | need.stage, vk::AccessFlags2::NONE)
        } else {
            (need.stage, vk::AccessFlags2::NONE)
        };
        key
    }

    /// The aliasing barrier of transient `r`'s first use: from the last
    /// uses of every resource whose bytes it took over, out of
    /// `UNDEFINED`.
    fn takeover(&self, r: usize, need: &Need, is_image: bool) -> Key {
        let (stage, access) = self.occupants_of[r].iter().fold(
            (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE),
            |(s, a), &q| (s | self.last_use[q].0, a | self.last_use[q].1),
        );
        let layout = if is_image {
            need.layout
        } else {
            vk::ImageLayout::UNDEFINED
        };
        (
            stage,
            access,
            need.stage,
            need.access,
            vk::ImageLayout::UNDEFINED,
            layout,
            None,
        )
    }

    /// `key` with a queue-family acquire where `(r, sub)` changes lanes
    /// (the acquire makes everything visible on the new queue), passed
    /// through the lane tracker (which records cross-lane dependencies and
    /// releases).
    fn transfer_and_track(
        &mut self,
        (r, sub): (usize, usize),
        need: &Need,
        (point, lane): (Point, Lane),
        key: Option<Key>,
    ) -> Option<Key> {
        let state = &self.states[r][sub];
        let mut key = key;
        if self.tracker.needs_transfer(r, sub, lane) {
            key = Some(match key {
                Some(k) => (k.0, k.1, need.stage, need.access, k.4, k.5, k.6),
                None => transfer_only(state, need, self.dims[r].2),
            });
        }
        let pending = (
            state.write_stage | state.read_stages | state.transition_chain,
            state.write_access,
        );
        self.tracker
            .access((r, sub), point, lane, (need.writes, pending), key)
    }

    /// The barriers after the last pass that leave each live resource in
    /// its frame-end state (outputs where they go, history images in their
    /// boundary state; `next_writes`: each history pair's first write of
    /// `current` next frame).
    fn frame_end(
        &mut self,
        lifetimes: &[Option<Lifetime>],
        history: &[ResourceState],
        next_writes: &[(vk::PipelineStageFlags2, vk::AccessFlags2)],
    ) -> Vec<(usize, usize, Key)> {
        let mut keyed = Vec::new();
        for (r, res) in self.desc.resources.iter().enumerate() {
            if lifetimes[r].is_none() {
                continue;
            }
            let is_image = self.dims[r].2;
            let Some(t) = needs::frame_end(self.desc, r, is_image, history) else {
                continue;
            };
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
            for sub in 0..self.states[r].len() {
                let mut key = barrier_for(&self.states[r][sub], &need, is_image);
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
                let key = self.transfer_and_track((r, sub), &need, (Point::End, Lane::Main), key);
                if let Some(k) = key {
                    keyed.push((r, sub, k));
                }
                apply(&mut self.states[r][sub], &need, is_image);
            }
        }
        keyed
    }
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

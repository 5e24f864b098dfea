//! A proof that a plan's barriers cover every hazard: the plan's accesses
//! and barriers replayed per subresource, in execution order, with the
//! synchronization2 rules of execution and memory dependencies.
//!
//! Each subresource keeps its pending accesses: the last write (and the
//! stages it is ordered before, whether it was made available, and to
//! which stages and accesses it was made visible) and the reads since. A
//! barrier on the resource extends the ordering of every pending access in
//! its first scope (stages named or logically earlier, or chained through
//! an earlier barrier), makes a write in its first access scope available,
//! and makes available writes visible to its second access scope. A layout
//! transition must be ordered after every pending access and is itself a
//! write. A use then needs: its layout; after a write, to be ordered after
//! it with the write visible to each of its accesses (read after write,
//! write after write); a write, to be ordered after every read since (write
//! after read). A transient that takes over another's bytes inherits that
//! one's pending accesses (the aliasing handover). The frame's end checks
//! each output's and import's final state; with history images, a second
//! frame is replayed with the pair swapped, across the boundary.
//!
//! The check credits a resource's hazards to that resource's own barriers
//! only (memory dependencies are per resource anyway; an execution
//! dependency that only another resource's barrier happens to provide is
//! reported), so it is linear in the plan's size.

use crate::error::{GraphError, Result};
use crate::graph::compile::barriers::{Barrier, WRITE_BITS};
use crate::graph::compile::memory::Occupancy;
use crate::graph::compile::plan::Plan;
use crate::graph::declare::desc::{GraphDesc, HistoryRole, Origin, Output, ResourceKind};

mod scopes;
mod state;

use crate::graph::compile::needs;
use crate::graph::compile::queues::{Lane, Submission};
use scopes::{second_scope, Accesses, Stages};
use state::{
    apply_barrier, by, check_use, in_first_scope, prepared, start, transient, By, Need, Queue, Sub,
    Where, Write,
};

fn unsynchronized(
    desc: &GraphDesc,
    plan: &Plan,
    (r, sub): (usize, usize),
    at: Where,
    why: String,
) -> crate::Error {
    let pass = |pos: usize| &desc.passes[plan.order[pos]].name;
    let at = match at {
        Where::Before(pos) => format!("in the barriers before pass '{}'", pass(pos)),
        Where::In(pos) => format!("in pass '{}'", pass(pos)),
        Where::After(pos) => format!("in the releases after pass '{}'", pass(pos)),
        Where::FrameStart => "in the releases at the frame's start".to_string(),
        Where::AfterLast => "in the barriers after the last pass".to_string(),
        Where::End => "at the frame's end".to_string(),
    };
    let why = why.replace("pass #", "pass at position ");
    let (mip, layer) = match desc.resources[r].kind {
        ResourceKind::Image(info) => (sub as u32 % info.mip_levels, sub as u32 / info.mip_levels),
        ResourceKind::Buffer(_) => (0, 0),
    };
    GraphError::Unsynchronized {
        resource: desc.resources[r].name.clone(),
        mip,
        layer,
        at,
        why,
    }
    .into()
}

/// Which barriers order a resource's accesses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Chains {
    /// The resource's own barriers (linear in the plan's size; what
    /// [`verify`] does).
    Own,
    /// Every barrier, of any resource, as Vulkan's execution dependencies
    /// do (quadratic: a reference for tests, which tell a barrier that is
    /// really needed from one another resource's barrier happens to
    /// cover).
    Every,
}

/// Replays `plan` over `desc` and returns the first hazard no barrier
/// covers, naming the resource, the subresource, where and why.
pub fn verify(desc: &GraphDesc, plan: &Plan) -> Result<()> {
    verify_with(desc, plan, Chains::Own)
}

/// [`verify`], crediting execution dependencies as `chains` says.
pub fn verify_with(desc: &GraphDesc, plan: &Plan, chains: Chains) -> Result<()> {
    let dims = needs::dims(desc);
    let fresh = |r: usize, first_frame: bool| -> Vec<Sub> {
        let (m, l, _) = dims[r];
        // A swapchain image is acquired, and a new history image made, by
        // the main lane's first submission (value 1); other imports
        // finished with an earlier frame (value 0).
        let sub = match desc.resources[r].origin {
            Origin::Transient => transient(),
            Origin::Imported(s) if desc.resources[r].output == Some(Output::Present) => {
                start(s).made_by_first_submission()
            }
            Origin::Imported(s) => start(s),
            Origin::History(pair, _) if first_frame => {
                prepared(plan.history_states[pair].layout).made_by_first_submission()
            }
            Origin::History(pair, _) => start(plan.history_states[pair]),
        };
        vec![sub; (m * l) as usize]
    };
    let mut states: Vec<Vec<Sub>> = (0..desc.resources.len()).map(|r| fresh(r, true)).collect();
    let frames = if desc.histories.is_empty() { 1 } else { 2 };
    for frame in 0..frames {
        if frame == 1 {
            // The next frame: history pairs swap; everything else starts
            // again.
            let mut next: Vec<Vec<Sub>> =
                (0..desc.resources.len()).map(|r| fresh(r, false)).collect();
            for h in &desc.histories {
                next[h.previous] = states[h.current].drain(..).map(Sub::next_frame).collect();
                next[h.current] = states[h.previous].drain(..).map(Sub::next_frame).collect();
            }
            states = next;
        }
        replay_frame(desc, plan, &dims, &mut states, chains)?;
    }
    Ok(())
}

fn replay_frame(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    chains: Chains,
) -> Result<()> {
    let mut occupancy = Occupancy::default();
    let mut started = vec![false; desc.resources.len()];
    let mut needs: Vec<(usize, usize, Need)> = Vec::new();
    let mut seen: std::collections::HashMap<(usize, usize), usize> =
        std::collections::HashMap::new();
    let families = [
        plan.queues.main_family,
        plan.queues.async_family.unwrap_or(plan.queues.main_family),
    ];
    let submissions: &[Submission] = &plan.submissions;

    let first_main = submissions.iter().position(|s| s.lane == Lane::Main);
    let last_main = submissions.iter().rposition(|s| s.lane == Lane::Main);
    // Per lane: the other's value it has waited for, its own value known
    // complete, and per submission value what it knew of the other lane.
    let mut known = [0u64; 2];
    let mut own_done = [0u64; 2];
    let mut knew: [Vec<u64>; 2] = [vec![0], vec![0]];
    for (index, submission) in submissions.iter().enumerate() {
        let lane = submission.lane;
        let (me, other) = if lane == Lane::Async { (1, 0) } else { (0, 1) };
        if let Some(w) = submission.wait {
            known[me] = known[me].max(w);
            let round_trip = knew[other].get(w as usize).copied().unwrap_or(0);
            own_done[me] = own_done[me].max(round_trip);
        }
        let v = submission.value as usize;
        if knew[me].len() <= v {
            knew[me].resize(v + 1, 0);
        }
        knew[me][v] = known[me];
        let q = Queue {
            lane,
            value: submission.value,
            known: known[me],
            own_done: own_done[me],
            families,
        };
        if Some(index) == first_main {
            batch(
                desc,
                plan,
                dims,
                states,
                &plan.start_releases,
                Where::FrameStart,
                chains,
                &q,
            )?;
        }
        for pos in submission.passes.clone() {
            let pass = &desc.passes[plan.order[pos]];
            // Transients starting here inherit the pending accesses of the
            // bytes they take over.
            for u in &pass.uses {
                let r = u.resource;
                if started[r] || desc.resources[r].origin != Origin::Transient {
                    continue;
                }
                started[r] = true;
                let Some(place) = plan.placements[r] else {
                    continue;
                };
                for o in occupancy.take_over(r, place) {
                    let inherited: Vec<Sub> = states[o].clone();
                    for sub in states[r].iter_mut() {
                        for s in &inherited {
                            if let Some(w) = &s.write {
                                inherit_write(sub, w);
                            }
                            sub.reads.extend(s.reads.iter().cloned());
                        }
                    }
                }
            }
            batch(
                desc,
                plan,
                dims,
                states,
                &plan.barriers[pos],
                Where::Before(pos),
                chains,
                &q,
            )?;
            needs::per_subresource(desc, pass, dims, &mut needs, &mut seen)?;
            for &(r, sub, n) in &needs {
                check_use(&mut states[r][sub], &n, By::Pass(pos), dims[r].2, &q)
                    .map_err(|why| unsynchronized(desc, plan, (r, sub), Where::In(pos), why))?;
            }
            if let Some(releases) = plan.releases.get(pos) {
                batch(
                    desc,
                    plan,
                    dims,
                    states,
                    releases,
                    Where::After(pos),
                    chains,
                    &q,
                )?;
            }
        }
        if Some(index) == last_main {
            batch(
                desc,
                plan,
                dims,
                states,
                &plan.final_barriers,
                Where::AfterLast,
                chains,
                &q,
            )?;
            end_of_frame(desc, plan, dims, states, &q)?;
        }
    }
    Ok(())
}

/// What the frame's end needs of each resource: outputs where they go,
/// imports as they came, history images in their boundary state, all owned
/// by the main queue.
fn end_of_frame(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    q: &Queue,
) -> Result<()> {
    for (r, res) in desc.resources.iter().enumerate() {
        if plan.lifetimes[r].is_none() {
            continue;
        }
        let end = needs::frame_end(desc, r, dims[r].2, &plan.history_states);
        let Some(end) = end else { continue };
        let is_image = dims[r].2;
        for (sub, s) in states[r].iter_mut().enumerate() {
            let fail = |why| unsynchronized(desc, plan, (r, sub), Where::End, why);
            if is_image && s.layout != end.layout {
                return Err(fail(format!(
                    "it ends the frame in {:?}, not {:?}",
                    s.layout, end.layout
                )));
            }
            if s.owner == Some(Lane::Async) && q.families_differ() {
                return Err(fail(
                    "it ends the frame owned by the async queue's family".to_string(),
                ));
            }
            if let Some(w) = s
                .write
                .as_ref()
                .filter(|w| !w.available && w.lane == q.lane)
            {
                return Err(fail(format!(
                    "the write by {} is not made available by the frame's end",
                    by(w.by)
                )));
            }
            let reads = end.access & !WRITE_BITS;
            // Last frame's history image is written next frame (the replay
            // of that frame checks it), not read.
            let read_next = !matches!(res.origin, Origin::History(_, HistoryRole::Previous));
            if read_next && end.stage != Stages::NONE && reads != Accesses::NONE {
                // What reads it next (a readback's copy, the next frame)
                // relies on this.
                let n = Need {
                    stage: end.stage,
                    access: reads,
                    layout: end.layout,
                    reads: true,
                    writes: false,
                };
                check_use(&mut s.clone(), &n, By::Start, is_image, q).map_err(fail)?;
            }
        }
    }
    Ok(())
}

fn inherit_write(sub: &mut Sub, w: &Write) {
    match &mut sub.write {
        None => sub.write = Some(w.clone()),
        Some(mine) => {
            // Two pending writes: keep what both guarantee.
            mine.chain &= w.chain;
            mine.available &= w.available;
            mine.visible.retain(|v| w.visible.contains(v));
            mine.stage |= w.stage;
            mine.access |= w.access;
            if w.lane != mine.lane || w.value > mine.value {
                // Order by the later, other-queue one.
                mine.lane = w.lane;
                mine.value = w.value;
            }
        }
    }
}

/// One `vkCmdPipelineBarrier2` on queue `q`: each barrier on its own
/// resource, and, with [`Chains::Every`], its execution dependency on
/// every other resource's pending accesses of that queue (judged by their
/// order before the batch).
#[allow(clippy::too_many_arguments)]
fn batch(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    barriers: &[Barrier],
    at: Where,
    chains: Chains,
    q: &Queue,
) -> Result<()> {
    if barriers.is_empty() {
        return Ok(());
    }
    let before = (chains == Chains::Every).then(|| states.to_vec());
    for b in barriers {
        barrier_on(desc, plan, dims, states, b, at, q)?;
    }
    let Some(before) = before else {
        return Ok(());
    };
    for b in barriers {
        let second = second_scope(b.dst_stage);
        for (r, subs) in states.iter_mut().enumerate() {
            if r == b.resource {
                continue;
            }
            for (sub, old) in subs.iter_mut().zip(&before[r]) {
                if let (Some(w), Some(o)) = (&mut sub.write, &old.write) {
                    if w.by == o.by && w.lane == q.lane && in_first_scope(b, o.stage, o.chain) {
                        w.chain |= second;
                    }
                }
                for read in sub.reads.iter_mut().filter(|r| r.lane == q.lane) {
                    if let Some(o) = old.reads.iter().find(|o| o.by == read.by) {
                        if in_first_scope(b, o.stage, o.chain) {
                            read.chain |= second;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

fn barrier_on(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    b: &Barrier,
    at: Where,
    q: &Queue,
) -> Result<()> {
    let (mips, _, is_image) = dims[b.resource];
    for layer in b.range.base_layer..b.range.base_layer + b.range.layer_count {
        for mip in b.range.base_mip..b.range.base_mip + b.range.mip_count {
            let sub = (layer * mips + mip) as usize;
            let Some(s) = states[b.resource].get_mut(sub) else {
                continue;
            };
            apply_barrier(s, b, is_image, q)
                .map_err(|why| unsynchronized(desc, plan, (b.resource, sub), at, why))?;
        }
    }
    Ok(())
}

impl Plan {
    /// Proves the plan's barriers cover every hazard of `desc` (the graph
    /// it was compiled from): read after write, write after read, write
    /// after write, layout changes, aliasing handovers, history images
    /// across the frame boundary, and, with an async lane, semaphore waits
    /// between the queues and queue-family ownership transfers; the first
    /// uncovered one is a [`GraphError::Unsynchronized`]. Runs after every
    /// compile in debug builds and under
    /// [`ContextDesc::strict`](crate::ContextDesc#structfield.strict).
    pub fn verify(&self, desc: &GraphDesc) -> Result<()> {
        verify(desc, self)
    }
}

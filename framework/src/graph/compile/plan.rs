//! The plan: what compiling a graph gives (order, culled passes, lifetimes,
//! placements, barriers, lanes and submissions), plain data compared whole
//! in tests, and the shape hash plans are cached by.

use crate::graph::compile::barriers::Barrier;
use crate::graph::compile::memory::{Lifetime, MemoryReport, Placement};
use crate::graph::compile::order::Edge;
use crate::graph::compile::queues::{Lane, Queues, Submission};
use crate::graph::declare::desc::{GraphDesc, PassId, ResourceState};

/// A compiled graph: plain data, compared whole in tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The passes that run, in order.
    pub order: Vec<PassId>,
    /// The passes culled because no output needs them.
    pub culled: Vec<PassId>,
    /// Every dependency edge among the declared passes.
    pub edges: Vec<Edge>,
    /// Per resource, its first and last use in `order` (`None`: unused).
    pub lifetimes: Vec<Option<Lifetime>>,
    /// Per transient, where its memory lies (`None`: imported or unused).
    pub placements: Vec<Option<Placement>>,
    /// Transient memory with and without aliasing.
    pub memory: MemoryReport,
    /// Per entry of `order`, the barriers recorded before that pass, as one
    /// `vkCmdPipelineBarrier2`.
    pub barriers: Vec<Vec<Barrier>>,
    /// The barriers after the last pass that leave outputs in place.
    pub final_barriers: Vec<Barrier>,
    /// Per history pair, the state both its images end every frame in and
    /// start the next in ([`history::boundary_states`](crate::graph::compile::history::boundary_states)).
    pub history_states: Vec<ResourceState>,
    /// The queues it was compiled for.
    pub queues: Queues,
    /// Per entry of `order`, the queue it runs on.
    pub lanes: Vec<Lane>,
    /// The frame's submissions, in the order they are made (one, on the
    /// main queue, without an async lane).
    pub submissions: Vec<Submission>,
    /// Per entry of `order`, the queue-family ownership releases recorded
    /// after the pass (empty unless the async lane has its own family).
    pub releases: Vec<Vec<Barrier>>,
    /// Releases recorded at the frame's start on the main queue (imports
    /// and history images the async lane uses first).
    pub start_releases: Vec<Barrier>,
    /// Compute passes on the main queue that are off the critical path
    /// (by pass count): candidates for
    /// [`PassBuilder::on_async_queue`](crate::graph::PassBuilder::on_async_queue).
    pub async_candidates: Vec<PassId>,
}

impl Plan {
    /// The barriers before pass `pass` (by declaration id), if it runs.
    pub fn barriers_of(&self, pass: PassId) -> Option<&[Barrier]> {
        self.order
            .iter()
            .position(|&p| p == pass)
            .map(|i| self.barriers[i].as_slice())
    }
}

/// A hash of everything that shapes a plan: resources (kind, origin,
/// output) and passes (kind, uses, explicit order). Graphs rebuilt each
/// frame with the same shape share a plan and their transients.
pub fn shape_hash(desc: &GraphDesc) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for r in &desc.resources {
        (&r.name, r.kind, r.origin, r.output).hash(&mut h);
    }
    for hist in &desc.histories {
        (&hist.name, hist.init).hash(&mut h);
    }
    for p in &desc.passes {
        (&p.name, p.kind, &p.after, p.async_queue).hash(&mut h);
        for u in &p.uses {
            (u.resource, u.range, u.access).hash(&mut h);
        }
    }
    h.finish()
}

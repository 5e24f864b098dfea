//! The compiler: declared graph in, plan out, each stage a function from one
//! plain value to the next (dependencies → order and culling → lifetimes →
//! memory placement → barriers).

use super::barriers::{self, Barrier};
use super::cull;
use super::declare::{GraphDesc, PassId, ResourceId, ResourceState};
use super::history;
use super::memory::{self, Lifetime, MemoryNeed, MemoryReport, Placement};
use super::order::{self, Edge, Order};
use super::queues::{self, Lane, Queues, Submission};
use crate::error::Result;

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
    /// start the next in ([`history::boundary_states`]).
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
    /// [`PassBuilder::on_async_queue`](super::PassBuilder::on_async_queue).
    pub async_candidates: Vec<PassId>,
}

/// How to compile: the order of independent passes and the queues.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct CompileOptions {
    /// How independent passes are ordered.
    pub order: Order,
    /// The queues the plan runs on.
    pub queues: Queues,
}

impl From<Order> for CompileOptions {
    fn from(order: Order) -> Self {
        CompileOptions {
            order,
            ..Default::default()
        }
    }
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

/// Compiles with the CPU estimate of each transient's memory
/// ([`memory::estimate`]).
pub fn compile(desc: &GraphDesc) -> Result<Plan> {
    compile_with(
        desc,
        &|r| memory::estimate(&desc.resources[r]),
        Order::Declaration,
    )
}

/// Compiles with `need` giving each transient's real memory requirements,
/// independent passes ordered and queues used as `options` says (an
/// [`Order`] alone is options with one queue).
pub fn compile_with(
    desc: &GraphDesc,
    need: &dyn Fn(ResourceId) -> MemoryNeed,
    options: impl Into<CompileOptions>,
) -> Result<Plan> {
    let options = options.into();
    let edges = order::dependencies(desc)?;
    let keep = cull::keep(desc, &edges);
    let order = order::ordered(desc, &edges, &keep, options.order, &|r| need(r).size)?;
    let culled = (0..desc.passes.len()).filter(|&p| !keep[p]).collect();
    let lifetimes = memory::lifetimes(desc, &order);
    let (placements, memory) = memory::place(desc, &lifetimes, need);
    let history_states = history::boundary_states(desc, &order);
    let lanes = queues::lanes(desc, &order, &options.queues);
    let computed = barriers::compute(
        desc,
        &order,
        &lifetimes,
        &placements,
        &history_states,
        (&lanes, &options.queues),
    )?;
    let submissions =
        queues::submissions(&lanes, &computed.deps, !computed.start_releases.is_empty());
    let async_candidates = super::overlap::async_candidates(desc, &order, &edges, &lanes);
    let plan = Plan {
        order,
        culled,
        edges,
        lifetimes,
        placements,
        memory,
        barriers: computed.per_pass,
        final_barriers: computed.final_barriers,
        history_states,
        queues: options.queues,
        lanes,
        submissions,
        releases: computed.releases,
        start_releases: computed.start_releases,
        async_candidates,
    };
    if cfg!(debug_assertions) {
        // Debug builds prove every plan (release ones under strict mode).
        super::verify::verify(desc, &plan)?;
    }
    Ok(plan)
}

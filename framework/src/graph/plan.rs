//! The compiler: declared graph in, plan out, each stage a function from one
//! plain value to the next (dependencies → order and culling → lifetimes →
//! memory placement → barriers).

use super::barriers::{self, Barrier};
use super::cull;
use super::declare::{GraphDesc, PassId, ResourceId, ResourceState};
use super::history;
use super::memory::{self, Lifetime, MemoryNeed, MemoryReport, Placement};
use super::order::{self, Edge, Order};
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
        (&p.name, p.kind, &p.after).hash(&mut h);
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
/// independent passes ordered as `order` says.
pub fn compile_with(
    desc: &GraphDesc,
    need: &dyn Fn(ResourceId) -> MemoryNeed,
    order: Order,
) -> Result<Plan> {
    let edges = order::dependencies(desc)?;
    let keep = cull::keep(desc, &edges);
    let order = order::ordered(desc, &edges, &keep, order, &|r| need(r).size)?;
    let culled = (0..desc.passes.len()).filter(|&p| !keep[p]).collect();
    let lifetimes = memory::lifetimes(desc, &order);
    let (placements, memory) = memory::place(desc, &lifetimes, need);
    let history_states = history::boundary_states(desc, &order);
    let (barriers, final_barriers) =
        barriers::compute(desc, &order, &lifetimes, &placements, &history_states)?;
    let plan = Plan {
        order,
        culled,
        edges,
        lifetimes,
        placements,
        memory,
        barriers,
        final_barriers,
        history_states,
    };
    if cfg!(debug_assertions) {
        // Debug builds prove every plan (release ones under strict mode).
        super::verify::verify(desc, &plan)?;
    }
    Ok(plan)
}

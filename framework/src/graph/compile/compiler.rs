//! The compiler: a graph's description through each stage (dependencies,
//! culling, order, lifetimes, placement, history states, lanes, barriers,
//! submissions, async candidates) into a [`Plan`], proven in debug builds.

use crate::error::Result;
use crate::graph::compile::barriers;
use crate::graph::compile::cull;
use crate::graph::compile::history;
use crate::graph::compile::memory::{self, MemoryNeed};
use crate::graph::compile::order::{self, Order};
use crate::graph::compile::plan::Plan;
use crate::graph::compile::queues::{self, Queues};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{GraphDesc, ResourceId};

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
    let async_candidates =
        crate::graph::compile::overlap::async_candidates(desc, &order, &edges, &lanes);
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
        crate::graph::compile::verify::verify(desc, &plan)?;
    }
    Ok(plan)
}

impl RenderGraph<'_> {
    /// Compiles the graph to a plan with the CPU memory estimate.
    pub fn compile(&mut self) -> Result<Plan> {
        self.finish_declaration()?;
        compile(&self.desc)
    }
}

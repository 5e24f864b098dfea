//! How much two queues could overlap: the longest dependency path through
//! a plan's passes against the serial sum of their times, and the compute
//! passes off the critical path (candidates for the async queue).

use crate::graph::compile::order::Edge;
use crate::graph::compile::plan::Plan;
use crate::graph::compile::queues::Lane;
use crate::graph::declare::desc::{GraphDesc, PassId, PassKind};

/// A plan's overlap bound, from per-pass times (measured by `--profile`,
/// or given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlap {
    /// Every pass one after another: one queue.
    pub serial: f64,
    /// The longest path through the dependencies: the frame's time with as
    /// many queues as it could use.
    pub critical_path: f64,
    /// The longest path when each lane also runs its own passes one after
    /// another: the frame's time with this plan's two queues overlapping
    /// perfectly.
    pub with_lanes: f64,
}

impl Overlap {
    /// The fraction of the serial time two queues could save at best
    /// with this plan's lanes.
    pub fn saving(&self) -> f64 {
        if self.serial > 0.0 {
            1.0 - self.with_lanes / self.serial
        } else {
            0.0
        }
    }
}

/// Longest paths ending at each position (inclusive of its own cost), over
/// `edges` between positions (from < to).
fn longest_to(costs: &[f64], edges: &[(usize, usize)]) -> Vec<f64> {
    let mut into: Vec<Vec<usize>> = vec![Vec::new(); costs.len()];
    for &(f, t) in edges {
        into[t].push(f);
    }
    let mut best = vec![0.0f64; costs.len()];
    for t in 0..costs.len() {
        let start = into[t].iter().map(|&f| best[f]).fold(0.0, f64::max);
        best[t] = start + costs[t];
    }
    best
}

/// The dependency edges between positions of `order`.
fn position_edges(order: &[PassId], edges: &[Edge]) -> Vec<(usize, usize)> {
    let mut at = vec![usize::MAX; order.iter().max().map_or(0, |m| m + 1)];
    for (i, &p) in order.iter().enumerate() {
        at[p] = i;
    }
    let pos = |p: PassId| at.get(p).copied().filter(|&i| i != usize::MAX);
    edges
        .iter()
        .filter_map(|e| Some((pos(e.from)?, pos(e.to)?)))
        .filter(|(f, t)| f < t)
        .collect()
}

impl Plan {
    /// The overlap bound of this plan with `cost` giving each pass's time
    /// (by declaration id).
    pub fn overlap(&self, cost: &dyn Fn(PassId) -> f64) -> Overlap {
        let costs: Vec<f64> = self.order.iter().map(|&p| cost(p)).collect();
        let edges = position_edges(&self.order, &self.edges);
        let critical = longest_to(&costs, &edges).into_iter().fold(0.0, f64::max);
        let mut laned = edges.clone();
        for lane in [Lane::Main, Lane::Async] {
            let mine: Vec<usize> = (0..self.order.len())
                .filter(|&i| self.lanes.get(i).copied().unwrap_or_default() == lane)
                .collect();
            laned.extend(mine.windows(2).map(|w| (w[0], w[1])));
        }
        let with_lanes = longest_to(&costs, &laned).into_iter().fold(0.0, f64::max);
        Overlap {
            serial: costs.iter().sum(),
            critical_path: critical,
            with_lanes,
        }
    }
}

/// Compute passes on the main lane with slack: some longest path through
/// the graph (by pass count) avoids them, so the async queue could run
/// them beside it.
pub fn async_candidates(
    desc: &GraphDesc,
    order: &[PassId],
    edges: &[Edge],
    lanes: &[Lane],
) -> Vec<PassId> {
    let n = order.len();
    let pe = position_edges(order, edges);
    let ones = vec![1.0; n];
    let to = longest_to(&ones, &pe);
    let reversed: Vec<(usize, usize)> = pe.iter().map(|&(f, t)| (n - 1 - t, n - 1 - f)).collect();
    let from_rev = longest_to(&ones, &reversed);
    let total = to.iter().copied().fold(0.0, f64::max);
    (0..n)
        .filter(|&i| {
            let through = to[i] + from_rev[n - 1 - i] - 1.0;
            through < total
                && desc.passes[order[i]].kind == PassKind::Compute
                && lanes.get(i).copied().unwrap_or_default() == Lane::Main
                && !desc.passes[order[i]].async_queue
        })
        .map(|i| order[i])
        .collect()
}

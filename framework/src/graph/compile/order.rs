//! Dependencies between passes and a topological order of them.
//!
//! Data dependencies follow declaration order: a read sees the writes of the
//! same subresources declared before it (read after write), a write follows
//! earlier writes (write after write) and the reads since them (write after
//! read). `after` adds explicit edges, which is where a cycle can appear.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::error::{GraphError, Result};
use crate::graph::declare::desc::{GraphDesc, HistoryRole, Origin, PassId};

/// Why one pass must run after another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EdgeKind {
    /// Reads what the earlier pass wrote.
    ReadAfterWrite,
    /// Writes what the earlier pass wrote.
    WriteAfterWrite,
    /// Writes what the earlier pass read.
    WriteAfterRead,
    /// Declared with `after`.
    Explicit,
}

/// `to` runs after `from`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Edge {
    /// The earlier pass.
    pub from: PassId,
    /// The later pass.
    pub to: PassId,
    /// Why.
    pub kind: EdgeKind,
    /// Through which resource (none for explicit edges).
    pub resource: Option<usize>,
    /// Whether `to` needs `from`'s results (a read, or a partial write).
    pub needs: bool,
}

/// Every dependency edge; an error for a read of something nothing wrote
/// before and nothing imported.
pub fn dependencies(desc: &GraphDesc) -> Result<Vec<Edge>> {
    for res in &desc.resources {
        if matches!(res.origin, Origin::History(..)) && res.output.is_some() {
            return Err(GraphError::HistoryOutput {
                resource: res.name.clone(),
            }
            .into());
        }
    }
    let mut edges = Vec::new();
    // Per resource: the writes not yet covered by a later write, and the
    // reads since the last write that covered everything.
    let mut writes: Vec<Vec<(PassId, usize)>> = vec![Vec::new(); desc.resources.len()];
    let mut reads: Vec<Vec<(PassId, usize)>> = vec![Vec::new(); desc.resources.len()];
    for (p, pass) in desc.passes.iter().enumerate() {
        for (u, this) in pass.uses.iter().enumerate() {
            let r = this.resource;
            let (tw, tr) = (this.access.writes(), this.access.reads());
            let origin = desc.resources[r].origin;
            if tw && matches!(origin, Origin::History(_, HistoryRole::Previous)) {
                return Err(GraphError::HistoryWritten {
                    pass: pass.name.clone(),
                    resource: desc.resources[r].name.clone(),
                }
                .into());
            }
            let mut written_before = false;
            for &(q, v) in writes[r].iter().rev() {
                let other = desc.passes[q].uses[v];
                if q == p || !other.range.overlaps(&this.range) {
                    continue;
                }
                written_before = true;
                if tr {
                    edges.push(Edge {
                        from: q,
                        to: p,
                        kind: EdgeKind::ReadAfterWrite,
                        resource: Some(r),
                        needs: true,
                    });
                } else if tw {
                    edges.push(Edge {
                        from: q,
                        to: p,
                        kind: EdgeKind::WriteAfterWrite,
                        resource: Some(r),
                        needs: !this.access.overwrites(),
                    });
                }
                if covers(&other.range, &this.range) {
                    break;
                }
            }
            if tw {
                for &(q, v) in &reads[r] {
                    if q != p && desc.passes[q].uses[v].range.overlaps(&this.range) {
                        edges.push(Edge {
                            from: q,
                            to: p,
                            kind: EdgeKind::WriteAfterRead,
                            resource: Some(r),
                            needs: false,
                        });
                    }
                }
            }
            // Last frame's history image holds last frame's writes.
            let imported = matches!(
                origin,
                Origin::Imported(_) | Origin::History(_, HistoryRole::Previous)
            );
            if let (true, false, Origin::History(pair, HistoryRole::Current)) =
                (tr, written_before, origin)
            {
                return Err(GraphError::HistoryCurrentRead {
                    pass: pass.name.clone(),
                    resource: desc.resources[r].name.clone(),
                    previous: desc.resources[desc.histories[pair].previous].name.clone(),
                }
                .into());
            }
            if tr && !written_before && !imported {
                let later = desc
                    .passes
                    .iter()
                    .skip(p + 1)
                    .find(|lp| {
                        lp.uses
                            .iter()
                            .any(|lu| lu.resource == r && lu.access.writes())
                    })
                    .map(|lp| lp.name.clone());
                return Err(GraphError::ReadBeforeWrite {
                    pass: pass.name.clone(),
                    resource: desc.resources[r].name.clone(),
                    written_by_later: later,
                }
                .into());
            }
            if tw {
                // Writes this one covers need no edges from later uses.
                let this_range = this.range;
                writes[r].retain(|&(q, v)| !covers(&this_range, &desc.passes[q].uses[v].range));
                writes[r].push((p, u));
                let full = this_range == desc.full_range(r);
                if full {
                    reads[r].clear();
                }
            } else if tr {
                reads[r].push((p, u));
            }
        }
        for &a in &pass.after {
            if a >= desc.passes.len() {
                return Err(GraphError::AfterIndex {
                    pass: pass.name.clone(),
                    index: a,
                }
                .into());
            }
            edges.push(Edge {
                from: a,
                to: p,
                kind: EdgeKind::Explicit,
                resource: None,
                needs: false,
            });
        }
    }
    edges.sort_unstable_by_key(|e| (e.from, e.to, e.kind as u8, e.resource));
    edges.dedup_by_key(|e| (e.from, e.to, e.kind as u8, e.resource));
    Ok(edges)
}

/// Whether `outer` contains every subresource of `inner`.
fn covers(
    outer: &crate::graph::declare::desc::ImageRange,
    inner: &crate::graph::declare::desc::ImageRange,
) -> bool {
    outer.base_mip <= inner.base_mip
        && outer.base_mip + outer.mip_count >= inner.base_mip + inner.mip_count
        && outer.base_layer <= inner.base_layer
        && outer.base_layer + outer.layer_count >= inner.base_layer + inner.layer_count
}

/// How the compiler orders passes that do not depend on each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Order {
    /// In declaration order.
    #[default]
    Declaration,
    /// To cut the transient bytes alive at once
    /// ([`MemoryReport::peak_live`](crate::graph::MemoryReport::peak_live)):
    /// among the passes that may run next, the one that frees the most
    /// transient bytes net of those it starts (declaration order among
    /// equals). Transients that live to the frame's end (outputs) are not
    /// counted: they are alive at the end whatever the order. Each step
    /// looks at every ready pass, so a graph of `n` passes costs up to
    /// O(n²); declaration order stays O(n log n).
    MemorySaving,
}

/// A topological order of `passes` (those in `keep`) under `edges`,
/// preferring declaration order; an error naming the passes of a cycle.
pub fn topological_order(desc: &GraphDesc, edges: &[Edge], keep: &[bool]) -> Result<Vec<PassId>> {
    ordered(desc, edges, keep, Order::Declaration, &|_| 0)
}

/// A topological order as `order` says; `size` gives a transient's bytes.
pub fn ordered(
    desc: &GraphDesc,
    edges: &[Edge],
    keep: &[bool],
    order: Order,
    size: &dyn Fn(usize) -> u64,
) -> Result<Vec<PassId>> {
    if order == Order::MemorySaving {
        return memory_saving(desc, edges, keep, size);
    }
    let n = desc.passes.len();
    let (mut indegree, out) = kept_graph(n, edges, keep);
    let mut ready: BinaryHeap<Reverse<PassId>> = (0..n)
        .filter(|&p| keep[p] && indegree[p] == 0)
        .map(Reverse)
        .collect();
    let mut order = Vec::with_capacity(n);
    while let Some(Reverse(p)) = ready.pop() {
        order.push(p);
        for &q in &out[p] {
            indegree[q] -= 1;
            if indegree[q] == 0 {
                ready.push(Reverse(q));
            }
        }
    }
    finished(desc, order, keep, (&out, &indegree))
}

/// The edges among kept passes: each pass's indegree and successors.
fn kept_graph(n: usize, edges: &[Edge], keep: &[bool]) -> (Vec<usize>, Vec<Vec<PassId>>) {
    let mut indegree = vec![0usize; n];
    let mut out: Vec<Vec<PassId>> = vec![Vec::new(); n];
    for e in edges.iter().filter(|e| keep[e.from] && keep[e.to]) {
        indegree[e.to] += 1;
        out[e.from].push(e.to);
    }
    (indegree, out)
}

/// The order, or the cycle that kept some kept pass out of it.
fn finished(
    desc: &GraphDesc,
    order: Vec<PassId>,
    keep: &[bool],
    (out, indegree): (&[Vec<PassId>], &[usize]),
) -> Result<Vec<PassId>> {
    let kept = keep.iter().filter(|&&k| k).count();
    if order.len() < kept {
        let cycle = find_cycle(out, indegree);
        let passes = cycle.iter().map(|&p| desc.passes[p].name.clone()).collect();
        return Err(GraphError::Cycle { passes }.into());
    }
    Ok(order)
}

/// A cycle among the passes left with indegree > 0, first pass repeated at
/// the end.
fn find_cycle(out: &[Vec<PassId>], indegree: &[usize]) -> Vec<PassId> {
    let start = indegree.iter().position(|&d| d > 0).unwrap_or(0);
    // Walk forward inside the leftover set until a pass repeats.
    let mut seen = vec![usize::MAX; out.len()];
    let mut path = Vec::new();
    let mut p = start;
    loop {
        if seen[p] != usize::MAX {
            let mut cycle = path[seen[p]..].to_vec();
            cycle.push(p);
            return cycle;
        }
        seen[p] = path.len();
        path.push(p);
        match out[p].iter().find(|&&q| indegree[q] > 0) {
            Some(&q) => p = q,
            None => return path,
        }
    }
}

/// [`Order::MemorySaving`]: list scheduling by net bytes started.
fn memory_saving(
    desc: &GraphDesc,
    edges: &[Edge],
    keep: &[bool],
    size: &dyn Fn(usize) -> u64,
) -> Result<Vec<PassId>> {
    let n = desc.passes.len();
    let (mut indegree, out) = kept_graph(n, edges, keep);
    // Per transient that can end before the frame does: its size and the
    // kept passes that use it, not yet ordered.
    let counted: Vec<Option<u64>> = desc
        .resources
        .iter()
        .enumerate()
        .map(|(r, res)| (res.origin == Origin::Transient && res.output.is_none()).then(|| size(r)))
        .collect();
    let mut remaining = vec![0usize; desc.resources.len()];
    let mut distinct: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (p, pass) in desc.passes.iter().enumerate().filter(|(p, _)| keep[*p]) {
        for u in &pass.uses {
            if !distinct[p].contains(&u.resource) {
                distinct[p].push(u.resource);
                remaining[u.resource] += 1;
            }
        }
    }
    let mut started = vec![false; desc.resources.len()];
    let mut ready: Vec<PassId> = (0..n).filter(|&p| keep[p] && indegree[p] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while !ready.is_empty() {
        let score = |p: PassId| -> i128 {
            let mut s = 0i128;
            for &r in &distinct[p] {
                let Some(bytes) = counted[r] else { continue };
                if !started[r] {
                    s += bytes as i128;
                }
                if remaining[r] == 1 {
                    s -= bytes as i128;
                }
            }
            s
        };
        let Some((at, &p)) = ready
            .iter()
            .enumerate()
            .min_by_key(|&(_, &p)| (score(p), p))
        else {
            break;
        };
        ready.swap_remove(at);
        order.push(p);
        for &r in &distinct[p] {
            started[r] = true;
            remaining[r] -= 1;
        }
        for &q in &out[p] {
            indegree[q] -= 1;
            if indegree[q] == 0 {
                ready.push(q);
            }
        }
    }
    finished(desc, order, keep, (&out, &indegree))
}

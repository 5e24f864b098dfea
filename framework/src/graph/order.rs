//! Dependencies between passes and a topological order of them.
//!
//! Data dependencies follow declaration order: a read sees the writes of the
//! same subresources declared before it (read after write), a write follows
//! earlier writes (write after write) and the reads since them (write after
//! read). `after` adds explicit edges, which is where a cycle can appear.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::declare::{GraphDesc, Origin, PassId};
use crate::error::{Error, Result};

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

pub(crate) fn fail(reason: String) -> Error {
    Error::Graph { reason }
}

/// Every dependency edge; an error for a read of something nothing wrote
/// before and nothing imported.
pub fn dependencies(desc: &GraphDesc) -> Result<Vec<Edge>> {
    let mut edges = Vec::new();
    // Per resource: (pass, use index) of every use so far.
    let mut history: Vec<Vec<(PassId, usize)>> = vec![Vec::new(); desc.resources.len()];
    for (p, pass) in desc.passes.iter().enumerate() {
        for (u, this) in pass.uses.iter().enumerate() {
            let r = this.resource;
            let res = &desc.resources[r];
            let mut written_before = false;
            // Walk back until an earlier write that fully covers this range.
            for &(q, v) in history[r].iter().rev() {
                let other = desc.passes[q].uses[v];
                if q == p || !other.range.overlaps(&this.range) {
                    continue;
                }
                let (ow, tw, tr) = (
                    other.access.writes(),
                    this.access.writes(),
                    this.access.reads(),
                );
                if ow {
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
                    // Earlier uses are ordered before this write already.
                    let covers = other.range.base_mip <= this.range.base_mip
                        && other.range.base_mip + other.range.mip_count
                            >= this.range.base_mip + this.range.mip_count
                        && other.range.base_layer <= this.range.base_layer
                        && other.range.base_layer + other.range.layer_count
                            >= this.range.base_layer + this.range.layer_count;
                    if covers {
                        break;
                    }
                } else if tw {
                    edges.push(Edge {
                        from: q,
                        to: p,
                        kind: EdgeKind::WriteAfterRead,
                        resource: Some(r),
                        needs: false,
                    });
                }
            }
            let imported = matches!(res.origin, Origin::Imported(_));
            if this.access.reads() && !written_before && !imported {
                let later = desc
                    .passes
                    .iter()
                    .enumerate()
                    .skip(p + 1)
                    .find(|(_, lp)| {
                        lp.uses
                            .iter()
                            .any(|lu| lu.resource == r && lu.access.writes())
                    })
                    .map(|(_, lp)| format!(" ('{}' writes it, but is declared after)", lp.name))
                    .unwrap_or_default();
                return Err(fail(format!(
                    "pass '{}' reads '{}', which nothing writes before it and nothing imports{later}",
                    pass.name, res.name
                )));
            }
            history[r].push((p, u));
        }
        for &a in &pass.after {
            if a >= desc.passes.len() {
                return Err(fail(format!(
                    "pass '{}' is declared after pass #{a}, which does not exist",
                    pass.name
                )));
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
    edges.sort_by_key(|e| (e.from, e.to, e.kind as u8));
    edges.dedup_by_key(|e| (e.from, e.to, e.kind as u8, e.resource));
    Ok(edges)
}

/// A topological order of `passes` (those in `keep`) under `edges`,
/// preferring declaration order; an error naming the passes of a cycle.
pub fn topological_order(desc: &GraphDesc, edges: &[Edge], keep: &[bool]) -> Result<Vec<PassId>> {
    let n = desc.passes.len();
    let mut indegree = vec![0usize; n];
    let mut out: Vec<Vec<PassId>> = vec![Vec::new(); n];
    for e in edges.iter().filter(|e| keep[e.from] && keep[e.to]) {
        indegree[e.to] += 1;
        out[e.from].push(e.to);
    }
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
    let kept = keep.iter().filter(|&&k| k).count();
    if order.len() < kept {
        let cycle = find_cycle(&out, &indegree);
        let names: Vec<String> = cycle
            .iter()
            .map(|&p| format!("'{}'", desc.passes[p].name))
            .collect();
        return Err(fail(format!(
            "the passes {} form a cycle",
            names.join(" → ")
        )));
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

//! Culling: the passes no marked output needs are removed.

use crate::graph::compile::order::Edge;
use crate::graph::declare::desc::{GraphDesc, HistoryRole, Origin};

/// Which passes to keep: those that write an output (or an imported
/// resource, a side effect, or this frame's history image, which the next
/// frame reads), and every pass they need, transitively.
pub fn keep(desc: &GraphDesc, edges: &[Edge]) -> Vec<bool> {
    let n = desc.passes.len();
    let mut keep = vec![false; n];
    let mut stack = Vec::new();
    for (p, pass) in desc.passes.iter().enumerate() {
        let root = pass.uses.iter().any(|u| {
            let r = &desc.resources[u.resource];
            u.access.writes()
                && (r.output.is_some()
                    || matches!(
                        r.origin,
                        Origin::Imported(_) | Origin::History(_, HistoryRole::Current)
                    ))
        });
        if root {
            keep[p] = true;
            stack.push(p);
        }
    }
    let mut needs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in edges.iter().filter(|e| e.needs) {
        needs[e.to].push(e.from);
    }
    while let Some(p) = stack.pop() {
        for &q in &needs[p] {
            if !keep[q] {
                keep[q] = true;
                stack.push(q);
            }
        }
    }
    keep
}

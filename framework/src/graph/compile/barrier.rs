//! One barrier as it is recorded, and per-subresource barriers merged into
//! such ranges.

use ash::vk;

use crate::graph::compile::queues::Key;
use crate::graph::declare::desc::ImageRange;

/// One barrier, exactly as it will be recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Barrier {
    /// The resource.
    pub resource: usize,
    /// The subresources (mip levels and layers); the whole buffer for buffers.
    pub range: ImageRange,
    /// Stages that must finish first.
    pub src_stage: vk::PipelineStageFlags2,
    /// Writes to make available.
    pub src_access: vk::AccessFlags2,
    /// Stages that wait.
    pub dst_stage: vk::PipelineStageFlags2,
    /// Accesses the writes become visible to.
    pub dst_access: vk::AccessFlags2,
    /// Layout before (images).
    pub old_layout: vk::ImageLayout,
    /// Layout after (images).
    pub new_layout: vk::ImageLayout,
    /// For a queue-family ownership transfer (a release on the source
    /// queue, or the matching acquire on the destination): the source and
    /// destination families.
    pub queue_families: Option<(u32, u32)>,
}

/// Merges per-subresource barriers into ranges: runs of mips per layer,
/// then equal runs over consecutive layers.
pub(crate) fn merge(keyed: &mut [(usize, usize, Key)], dims: &[(u32, u32, bool)]) -> Vec<Barrier> {
    let barrier = |r: usize, range: ImageRange, k: Key| Barrier {
        resource: r,
        range,
        src_stage: k.0,
        src_access: k.1,
        dst_stage: k.2,
        dst_access: k.3,
        old_layout: k.4,
        new_layout: k.5,
        queue_families: k.6,
    };
    // By resource, then subresource: each resource's barriers are one run
    // of `sorted`, found by binary search (a pass with thousands of
    // barriers stays O(n log n)).
    keyed.sort_unstable_by_key(|k| (k.0, k.1));
    let sorted = &*keyed;
    let mut out = Vec::with_capacity(sorted.len());
    let mut resources: Vec<usize> = Vec::new();
    for k in sorted.iter() {
        if dims[k.0].0 == 1 && dims[k.0].1 == 1 {
            // One subresource: nothing to merge.
            let whole = ImageRange {
                base_mip: 0,
                mip_count: 1,
                base_layer: 0,
                layer_count: 1,
            };
            out.push(barrier(k.0, whole, k.2));
        } else if resources.last() != Some(&k.0) {
            resources.push(k.0);
        }
    }
    if resources.is_empty() {
        return out;
    }
    for r in resources {
        let (mips, layers, _) = dims[r];
        let at = |mip: u32, layer: u32| {
            let sub = (layer * mips + mip) as usize;
            sorted
                .binary_search_by_key(&(r, sub), |k| (k.0, k.1))
                .ok()
                .map(|i| sorted[i].2)
        };
        // (base_mip, count, key) runs per layer.
        let mut runs: Vec<Vec<(u32, u32, Key)>> = Vec::new();
        for layer in 0..layers {
            let mut row: Vec<(u32, u32, Key)> = Vec::new();
            for mip in 0..mips {
                if let Some(k) = at(mip, layer) {
                    match row.last_mut() {
                        Some((base, count, key)) if *key == k && *base + *count == mip => {
                            *count += 1
                        }
                        _ => row.push((mip, 1, k)),
                    }
                }
            }
            runs.push(row);
        }
        let mut open: Vec<(u32, u32, u32, u32, Key)> = Vec::new(); // base_layer, layers, base_mip, mips, key
        for (layer, row) in runs.iter().enumerate() {
            for &(base, count, key) in row {
                match open.iter_mut().find(|o| {
                    o.2 == base && o.3 == count && o.4 == key && o.0 + o.1 == layer as u32
                }) {
                    Some(o) => o.1 += 1,
                    None => open.push((layer as u32, 1, base, count, key)),
                }
            }
        }
        open.sort_by_key(|o| (o.0, o.2));
        for (base_layer, layer_count, base_mip, mip_count, k) in open {
            let range = ImageRange {
                base_mip,
                mip_count,
                base_layer,
                layer_count,
            };
            out.push(barrier(r, range, k));
        }
    }
    // Resource order, as before the fast path took the simple ones.
    out.sort_by_key(|b| b.resource);
    out
}

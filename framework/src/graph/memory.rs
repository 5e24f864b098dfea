//! Lifetimes of transient resources and their placement in memory: those
//! whose lifetimes do not overlap share bytes of one allocation.

use super::declare::{GraphDesc, Origin, PassId, ResourceDesc, ResourceId, ResourceKind};
use crate::memory::texel_size;

/// The first and last position (in execution order) a resource is used at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Lifetime {
    /// Position of the first pass that uses it.
    pub first: usize,
    /// Position of the last pass that uses it (the end of the frame for
    /// outputs).
    pub last: usize,
}

impl Lifetime {
    /// Whether two lifetimes share a pass.
    pub fn overlaps(&self, other: &Lifetime) -> bool {
        self.first <= other.last && other.first <= self.last
    }
}

/// What a resource needs of memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MemoryNeed {
    /// Bytes.
    pub size: u64,
    /// Alignment of its offset.
    pub alignment: u64,
    /// Memory types it can live in (`memoryTypeBits`); only resources with
    /// equal bits share an allocation.
    pub type_bits: u32,
    /// A buffer (linear) rather than an image: the two never share an
    /// allocation, so buffer-image granularity never matters.
    pub linear: bool,
}

/// A CPU estimate of a resource's memory: tightly packed texels of every
/// level and layer (or the buffer's size), 256-byte aligned. The executor
/// uses the device's real requirements instead.
pub fn estimate(resource: &ResourceDesc) -> MemoryNeed {
    let size = match resource.kind {
        ResourceKind::Buffer(bytes) => bytes,
        ResourceKind::Image(info) => {
            let texel = texel_size(info.format).unwrap_or(4) as u64;
            let mut total = 0;
            for m in 0..info.mip_levels {
                let w = (info.width >> m).max(1) as u64;
                let h = (info.height >> m).max(1) as u64;
                total += w * h * texel;
            }
            total * info.layers as u64 * info.samples.max(1) as u64
        }
    };
    MemoryNeed {
        size: size.div_ceil(256) * 256,
        alignment: 256,
        type_bits: 1,
        linear: matches!(resource.kind, ResourceKind::Buffer(_)),
    }
}

/// Where a transient lives: an allocation group and a byte offset in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Placement {
    /// Which allocation (one per memory-type set).
    pub group: usize,
    /// Byte offset in it.
    pub offset: u64,
    /// Bytes it takes.
    pub size: u64,
}

/// The transient memory of a plan.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemoryReport {
    /// Bytes of every allocation, with aliasing.
    pub aliased_bytes: u64,
    /// Bytes every transient would take on its own.
    pub unaliased_bytes: u64,
    /// Each allocation group: memory-type bits, linear (buffers) or not,
    /// and size in bytes.
    pub groups: Vec<(u32, bool, u64)>,
}

/// Lifetimes of every resource used by the ordered passes (`None` when
/// unused). Outputs and history images live to the end of the frame.
pub fn lifetimes(desc: &GraphDesc, order: &[PassId]) -> Vec<Option<Lifetime>> {
    let mut life: Vec<Option<Lifetime>> = vec![None; desc.resources.len()];
    for (pos, &p) in order.iter().enumerate() {
        for u in &desc.passes[p].uses {
            let l = life[u.resource].get_or_insert(Lifetime {
                first: pos,
                last: pos,
            });
            l.last = pos;
        }
    }
    let end = order.len().saturating_sub(1);
    for (r, res) in desc.resources.iter().enumerate() {
        if res.output.is_some() || matches!(res.origin, Origin::History(..)) {
            if let Some(l) = &mut life[r] {
                l.last = end;
            }
        }
    }
    life
}

/// Overlapping lifetimes a placement looks at one by one; past this many
/// (thousands of resources alive at once: a wide graph's outputs, a
/// fan-in's inputs), it avoids every byte the group has placed instead,
/// which is as safe, found in the group's merged ranges.
const EXACT_OVERLAPS: usize = 32;

/// Places every used transient: first fit by decreasing size, at the lowest
/// aligned offset that overlaps no resource of overlapping lifetime in the
/// same group. Overlapping lifetimes are found through an interval index
/// over pass positions, so a long chain costs O(n log n); a resource that
/// overlaps more than `EXACT_OVERLAPS` (32) others goes past every byte placed
/// in its group (found in a merged range map), so that many resources alive
/// at once cost O(n log n) too instead of O(n²).
pub fn place(
    desc: &GraphDesc,
    lifetimes: &[Option<Lifetime>],
    need: &dyn Fn(ResourceId) -> MemoryNeed,
) -> (Vec<Option<Placement>>, MemoryReport) {
    let mut placements: Vec<Option<Placement>> = vec![None; desc.resources.len()];
    let mut candidates: Vec<(ResourceId, MemoryNeed, Lifetime)> = desc
        .resources
        .iter()
        .enumerate()
        .filter(|(_, r)| r.origin == Origin::Transient)
        .filter_map(|(i, _)| lifetimes[i].map(|l| (i, need(i), l)))
        .collect();
    // Largest first; ties by first use, then id, for a stable result.
    candidates.sort_unstable_by_key(|(i, n, l)| (std::cmp::Reverse(n.size), l.first, *i));
    let positions = lifetimes
        .iter()
        .flatten()
        .map(|l| l.last + 1)
        .max()
        .unwrap_or(1);
    let mut groups: Vec<(u32, bool, u64)> = Vec::new();
    let mut index: Vec<LifetimeIndex> = Vec::new();
    // Per group: every placed byte range, merged (start → end).
    let mut used: Vec<std::collections::BTreeMap<u64, u64>> = Vec::new();
    // Reused by every placement.
    let mut busy: Vec<(u64, u64)> = Vec::new();
    let mut stack = Vec::new();
    let mut report = MemoryReport::default();
    for (r, n, life) in candidates {
        report.unaliased_bytes += n.size;
        let group = match groups
            .iter()
            .position(|g| g.0 == n.type_bits && g.1 == n.linear)
        {
            Some(g) => g,
            None => {
                groups.push((n.type_bits, n.linear, 0));
                index.push(LifetimeIndex::new(positions));
                used.push(Default::default());
                groups.len() - 1
            }
        };
        // Busy byte ranges in this group during this lifetime, by offset.
        busy.clear();
        let exact = index[group].overlapping(life, EXACT_OVERLAPS, &mut stack, &mut |q| {
            if let Some(p) = placements[q] {
                busy.push((p.offset, p.offset + p.size));
            }
        });
        let align = n.alignment.max(1);
        let mut offset = 0u64;
        if exact {
            busy.sort_unstable();
            for &(start, end) in &busy {
                if offset + n.size <= start {
                    break;
                }
                offset = offset.max(end.div_ceil(align) * align);
            }
        } else {
            for (&start, &end) in &used[group] {
                if offset + n.size <= start {
                    break;
                }
                offset = offset.max(end.div_ceil(align) * align);
            }
        }
        merge_range(&mut used[group], offset, offset + n.size);
        let p = Placement {
            group,
            offset,
            size: n.size,
        };
        groups[group].2 = groups[group].2.max(offset + n.size);
        placements[r] = Some(p);
        index[group].insert(life, r);
    }
    report.aliased_bytes = groups.iter().map(|g| g.2).sum();
    report.groups = groups;
    (placements, report)
}

/// Adds `[start, end)` to disjoint merged ranges.
fn merge_range(map: &mut std::collections::BTreeMap<u64, u64>, mut start: u64, mut end: u64) {
    if let Some((&s, &e)) = map.range(..=start).next_back() {
        if e >= start {
            start = s;
            end = end.max(e);
            map.remove(&s);
        }
    }
    while let Some((&s, &e)) = map.range(start..=end).next() {
        end = end.max(e);
        map.remove(&s);
    }
    map.insert(start, end);
}

/// Lifetimes indexed by first position, with the latest `last` of every
/// subtree, to list those overlapping a query without visiting the rest.
struct LifetimeIndex {
    size: usize,
    /// Per leaf (first position): (last, resource) of the lifetimes there.
    leaves: Vec<Vec<(usize, ResourceId)>>,
    /// Segment tree of the latest `last` below each node (`None`: empty).
    max_last: Vec<Option<usize>>,
}

impl LifetimeIndex {
    fn new(positions: usize) -> Self {
        let size = positions.next_power_of_two().max(1);
        LifetimeIndex {
            size,
            leaves: vec![Vec::new(); size],
            max_last: vec![None; 2 * size],
        }
    }

    fn insert(&mut self, life: Lifetime, r: ResourceId) {
        self.leaves[life.first].push((life.last, r));
        let mut node = life.first + self.size;
        while node > 0 {
            self.max_last[node] = Some(self.max_last[node].map_or(life.last, |m| m.max(life.last)));
            node /= 2;
        }
    }

    /// Calls `f` with the indexed resources whose lifetime overlaps `life`,
    /// at most `limit` of them; whether that was all.
    fn overlapping(
        &self,
        life: Lifetime,
        limit: usize,
        stack: &mut Vec<(usize, usize, usize)>,
        f: &mut dyn FnMut(ResourceId),
    ) -> bool {
        // Lifetimes with first <= life.last and last >= life.first.
        let mut found = 0;
        stack.clear();
        stack.push((1usize, 0usize, self.size - 1));
        while let Some((node, lo, hi)) = stack.pop() {
            if lo > life.last || self.max_last[node].is_none_or(|m| m < life.first) {
                continue;
            }
            if lo == hi {
                for &(last, r) in &self.leaves[lo] {
                    if last >= life.first {
                        if found == limit {
                            return false;
                        }
                        found += 1;
                        f(r);
                    }
                }
                continue;
            }
            let mid = (lo + hi) / 2;
            stack.push((2 * node, lo, mid));
            stack.push((2 * node + 1, mid + 1, hi));
        }
        true
    }
}

/// Who last used each byte range of each group, swept in execution order:
/// the transients a newly starting one reuses the bytes of.
#[derive(Debug, Default)]
pub struct Occupancy {
    /// Per group: start offset → (end offset, resource).
    groups: Vec<std::collections::BTreeMap<u64, (u64, ResourceId)>>,
}

impl Occupancy {
    /// Records that `r` (placed at `p`) now owns its bytes, and returns the
    /// resources that owned any of them before.
    pub fn take_over(&mut self, r: ResourceId, p: Placement) -> Vec<ResourceId> {
        if self.groups.len() <= p.group {
            self.groups.resize_with(p.group + 1, Default::default);
        }
        let map = &mut self.groups[p.group];
        let (start, end) = (p.offset, p.offset + p.size);
        let mut previous = Vec::new();
        // Intervals overlapping [start, end): the one starting before, and
        // those starting inside.
        let mut keys: Vec<u64> = map
            .range(..start)
            .next_back()
            .filter(|(_, v)| v.0 > start)
            .map(|(k, _)| *k)
            .into_iter()
            .collect();
        keys.extend(map.range(start..end).map(|(k, _)| *k));
        for k in keys {
            let Some((e, q)) = map.remove(&k) else {
                continue;
            };
            if !previous.contains(&q) {
                previous.push(q);
            }
            if k < start {
                map.insert(k, (start, q));
            }
            if e > end {
                map.insert(end, (e, q));
            }
        }
        map.insert(start, (end, r));
        previous
    }
}

//! Lifetimes of transient resources and their placement in memory: those
//! whose lifetimes do not overlap share bytes of one allocation.

use crate::graph::declare::desc::{
    GraphDesc, Origin, PassId, ResourceDesc, ResourceId, ResourceKind,
};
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
    /// The most transient bytes alive at once at any pass of the order,
    /// per allocation group, summed: the lower bound of any placement of
    /// that order (`aliased_bytes` comes within 5 % of it on every graph
    /// the tests build).
    pub peak_live: u64,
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
    let mut candidates: Vec<(ResourceId, MemoryNeed, Lifetime)> = desc
        .resources
        .iter()
        .enumerate()
        .filter(|(_, r)| r.origin == Origin::Transient)
        .filter_map(|(i, _)| lifetimes[i].map(|l| (i, need(i), l)))
        .collect();
    let positions = lifetimes
        .iter()
        .flatten()
        .map(|l| l.last + 1)
        .max()
        .unwrap_or(1);
    // Largest first; ties by first use, then id, for a stable result.
    candidates.sort_unstable_by_key(|(i, n, l)| (std::cmp::Reverse(n.size), l.first, *i));
    let mut best = place_in_order(
        desc.resources.len(),
        &candidates,
        positions,
        EXACT_OVERLAPS,
        false,
    );
    // Past 5 % over the lower bound (many lifetimes overlapping, or an
    // unlucky order), try exact overlaps and other orders, and keep the
    // smallest: largest first, longest-lived first, largest area (bytes ×
    // passes) first, each first fit and then best fit (the tightest gap).
    let bound = best.1.peak_live;
    if best.1.aliased_bytes * 100 > bound * 105 && candidates.len() <= RETRY_LIMIT {
        let orders: [&OrderKey; 5] = [
            &|(i, n, _)| (u64::MAX - n.size, 0, *i),
            &|(i, n, l)| (l.first as u64, u64::MAX - n.size, *i),
            &|(i, n, l)| (u64::MAX - l.last as u64, u64::MAX - n.size, *i),
            &|(i, n, l)| (u64::MAX - (l.last - l.first) as u64, u64::MAX - n.size, *i),
            &|(i, n, l)| (u64::MAX - n.size * (l.last - l.first + 1) as u64, 0, *i),
        ];
        'tries: for best_fit in [false, true] {
            for key in orders {
                let mut sorted = candidates.clone();
                sorted.sort_by_key(|c| key(c));
                let tried = place_in_order(
                    desc.resources.len(),
                    &sorted,
                    positions,
                    usize::MAX,
                    best_fit,
                );
                if tried.1.aliased_bytes < best.1.aliased_bytes {
                    best = tried;
                }
                if best.1.aliased_bytes * 100 <= bound * 105 {
                    break 'tries;
                }
            }
        }
        // Then orders of sizes perturbed at random (deterministically),
        // as many as a budget of about 2^26 overlap tests allows.
        let n = candidates.len().max(1) as u64;
        let tries = (1u64 << 26) / (n * n);
        let mut seed = 0x2545_f491_4f6c_dd1du64 ^ n;
        for _ in 0..tries.min(2048) {
            if best.1.aliased_bytes * 100 <= bound * 105 {
                break;
            }
            let mut sorted: Vec<(u64, (ResourceId, MemoryNeed, Lifetime))> = candidates
                .iter()
                .map(|c| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    let jitter = 512 + seed % 1024; // ×0.5 … ×1.5
                    (c.1.size.saturating_mul(jitter), *c)
                })
                .collect();
            sorted.sort_by_key(|(k, c)| (std::cmp::Reverse(*k), c.0));
            let sorted: Vec<_> = sorted.into_iter().map(|(_, c)| c).collect();
            let tried = place_in_order(desc.resources.len(), &sorted, positions, usize::MAX, false);
            if tried.1.aliased_bytes < best.1.aliased_bytes {
                best = tried;
            }
        }
        if best.1.aliased_bytes * 100 > bound * 105 {
            compact(&mut best, &candidates);
        }
    }
    best
}

/// Moves each transient, top of its group first, to the lowest offset that
/// overlaps no other of overlapping lifetime, while that lowers anything
/// (a few sweeps): what first fit left high after the others were placed.
fn compact(
    best: &mut (Vec<Option<Placement>>, MemoryReport),
    candidates: &[(ResourceId, MemoryNeed, Lifetime)],
) {
    let (placements, report) = best;
    for _ in 0..8 {
        let mut moved = false;
        let mut by_top: Vec<&(ResourceId, MemoryNeed, Lifetime)> = candidates.iter().collect();
        by_top.sort_by_key(|(r, _, _)| {
            std::cmp::Reverse(placements[*r].map_or(0, |p| p.offset + p.size))
        });
        for &&(r, n, life) in &by_top {
            let Some(p) = placements[r] else { continue };
            let mut busy: Vec<(u64, u64)> = candidates
                .iter()
                .filter(|(q, _, l)| *q != r && l.overlaps(&life))
                .filter_map(|(q, _, _)| placements[*q])
                .filter(|o| o.group == p.group)
                .map(|o| (o.offset, o.offset + o.size))
                .collect();
            busy.sort_unstable();
            let align = n.alignment.max(1);
            let mut offset = 0u64;
            for &(start, end) in &busy {
                if offset + n.size <= start {
                    break;
                }
                offset = offset.max(end.div_ceil(align) * align);
            }
            if offset < p.offset {
                placements[r] = Some(Placement { offset, ..p });
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    for g in report.groups.iter_mut().enumerate() {
        let (index, group) = g;
        group.2 = placements
            .iter()
            .flatten()
            .filter(|p| p.group == index)
            .map(|p| p.offset + p.size)
            .max()
            .unwrap_or(0);
    }
    report.aliased_bytes = report.groups.iter().map(|g| g.2).sum();
}

/// A transient to place: its id, memory and lifetime.
type Candidate = (ResourceId, MemoryNeed, Lifetime);

/// A sort key of candidates (smallest first).
type OrderKey = dyn Fn(&Candidate) -> (u64, u64, usize);

/// Transients up to which a placement past 5 % over `peak_live` is tried
/// again in other orders with exact overlaps (each try O(n · overlaps)).
const RETRY_LIMIT: usize = 1024;

/// First fit (or best fit: the tightest gap that holds it) of
/// `candidates` in their order.
fn place_in_order(
    resources: usize,
    candidates: &[(ResourceId, MemoryNeed, Lifetime)],
    positions: usize,
    exact_overlaps: usize,
    best_fit: bool,
) -> (Vec<Option<Placement>>, MemoryReport) {
    let mut placements: Vec<Option<Placement>> = vec![None; resources];
    let mut groups: Vec<(u32, bool, u64)> = Vec::new();
    let mut index: Vec<LifetimeIndex> = Vec::new();
    // Per group: every placed byte range, merged (start → end).
    let mut used: Vec<std::collections::BTreeMap<u64, u64>> = Vec::new();
    // Reused by every placement.
    let mut busy: Vec<(u64, u64)> = Vec::new();
    let mut stack = Vec::new();
    let mut report = MemoryReport::default();
    let mut lives = vec![None; resources];
    for &(r, n, life) in candidates {
        lives[r] = Some(life);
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
        let exact = index[group].overlapping(life, exact_overlaps, &mut stack, &mut |q| {
            if let Some(p) = placements[q] {
                busy.push((p.offset, p.offset + p.size));
            }
        });
        let align = n.alignment.max(1);
        let mut offset = 0u64;
        if exact && best_fit {
            busy.sort_unstable();
            // Gaps between busy ranges (and the open end); the tightest
            // that holds it.
            let mut tightest: Option<(u64, u64)> = None; // (gap, offset)
            let mut cursor = 0u64;
            for &(start, end) in &busy {
                let at = cursor.div_ceil(align) * align;
                if at + n.size <= start {
                    let gap = start - at;
                    if tightest.is_none_or(|(g, _)| gap < g) {
                        tightest = Some((gap, at));
                    }
                }
                cursor = cursor.max(end);
            }
            offset = match tightest {
                Some((_, at)) => at,
                None => cursor.div_ceil(align) * align,
            };
        } else if exact {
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
    report.peak_live = (0..groups.len())
        .map(|g| peak_live(&placements, &lives, positions, g))
        .sum();
    report.groups = groups;
    (placements, report)
}

/// The largest sum of bytes placed in `group` whose lifetimes share a
/// pass.
fn peak_live(
    placements: &[Option<Placement>],
    lifetimes: &[Option<Lifetime>],
    positions: usize,
    group: usize,
) -> u64 {
    let mut delta = vec![0i128; positions + 1];
    for (p, l) in placements.iter().zip(lifetimes) {
        if let (Some(p), Some(l)) = (p.filter(|p| p.group == group), l) {
            delta[l.first] += p.size as i128;
            delta[l.last + 1] -= p.size as i128;
        }
    }
    let (mut live, mut peak) = (0i128, 0i128);
    for d in delta {
        live += d;
        peak = peak.max(live);
    }
    peak as u64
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

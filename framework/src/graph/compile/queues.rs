//! Two queues: the main queue and an async compute queue. Which pass runs
//! on which (its lane), the dependencies that cross between them, the
//! queue-family ownership transfers (one release on the source queue, one
//! acquire on the destination), and the frame's submissions with their
//! timeline-semaphore waits, no more than the transitive reduction of the
//! cross-lane dependencies.

use std::ops::Range;

use ash::vk;

use crate::graph::declare::desc::{GraphDesc, Origin, PassId};

/// The queue a pass runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Lane {
    /// The main (graphics) queue.
    #[default]
    Main,
    /// The async compute queue.
    Async,
}

impl Lane {
    fn index(self) -> usize {
        match self {
            Lane::Main => 0,
            Lane::Async => 1,
        }
    }

    fn other(self) -> Lane {
        match self {
            Lane::Main => Lane::Async,
            Lane::Async => Lane::Main,
        }
    }
}

/// The queues a plan is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Queues {
    /// The main queue's family.
    pub main_family: u32,
    /// The async lane's queue family, or `None`: every pass runs on the
    /// main queue (the plan is the single-queue plan). The main family
    /// itself is a second submission on the same queue, ordered by
    /// timeline values (what tests on one-queue devices do); another
    /// family gets ownership transfers.
    pub async_family: Option<u32>,
}

/// One submission of a frame: consecutive passes of one lane.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Submission {
    /// Its lane.
    pub lane: Lane,
    /// The positions (in `order`) of its passes; empty for the main lane's
    /// frame start (ownership releases) or frame end (final barriers).
    pub passes: Range<usize>,
    /// The other lane's timeline value (counted from 1 in the frame) it
    /// waits for.
    pub wait: Option<u64>,
    /// The value it signals on its own lane's timeline.
    pub value: u64,
}

/// Where in a frame an access happens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Point {
    /// The frame's start (imports, history images), on the main lane.
    Start,
    /// The pass at this position.
    Pass(usize),
    /// The final barriers, on the main lane.
    End,
}

/// A barrier key, as [`crate::graph::compile::barriers`] merges them, with its queue
/// families for an ownership transfer.
pub type Key = (
    vk::PipelineStageFlags2,
    vk::AccessFlags2,
    vk::PipelineStageFlags2,
    vk::AccessFlags2,
    vk::ImageLayout,
    vk::ImageLayout,
    Option<(u32, u32)>,
);

#[derive(Debug, Clone, Copy, Default)]
struct SubLanes {
    write: Option<(Lane, Point)>,
    reads: [Option<Point>; 2],
    last: [Option<Point>; 2],
    owner: Option<Lane>,
}

/// What the barrier computation learns about lanes as it goes.
pub(crate) struct LaneTracker {
    families: [u32; 2],
    active: bool,
    subs: Vec<Vec<SubLanes>>,
    /// Per resource, its last access.
    last_of: Vec<Option<(Lane, Point)>>,
    /// Cross-lane dependencies: (from, to).
    pub(crate) deps: Vec<(Point, Point)>,
    /// Releases after each position, and at the frame's start.
    pub(crate) releases: Vec<Vec<(usize, usize, Key)>>,
    pub(crate) start_releases: Vec<(usize, usize, Key)>,
}

impl LaneTracker {
    pub(crate) fn new(desc: &GraphDesc, subs: &[usize], positions: usize, queues: &Queues) -> Self {
        let active = queues.async_family.is_some();
        let families = [
            queues.main_family,
            queues.async_family.unwrap_or(queues.main_family),
        ];
        let subs = desc
            .resources
            .iter()
            .zip(subs)
            .map(|(r, &n)| {
                // History images are made (first frame) and swapchain
                // images acquired in the main lane's first submission:
                // the async lane waits for it. Other imports finished
                // with an earlier frame (the runner orders frames).
                let made_at_start = matches!(r.origin, Origin::History(..))
                    || r.output == Some(crate::graph::declare::desc::Output::Present);
                let start = match r.origin {
                    Origin::Transient => SubLanes::default(),
                    _ => SubLanes {
                        write: made_at_start.then_some((Lane::Main, Point::Start)),
                        reads: [None, None],
                        last: [Some(Point::Start), None],
                        owner: Some(Lane::Main),
                    },
                };
                vec![start; if active { n } else { 0 }]
            })
            .collect();
        LaneTracker {
            families,
            active,
            subs,
            last_of: vec![None; desc.resources.len()],
            deps: Vec::new(),
            releases: vec![Vec::new(); if active { positions } else { 0 }],
            start_releases: Vec::new(),
        }
    }

    /// Whether `lane`'s use of the subresource needs its ownership moved
    /// from the other lane's queue family.
    pub(crate) fn needs_transfer(&self, r: usize, sub: usize, lane: Lane) -> bool {
        self.active
            && self.families[0] != self.families[1]
            && self.subs[r][sub].owner == Some(lane.other())
    }

    /// The transient `r` starts where `occupants` lived: a dependency on
    /// each occupant last used on the other lane.
    pub(crate) fn handover(&mut self, occupants: &[usize], at: Point, lane: Lane) {
        if !self.active {
            return;
        }
        for &q in occupants {
            if let Some((l, p)) = self.last_of[q] {
                if l != lane {
                    self.deps.push((p, at));
                }
            }
        }
    }

    /// Records an access of subresource `sub` of `r` at `at` on `lane`
    /// that needs `key` (a barrier, if any); returns the barrier to record
    /// before it, an acquire when ownership moves (its release recorded
    /// after the other lane's last use).
    /// `pending` is what the subresource's pending accesses need a release
    /// to wait for: their stages and the writes among them.
    pub(crate) fn access(
        &mut self,
        (r, sub): (usize, usize),
        at: Point,
        lane: Lane,
        (writes, pending): (bool, (vk::PipelineStageFlags2, vk::AccessFlags2)),
        key: Option<Key>,
    ) -> Option<Key> {
        if !self.active {
            return key;
        }
        self.last_of[r] = Some((lane, at));
        let other = lane.other();
        let transfer = self.needs_transfer(r, sub, lane);
        let s = &mut self.subs[r][sub];
        let mut key = key;
        if key.is_some() || transfer {
            if let Some((l, p)) = s.write {
                if l == other {
                    self.deps.push((p, at));
                }
            }
            let layout_change = key.is_some_and(|k| k.4 != k.5);
            if writes || layout_change {
                if let Some(p) = s.reads[other.index()] {
                    self.deps.push((p, at));
                }
            }
        }
        if let (true, Some(k)) = (transfer, key) {
            let families = Some((self.families[other.index()], self.families[lane.index()]));
            let release = (
                k.0 | pending.0,
                k.1 | pending.1,
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
                k.4,
                k.5,
                families,
            );
            let from = s.last[other.index()].unwrap_or(Point::Start);
            match from {
                Point::Pass(pos) => self.releases[pos].push((r, sub, release)),
                _ => self.start_releases.push((r, sub, release)),
            }
            self.deps.push((from, at));
            key = Some((
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
                k.2,
                k.3,
                k.4,
                k.5,
                families,
            ));
        }
        s.owner = Some(lane);
        if writes {
            s.write = Some((lane, at));
            s.reads = [None, None];
        } else {
            s.reads[lane.index()] = Some(at);
        }
        s.last[lane.index()] = Some(at);
        key
    }
}

/// Each position's lane: the async lane for passes that ask for it, when
/// the plan has one.
pub(crate) fn lanes(desc: &GraphDesc, order: &[PassId], queues: &Queues) -> Vec<Lane> {
    order
        .iter()
        .map(
            |&p| match (queues.async_family, desc.passes[p].async_queue) {
                (Some(_), true) => Lane::Async,
                _ => Lane::Main,
            },
        )
        .collect()
}

/// The frame's submissions: runs of one lane, a main submission first when
/// the frame's start must release something to the async lane (or an
/// async pass depends on the frame's start), and one last on the main lane
/// for the final barriers; each waits for the other lane's value only when
/// no earlier wait of its lane implies it.
pub(crate) fn submissions(
    lanes: &[Lane],
    deps: &[(Point, Point)],
    start_releases: bool,
) -> Vec<Submission> {
    let mut subs: Vec<Submission> = Vec::new();
    let mut count = [0u64; 2];
    let mut push = |subs: &mut Vec<Submission>, lane: Lane, passes: Range<usize>| {
        count[lane.index()] += 1;
        subs.push(Submission {
            lane,
            passes,
            wait: None,
            value: count[lane.index()],
        });
    };
    let single = lanes.iter().all(|&l| l == Lane::Main);
    if single {
        return vec![Submission {
            lane: Lane::Main,
            passes: 0..lanes.len(),
            wait: None,
            value: 1,
        }];
    }
    let needs_start = start_releases || deps.iter().any(|(f, _)| *f == Point::Start);
    if lanes.first() == Some(&Lane::Async) && needs_start {
        push(&mut subs, Lane::Main, 0..0);
    }
    let mut at = 0;
    while at < lanes.len() {
        let lane = lanes[at];
        let end = (at..lanes.len())
            .find(|&i| lanes[i] != lane)
            .unwrap_or(lanes.len());
        push(&mut subs, lane, at..end);
        at = end;
    }
    if lanes.last() != Some(&Lane::Main) {
        push(&mut subs, Lane::Main, lanes.len()..lanes.len());
    }
    let first_main = subs.iter().position(|s| s.lane == Lane::Main).unwrap_or(0);
    let last_main = subs.iter().rposition(|s| s.lane == Lane::Main).unwrap_or(0);
    let index = |p: Point| match p {
        Point::Start => first_main,
        Point::End => last_main,
        Point::Pass(pos) => subs
            .iter()
            .position(|s| s.passes.contains(&pos))
            .unwrap_or(last_main),
    };
    let mut required = vec![0u64; subs.len()];
    for &(from, to) in deps {
        let (f, t) = (index(from), index(to));
        if subs[f].lane != subs[t].lane && f < t {
            required[t] = required[t].max(subs[f].value);
        }
    }
    // The frame ends when both lanes have: the last main submission joins
    // the async lane's last.
    if let Some(last_async) = subs.iter().rposition(|s| s.lane == Lane::Async) {
        if last_async < last_main {
            required[last_main] = required[last_main].max(subs[last_async].value);
        }
    }
    let mut known = [0u64; 2];
    for (s, need) in subs.iter_mut().zip(required) {
        let k = &mut known[s.lane.index()];
        if need > *k {
            s.wait = Some(need);
            *k = need;
        }
    }
    subs
}

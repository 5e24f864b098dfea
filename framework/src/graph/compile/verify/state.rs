//! One subresource's pending accesses and what barriers, semaphore waits
//! and uses do to them.

use ash::vk;

use super::scopes::{
    accesses, all_stages, first_scope, meta, second_scope, Accesses, Stages, READ_BITS,
};
use crate::graph::compile::barriers::{Barrier, WRITE_BITS};
use crate::graph::compile::queues::Lane;
use crate::graph::declare::desc::ResourceState;

/// Who made an access: a pass (by position), the frame's start state, or
/// a barrier's layout transition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum By {
    Pass(usize),
    Start,
    Transition,
}

/// Where a hazard was found.
#[derive(Debug, Clone, Copy)]
pub(super) enum Where {
    Before(usize),
    In(usize),
    After(usize),
    FrameStart,
    AfterLast,
    End,
}

/// The queue a barrier or a use is recorded on, and what it knows of the
/// other queue.
#[derive(Debug, Clone, Copy)]
pub(super) struct Queue {
    pub(super) lane: Lane,
    /// This submission's value on its lane's timeline.
    pub(super) value: u64,
    /// The other lane's value this lane has waited for so far.
    pub(super) known: u64,
    /// This lane's own value known complete through a round trip (it
    /// waited for the other lane's submission that had waited for this
    /// value).
    pub(super) own_done: u64,
    /// Per lane, its queue family.
    pub(super) families: [u32; 2],
}

impl Queue {
    fn family(&self, lane: Lane) -> u32 {
        self.families[(lane == Lane::Async) as usize]
    }

    /// Whether the two lanes are queues of different families (whose
    /// resources change owner by transfers).
    pub(super) fn families_differ(&self) -> bool {
        self.transfers()
    }

    fn transfers(&self) -> bool {
        self.families[0] != self.families[1]
    }

    /// Whether an access on `lane` in a submission of `value` is complete
    /// before this queue's commands from here: its own lane's (ordered by
    /// barriers) never is; the other lane's is once a semaphore wait
    /// covered it.
    fn joined(&self, lane: Lane, value: u64) -> bool {
        if lane != self.lane {
            value <= self.known
        } else {
            value <= self.own_done
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Write {
    pub(super) by: By,
    pub(super) stage: Stages,
    pub(super) access: Accesses,
    /// Stages (with the logically later ones) ordered after it.
    pub(super) chain: Stages,
    pub(super) available: bool,
    /// (stages, accesses) it was made visible to.
    pub(super) visible: Vec<(Stages, Accesses)>,
    pub(super) lane: Lane,
    pub(super) value: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Read {
    pub(super) by: By,
    pub(super) stage: Stages,
    pub(super) chain: Stages,
    pub(super) lane: Lane,
    pub(super) value: u64,
}

/// A release of queue-family ownership, waiting for its acquire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Release {
    to: Lane,
    value: u64,
    old: vk::ImageLayout,
    new: vk::ImageLayout,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Sub {
    pub(super) layout: vk::ImageLayout,
    pub(super) write: Option<Write>,
    pub(super) reads: Vec<Read>,
    /// Contents discarded by a transition from `UNDEFINED` since the last
    /// write.
    pub(super) discarded: bool,
    /// The lane whose queue family owns it (`None`: not yet used).
    pub(super) owner: Option<Lane>,
    release: Option<Release>,
}

/// Whether a barrier's first scope holds an access of `stage`, ordered
/// before the barrier through `chain`.
pub(super) fn in_first_scope(b: &Barrier, stage: Stages, chain: Stages) -> bool {
    let first = first_scope(b.src_stage);
    (stage != Stages::NONE && first.contains(meta(stage) & all_stages())) || first.intersects(chain)
}

fn lane_name(l: Lane) -> &'static str {
    match l {
        Lane::Main => "the main queue",
        Lane::Async => "the async queue",
    }
}

/// Checks that every pending access is in `b`'s first scope (or complete
/// through a semaphore wait) and the write available: what a layout
/// transition or a release needs.
fn all_before(s: &Sub, b: &Barrier, q: &Queue, what: &str) -> Result<(), String> {
    if let Some(w) = &s.write {
        let done = q.joined(w.lane, w.value);
        if !done && w.lane != q.lane {
            return Err(format!(
                "the {what} on {} is not ordered after the write by {} on {} (no semaphore wait)",
                lane_name(q.lane),
                by(w.by),
                lane_name(w.lane)
            ));
        }
        if !done && !in_first_scope(b, w.stage, w.chain) {
            return Err(format!(
                "the {what} is not ordered after the write by {}",
                by(w.by)
            ));
        }
        let in_access_scope = meta(b.src_stage).contains(meta(w.stage) & all_stages())
            && accesses(b.src_access).contains(w.access);
        if !done && !w.available && !in_access_scope {
            return Err(format!(
                "the write by {} is not made available before the {what}",
                by(w.by)
            ));
        }
    }
    for r in &s.reads {
        let done = q.joined(r.lane, r.value);
        if !done && (r.lane != q.lane || !in_first_scope(b, r.stage, r.chain)) {
            return Err(format!(
                "the {what} is not ordered after the read by {} on {}",
                by(r.by),
                lane_name(r.lane)
            ));
        }
    }
    Ok(())
}

pub(super) fn apply_barrier(
    s: &mut Sub,
    b: &Barrier,
    is_image: bool,
    q: &Queue,
) -> Result<(), String> {
    let second = second_scope(b.dst_stage);
    let dst = (meta(b.dst_stage), accesses(b.dst_access));
    if let Some((from, to)) = b.queue_families {
        return ownership(s, b, is_image, q, (from, to), (second, dst));
    }
    let transition = is_image && b.old_layout != b.new_layout;
    if transition {
        all_before(s, b, q, "layout transition")?;
    }
    if let Some(w) = s.write.as_mut().filter(|w| w.lane == q.lane) {
        if in_first_scope(b, w.stage, w.chain) {
            w.chain |= second;
            let in_access_scope = meta(b.src_stage).contains(meta(w.stage) & all_stages())
                && accesses(b.src_access).contains(w.access);
            if in_access_scope || w.available {
                w.available = true;
                w.visible.push(dst);
            }
        }
    }
    for r in s.reads.iter_mut().filter(|r| r.lane == q.lane) {
        if in_first_scope(b, r.stage, r.chain) {
            r.chain |= second;
        }
    }
    if transition {
        if b.old_layout == vk::ImageLayout::UNDEFINED {
            s.discarded = true;
            // Discarded contents need no transfer: the queue takes them.
            s.owner = Some(q.lane);
        } else if b.old_layout != s.layout {
            return Err(format!(
                "the barrier moves it from {:?}, but it is in {:?}",
                b.old_layout, s.layout
            ));
        }
        transitioned(s, b.new_layout, q, (second, dst));
    }
    Ok(())
}

fn transitioned(
    s: &mut Sub,
    layout: vk::ImageLayout,
    q: &Queue,
    (second, dst): (Stages, (Stages, Accesses)),
) {
    s.layout = layout;
    s.write = Some(Write {
        by: By::Transition,
        stage: Stages::NONE,
        access: Accesses::NONE,
        chain: second,
        available: true,
        visible: vec![dst],
        lane: q.lane,
        value: q.value,
    });
    s.reads.clear();
}

/// A release (on the source family's queue) or an acquire (on the
/// destination's).
fn ownership(
    s: &mut Sub,
    b: &Barrier,
    is_image: bool,
    q: &Queue,
    (from, to): (u32, u32),
    scopes: (Stages, (Stages, Accesses)),
) -> Result<(), String> {
    let other = match q.lane {
        Lane::Main => Lane::Async,
        Lane::Async => Lane::Main,
    };
    if !q.transfers() || from == to {
        return Err(format!(
            "a queue-family transfer from family {from} to {to} between queues of one family"
        ));
    }
    if from == q.family(q.lane) && to == q.family(other) {
        // Release.
        if s.owner != Some(q.lane) {
            return Err(format!(
                "{} releases it, but does not own it",
                lane_name(q.lane)
            ));
        }
        all_before(s, b, q, "release")?;
        if let Some(w) = s.write.as_mut() {
            w.available = true;
        }
        if is_image && b.old_layout != s.layout && b.old_layout != vk::ImageLayout::UNDEFINED {
            return Err(format!(
                "the release moves it from {:?}, but it is in {:?}",
                b.old_layout, s.layout
            ));
        }
        s.release = Some(Release {
            to: other,
            value: q.value,
            old: b.old_layout,
            new: b.new_layout,
        });
        return Ok(());
    }
    if to == q.family(q.lane) && from == q.family(other) {
        // Acquire.
        let Some(rel) = s.release.filter(|r| r.to == q.lane) else {
            return Err(format!(
                "{} acquires it, but nothing released it to that queue",
                lane_name(q.lane)
            ));
        };
        if rel.value > q.known {
            return Err(format!(
                "the acquire on {} does not wait (by semaphore) for its release",
                lane_name(q.lane)
            ));
        }
        if (rel.old, rel.new) != (b.old_layout, b.new_layout) {
            return Err(format!(
                "the acquire's layouts {:?} → {:?} differ from the release's {:?} → {:?}",
                b.old_layout, b.new_layout, rel.old, rel.new
            ));
        }
        s.release = None;
        s.owner = Some(q.lane);
        if is_image {
            transitioned(s, b.new_layout, q, scopes);
        } else {
            // Everything before the release is complete; visible to the
            // acquire's second scope.
            transitioned(s, s.layout, q, scopes);
        }
        return Ok(());
    }
    Err(format!(
        "a transfer from family {from} to {to} recorded on {}, whose family is {}",
        lane_name(q.lane),
        q.family(q.lane)
    ))
}

pub(super) fn by(b: By) -> String {
    match b {
        By::Pass(p) => format!("pass #{p}"),
        By::Start => "the frame's start state".to_string(),
        By::Transition => "a layout transition".to_string(),
    }
}

pub(super) use crate::graph::compile::needs::Need;

pub(super) fn check_use(
    s: &mut Sub,
    n: &Need,
    who: By,
    is_image: bool,
    q: &Queue,
) -> Result<(), String> {
    if is_image && s.layout != n.layout {
        return Err(format!(
            "it is in {:?}, the use needs {:?}",
            s.layout, n.layout
        ));
    }
    if q.transfers() && s.owner.is_some_and(|o| o != q.lane) {
        return Err(format!(
            "{} uses it while the other queue's family owns it (no acquire)",
            lane_name(q.lane)
        ));
    }
    let stages = meta(n.stage) & all_stages();
    if let Some(w) = s
        .write
        .as_ref()
        .filter(|w| !(w.lane == q.lane && q.joined(w.lane, w.value)))
    {
        if w.lane != q.lane {
            if !q.joined(w.lane, w.value) {
                return Err(format!(
                    "it is not ordered after the write by {} on {} (no semaphore wait)",
                    by(w.by),
                    lane_name(w.lane)
                ));
            }
        } else {
            if !w.chain.contains(stages) {
                return Err(format!(
                    "it is not ordered after the write by {} ({:?})",
                    by(w.by),
                    w.access
                ));
            }
            // A write after reads that were themselves ordered after the
            // write needs the write available, not visible (as the
            // validation layer rules too); everything else needs it
            // visible.
            let wanted = if n.writes && !s.reads.is_empty() && w.available {
                accesses(n.access) & !WRITE_BITS
            } else {
                accesses(n.access)
            };
            for bit in (0..64).map(|i| Accesses::from_raw(1 << i)) {
                if !wanted.contains(bit) || bit == Accesses::NONE {
                    continue;
                }
                let seen = w
                    .visible
                    .iter()
                    .any(|&(st, ac)| st.contains(stages) && ac.contains(bit));
                if !seen {
                    return Err(format!(
                        "the write by {} is not visible to its {:?}",
                        by(w.by),
                        bit
                    ));
                }
            }
        }
    }
    if n.reads && s.discarded {
        return Err("it reads contents a transition from UNDEFINED discarded".to_string());
    }
    s.owner = Some(q.lane);
    if n.writes {
        for r in &s.reads {
            let ordered = if r.lane == q.lane {
                r.chain.contains(stages) || q.joined(r.lane, r.value)
            } else {
                q.joined(r.lane, r.value)
            };
            if !ordered {
                return Err(format!(
                    "the write is not ordered after the read by {} on {}",
                    by(r.by),
                    lane_name(r.lane)
                ));
            }
        }
        s.write = Some(Write {
            by: who,
            stage: n.stage,
            access: n.access & WRITE_BITS,
            chain: Stages::NONE,
            available: false,
            visible: Vec::new(),
            lane: q.lane,
            value: q.value,
        });
        s.reads.clear();
        s.discarded = false;
    } else {
        s.reads.retain(|r| r.stage != n.stage || r.lane != q.lane);
        s.reads.push(Read {
            by: who,
            stage: n.stage,
            chain: Stages::NONE,
            lane: q.lane,
            value: q.value,
        });
    }
    Ok(())
}

/// A subresource as a frame finds it in `state` (an import's, or a history
/// image's boundary state), owned by the main queue.
pub(super) fn start(state: ResourceState) -> Sub {
    let writes = state.access.intersects(WRITE_BITS);
    Sub {
        layout: state.layout,
        write: writes.then_some(Write {
            by: By::Start,
            stage: state.stage,
            access: state.access & WRITE_BITS,
            chain: Stages::NONE,
            available: false,
            visible: Vec::new(),
            lane: Lane::Main,
            value: 0,
        }),
        reads: if writes || state.stage == Stages::NONE {
            Vec::new()
        } else {
            vec![Read {
                by: By::Start,
                stage: state.stage,
                chain: Stages::NONE,
                lane: Lane::Main,
                value: 0,
            }]
        },
        discarded: false,
        owner: Some(Lane::Main),
        release: None,
    }
}

/// A history image as the runner leaves it before its first frame: in the
/// boundary layout, made visible to everything, owned by the main queue.
pub(super) fn prepared(layout: vk::ImageLayout) -> Sub {
    Sub {
        layout,
        write: Some(Write {
            by: By::Start,
            stage: Stages::NONE,
            access: Accesses::NONE,
            chain: all_stages(),
            available: true,
            visible: vec![(all_stages(), READ_BITS | WRITE_BITS)],
            lane: Lane::Main,
            value: 0,
        }),
        reads: Vec::new(),
        discarded: false,
        owner: Some(Lane::Main),
        release: None,
    }
}

/// A transient before its first use.
pub(super) fn transient() -> Sub {
    Sub {
        layout: vk::ImageLayout::UNDEFINED,
        write: None,
        reads: Vec::new(),
        discarded: false,
        owner: None,
        release: None,
    }
}

impl Sub {
    /// The start state as the main lane's first submission leaves it.
    pub(super) fn made_by_first_submission(mut self) -> Sub {
        if let Some(w) = &mut self.write {
            w.value = 1;
        }
        for r in &mut self.reads {
            r.value = 1;
        }
        self
    }

    /// The start of the next frame: the previous frame's main-queue start
    /// accesses count as complete on every lane (the frame's fence and the
    /// next frame's first submission order them).
    pub(super) fn next_frame(mut self) -> Sub {
        // What the async queue did is complete: the main queue's last
        // submission waited for it.
        if let Some(w) = &mut self.write {
            if w.lane == Lane::Async {
                w.chain = all_stages();
                w.available = true;
                w.visible = vec![(all_stages(), READ_BITS | WRITE_BITS)];
            }
            w.lane = Lane::Main;
            w.value = 0;
        }
        for r in &mut self.reads {
            if r.lane == Lane::Async {
                r.chain = all_stages();
            }
            r.lane = Lane::Main;
            r.value = 0;
        }
        self
    }
}

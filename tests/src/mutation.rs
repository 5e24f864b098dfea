//! Mutation testing of the barrier verifier: every mutant of a plan (a
//! barrier deleted, a mask bit cleared, a semaphore wait dropped), judged
//! by `Plan::verify` and by the reference that credits every barrier's
//! execution dependency.

use lanterna::graph::verify::{verify_with, Chains};
use lanterna::graph::{Barrier, GraphDesc, Plan};
use lanterna::vk;

/// Where a barrier list of a plan lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum List {
    /// Before the pass at this position.
    Before(usize),
    /// The releases after the pass at this position.
    After(usize),
    /// The releases at the frame's start.
    Start,
    /// The final barriers.
    Final,
}

fn list_mut(plan: &mut Plan, list: List) -> &mut Vec<Barrier> {
    match list {
        List::Before(pos) => &mut plan.barriers[pos],
        List::After(pos) => &mut plan.releases[pos],
        List::Start => &mut plan.start_releases,
        List::Final => &mut plan.final_barriers,
    }
}

fn barrier_mut(plan: &mut Plan, at: (List, usize)) -> &mut Barrier {
    &mut list_mut(plan, at.0)[at.1]
}

fn places(plan: &Plan) -> Vec<(List, usize)> {
    let mut out = Vec::new();
    for (pos, list) in plan.barriers.iter().enumerate() {
        out.extend((0..list.len()).map(|i| (List::Before(pos), i)));
    }
    for (pos, list) in plan.releases.iter().enumerate() {
        out.extend((0..list.len()).map(|i| (List::After(pos), i)));
    }
    out.extend((0..plan.start_releases.len()).map(|i| (List::Start, i)));
    out.extend((0..plan.final_barriers.len()).map(|i| (List::Final, i)));
    out
}

/// One mutation: delete a barrier, clear one bit of one of its masks, or
/// drop a submission's semaphore wait.
#[derive(Debug, Clone, Copy)]
pub enum Mutation {
    /// The barrier at this place deleted.
    Delete((List, usize)),
    /// This bit cleared from its source stages.
    SrcStage((List, usize), u64),
    /// This bit cleared from its source accesses.
    SrcAccess((List, usize), u64),
    /// This bit cleared from its destination stages.
    DstStage((List, usize), u64),
    /// This bit cleared from its destination accesses.
    DstAccess((List, usize), u64),
    /// The semaphore wait of this submission dropped.
    DropWait(usize),
}

impl Mutation {
    /// Applies the mutation to `plan`.
    pub fn apply(self, plan: &mut Plan) {
        match self {
            Mutation::Delete((list, i)) => {
                list_mut(plan, list).remove(i);
            }
            Mutation::SrcStage(at, bit) => {
                let b = barrier_mut(plan, at);
                b.src_stage = vk::PipelineStageFlags2::from_raw(b.src_stage.as_raw() & !bit);
            }
            Mutation::SrcAccess(at, bit) => {
                let b = barrier_mut(plan, at);
                b.src_access = vk::AccessFlags2::from_raw(b.src_access.as_raw() & !bit);
            }
            Mutation::DstStage(at, bit) => {
                let b = barrier_mut(plan, at);
                b.dst_stage = vk::PipelineStageFlags2::from_raw(b.dst_stage.as_raw() & !bit);
            }
            Mutation::DstAccess(at, bit) => {
                let b = barrier_mut(plan, at);
                b.dst_access = vk::AccessFlags2::from_raw(b.dst_access.as_raw() & !bit);
            }
            Mutation::DropWait(i) => plan.submissions[i].wait = None,
        }
    }
}

/// Every mutant of a plan: each barrier deleted, each set bit of each of
/// its four masks cleared (the smallest weakening of each), and each
/// semaphore wait dropped.
pub fn mutations(plan: &Plan) -> Vec<Mutation> {
    let bits = |raw: u64| (0..64).map(|k| 1u64 << k).filter(move |b| raw & b != 0);
    let mut out = Vec::new();
    for at in places(plan) {
        out.push(Mutation::Delete(at));
        let b = *barrier_mut(&mut plan.clone(), at);
        out.extend(bits(b.src_stage.as_raw()).map(|k| Mutation::SrcStage(at, k)));
        out.extend(bits(b.src_access.as_raw()).map(|k| Mutation::SrcAccess(at, k)));
        out.extend(bits(b.dst_stage.as_raw()).map(|k| Mutation::DstStage(at, k)));
        out.extend(bits(b.dst_access.as_raw()).map(|k| Mutation::DstAccess(at, k)));
    }
    for (i, sub) in plan.submissions.iter().enumerate() {
        if sub.wait.is_some() {
            out.push(Mutation::DropWait(i));
        }
    }
    out
}

/// Counts over a corpus.
#[derive(Debug, Default)]
pub struct Tally {
    /// Plans checked.
    pub plans: usize,
    /// Their mutants.
    pub mutants: usize,
    /// Wrong under the reference (every barrier's execution dependency
    /// credited).
    pub wrong: usize,
    /// Flagged by `Plan::verify`.
    pub flagged: usize,
    /// Flagged though the reference finds them right.
    pub stricter: usize,
}

/// Checks that `plan` (compiled from `desc`) verifies, and that every
/// mutant of it the reference finds wrong `Plan::verify` flags (panics
/// naming the mutant otherwise); counts into `tally`.
pub fn check_plan(desc: &GraphDesc, plan: &Plan, tally: &mut Tally) {
    verify_with(desc, plan, Chains::Own).expect("the compiled plan verifies");
    verify_with(desc, plan, Chains::Every).expect("the compiled plan verifies (reference)");
    tally.plans += 1;
    for m in mutations(plan) {
        let mut mutant = plan.clone();
        m.apply(&mut mutant);
        let wrong = verify_with(desc, &mutant, Chains::Every).is_err();
        let flagged = plan_flagged(desc, &mutant);
        tally.mutants += 1;
        tally.wrong += wrong as usize;
        tally.flagged += flagged as usize;
        tally.stricter += (flagged && !wrong) as usize;
        assert!(
            flagged || !wrong,
            "mutant {m:?} of a plan is wrong but not flagged:\n{desc:#?}"
        );
    }
}

fn plan_flagged(desc: &GraphDesc, plan: &Plan) -> bool {
    plan.verify(desc).is_err()
}

//! A proof that a plan's barriers cover every hazard: the plan's accesses
//! and barriers replayed per subresource, in execution order, with the
//! synchronization2 rules of execution and memory dependencies.
//!
//! Each subresource keeps its pending accesses: the last write (and the
//! stages it is ordered before, whether it was made available, and to
//! which stages and accesses it was made visible) and the reads since. A
//! barrier on the resource extends the ordering of every pending access in
//! its first scope (stages named or logically earlier, or chained through
//! an earlier barrier), makes a write in its first access scope available,
//! and makes available writes visible to its second access scope. A layout
//! transition must be ordered after every pending access and is itself a
//! write. A use then needs: its layout; after a write, to be ordered after
//! it with the write visible to each of its accesses (read after write,
//! write after write); a write, to be ordered after every read since (write
//! after read). A transient that takes over another's bytes inherits that
//! one's pending accesses (the aliasing handover). The frame's end checks
//! each output's and import's final state; with history images, a second
//! frame is replayed with the pair swapped, across the boundary.
//!
//! The check credits a resource's hazards to that resource's own barriers
//! only (memory dependencies are per resource anyway; an execution
//! dependency that only another resource's barrier happens to provide is
//! reported), so it is linear in the plan's size.

use ash::vk;

use super::access::Access;
use super::barriers::{Barrier, WRITE_BITS};
use super::declare::{GraphDesc, HistoryRole, Origin, Output, ResourceKind, ResourceState};
use super::memory::Occupancy;
use super::plan::Plan;
use crate::error::{GraphError, Result};

type Stages = vk::PipelineStageFlags2;
type Accesses = vk::AccessFlags2;

/// The stages of the graphics pipeline in logical order (stages of one
/// rank are unordered among themselves).
const GRAPHICS_ORDER: [Stages; 11] = [
    Stages::DRAW_INDIRECT,
    Stages::from_raw(Stages::INDEX_INPUT.as_raw() | Stages::VERTEX_ATTRIBUTE_INPUT.as_raw()),
    Stages::VERTEX_SHADER,
    Stages::TESSELLATION_CONTROL_SHADER,
    Stages::TESSELLATION_EVALUATION_SHADER,
    Stages::GEOMETRY_SHADER,
    Stages::FRAGMENT_SHADING_RATE_ATTACHMENT_KHR,
    Stages::EARLY_FRAGMENT_TESTS,
    Stages::FRAGMENT_SHADER,
    Stages::LATE_FRAGMENT_TESTS,
    Stages::COLOR_ATTACHMENT_OUTPUT,
];

const TRANSFER: Stages = Stages::from_raw(
    Stages::COPY.as_raw()
        | Stages::BLIT.as_raw()
        | Stages::RESOLVE.as_raw()
        | Stages::CLEAR.as_raw(),
);

fn graphics_stages() -> Stages {
    GRAPHICS_ORDER.iter().fold(Stages::NONE, |a, &s| a | s)
}

/// Every stage bit the verifier knows.
fn all_stages() -> Stages {
    graphics_stages() | Stages::COMPUTE_SHADER | TRANSFER | Stages::HOST
}

/// Meta stages replaced by the stages they stand for (access scopes use
/// these, without logically earlier or later stages).
fn meta(s: Stages) -> Stages {
    let mut out = s;
    if s.intersects(Stages::ALL_COMMANDS) {
        return all_stages();
    }
    if s.intersects(Stages::ALL_GRAPHICS) {
        out |= graphics_stages();
    }
    if s.intersects(Stages::ALL_TRANSFER) {
        out |= TRANSFER;
    }
    if s.intersects(Stages::VERTEX_INPUT) {
        out |= Stages::INDEX_INPUT | Stages::VERTEX_ATTRIBUTE_INPUT;
    }
    if s.intersects(Stages::PRE_RASTERIZATION_SHADERS) {
        out |= Stages::VERTEX_SHADER
            | Stages::TESSELLATION_CONTROL_SHADER
            | Stages::TESSELLATION_EVALUATION_SHADER
            | Stages::GEOMETRY_SHADER;
    }
    out & (all_stages() | Stages::TOP_OF_PIPE | Stages::BOTTOM_OF_PIPE)
}

/// A first synchronization scope: the stages named and those logically
/// earlier.
fn first_scope(s: Stages) -> Stages {
    let m = meta(s);
    if m.contains(Stages::BOTTOM_OF_PIPE) {
        return all_stages();
    }
    let mut out = m & all_stages();
    for (i, &rank) in GRAPHICS_ORDER.iter().enumerate() {
        if m.intersects(rank) {
            for &earlier in &GRAPHICS_ORDER[..i] {
                out |= earlier;
            }
        }
    }
    if m.intersects(Stages::COMPUTE_SHADER) {
        out |= Stages::DRAW_INDIRECT;
    }
    out
}

/// A second synchronization scope: the stages named and those logically
/// later.
fn second_scope(s: Stages) -> Stages {
    let m = meta(s);
    if m.contains(Stages::TOP_OF_PIPE) {
        return all_stages();
    }
    let mut out = m & all_stages();
    for (i, &rank) in GRAPHICS_ORDER.iter().enumerate() {
        if m.intersects(rank) {
            for &later in &GRAPHICS_ORDER[i + 1..] {
                out |= later;
            }
        }
    }
    if m.intersects(Stages::DRAW_INDIRECT) {
        out |= Stages::COMPUTE_SHADER;
    }
    out
}

const READ_BITS: Accesses = Accesses::from_raw(
    Accesses::INDIRECT_COMMAND_READ.as_raw()
        | Accesses::INDEX_READ.as_raw()
        | Accesses::VERTEX_ATTRIBUTE_READ.as_raw()
        | Accesses::UNIFORM_READ.as_raw()
        | Accesses::INPUT_ATTACHMENT_READ.as_raw()
        | Accesses::SHADER_SAMPLED_READ.as_raw()
        | Accesses::SHADER_STORAGE_READ.as_raw()
        | Accesses::COLOR_ATTACHMENT_READ.as_raw()
        | Accesses::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
        | Accesses::TRANSFER_READ.as_raw()
        | Accesses::HOST_READ.as_raw(),
);

/// Meta accesses replaced by the accesses they stand for.
fn accesses(a: Accesses) -> Accesses {
    let mut out = a;
    if a.intersects(Accesses::MEMORY_READ) {
        out |= READ_BITS;
    }
    if a.intersects(Accesses::MEMORY_WRITE) {
        out |= WRITE_BITS;
    }
    if a.intersects(Accesses::SHADER_READ) {
        out |= Accesses::SHADER_SAMPLED_READ | Accesses::SHADER_STORAGE_READ;
    }
    if a.intersects(Accesses::SHADER_WRITE) {
        out |= Accesses::SHADER_STORAGE_WRITE;
    }
    out
}

/// Who made an access: a pass (by position), the frame's start state, or
/// a barrier's layout transition.
#[derive(Debug, Clone, Copy, PartialEq)]
enum By {
    Pass(usize),
    Start,
    Transition,
}

/// Where a hazard was found.
#[derive(Debug, Clone, Copy)]
enum Where {
    Before(usize),
    In(usize),
    AfterLast,
    End,
}

#[derive(Debug, Clone, PartialEq)]
struct Write {
    by: By,
    stage: Stages,
    access: Accesses,
    /// Stages (with the logically later ones) ordered after it.
    chain: Stages,
    available: bool,
    /// (stages, accesses) it was made visible to.
    visible: Vec<(Stages, Accesses)>,
}

#[derive(Debug, Clone, PartialEq)]
struct Read {
    by: By,
    stage: Stages,
    chain: Stages,
}

#[derive(Debug, Clone, PartialEq)]
struct Sub {
    layout: vk::ImageLayout,
    write: Option<Write>,
    reads: Vec<Read>,
    /// Contents discarded by a transition from `UNDEFINED` since the last
    /// write.
    discarded: bool,
}

/// Whether a barrier's first scope holds an access of `stage`, ordered
/// before the barrier through `chain`.
fn in_first_scope(b: &Barrier, stage: Stages, chain: Stages) -> bool {
    let first = first_scope(b.src_stage);
    (stage != Stages::NONE && first.contains(meta(stage) & all_stages())) || first.intersects(chain)
}

fn apply_barrier(s: &mut Sub, b: &Barrier, is_image: bool) -> std::result::Result<(), String> {
    let second = second_scope(b.dst_stage);
    let dst = (meta(b.dst_stage), accesses(b.dst_access));
    let transition = is_image && b.old_layout != b.new_layout;
    if let Some(w) = &mut s.write {
        if in_first_scope(b, w.stage, w.chain) {
            w.chain |= second;
            let in_access_scope = meta(b.src_stage).contains(meta(w.stage) & all_stages())
                && accesses(b.src_access).contains(w.access);
            if in_access_scope || w.available {
                w.available = true;
                w.visible.push(dst);
            }
        } else if transition {
            return Err(format!(
                "the layout transition is not ordered after the write by {}",
                by(w.by)
            ));
        }
        if transition && !w.available {
            return Err(format!(
                "the write by {} is not made available before the layout transition",
                by(w.by)
            ));
        }
    }
    for r in &mut s.reads {
        if in_first_scope(b, r.stage, r.chain) {
            r.chain |= second;
        } else if transition {
            return Err(format!(
                "the layout transition is not ordered after the read by {}",
                by(r.by)
            ));
        }
    }
    if transition {
        if b.old_layout == vk::ImageLayout::UNDEFINED {
            s.discarded = true;
        } else if b.old_layout != s.layout {
            return Err(format!(
                "the barrier moves it from {:?}, but it is in {:?}",
                b.old_layout, s.layout
            ));
        }
        s.layout = b.new_layout;
        s.write = Some(Write {
            by: By::Transition,
            stage: Stages::NONE,
            access: Accesses::NONE,
            chain: second,
            available: true,
            visible: vec![dst],
        });
        s.reads.clear();
    }
    Ok(())
}

fn by(b: By) -> String {
    match b {
        By::Pass(p) => format!("pass #{p}"),
        By::Start => "the frame's start state".to_string(),
        By::Transition => "a layout transition".to_string(),
    }
}

/// A use (all of one pass's uses of the subresource combined).
#[derive(Debug, Clone, Copy)]
struct Need {
    stage: Stages,
    access: Accesses,
    layout: vk::ImageLayout,
    reads: bool,
    writes: bool,
}

fn check_use(s: &mut Sub, n: &Need, who: By, is_image: bool) -> std::result::Result<(), String> {
    if is_image && s.layout != n.layout {
        return Err(format!(
            "it is in {:?}, the use needs {:?}",
            s.layout, n.layout
        ));
    }
    let stages = meta(n.stage) & all_stages();
    if let Some(w) = &s.write {
        if !w.chain.contains(stages) {
            return Err(format!(
                "it is not ordered after the write by {} ({:?})",
                by(w.by),
                w.access
            ));
        }
        // A write after reads that were themselves ordered after the
        // write needs the write available, not visible (as the validation
        // layer rules too); everything else needs it visible.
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
    if n.reads && s.discarded {
        return Err("it reads contents a transition from UNDEFINED discarded".to_string());
    }
    if n.writes {
        for r in &s.reads {
            if !r.chain.contains(stages) {
                return Err(format!(
                    "the write is not ordered after the read by {}",
                    by(r.by)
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
        });
        s.reads.clear();
        s.discarded = false;
    } else {
        s.reads.retain(|r| r.stage != n.stage);
        s.reads.push(Read {
            by: who,
            stage: n.stage,
            chain: Stages::NONE,
        });
    }
    Ok(())
}

/// A subresource as a frame finds it in `state` (an import's, or a history
/// image's boundary state).
fn start(state: ResourceState) -> Sub {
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
        }),
        reads: if writes || state.stage == Stages::NONE {
            Vec::new()
        } else {
            vec![Read {
                by: By::Start,
                stage: state.stage,
                chain: Stages::NONE,
            }]
        },
        discarded: false,
    }
}

/// A history image as the runner leaves it before its first frame: in the
/// boundary layout, made visible to everything.
fn prepared(layout: vk::ImageLayout) -> Sub {
    Sub {
        layout,
        write: Some(Write {
            by: By::Start,
            stage: Stages::NONE,
            access: Accesses::NONE,
            chain: all_stages(),
            available: true,
            visible: vec![(all_stages(), READ_BITS | WRITE_BITS)],
        }),
        reads: Vec::new(),
        discarded: false,
    }
}

fn transient() -> Sub {
    Sub {
        layout: vk::ImageLayout::UNDEFINED,
        write: None,
        reads: Vec::new(),
        discarded: false,
    }
}

fn unsynchronized(
    desc: &GraphDesc,
    plan: &Plan,
    (r, sub): (usize, usize),
    at: Where,
    why: String,
) -> crate::Error {
    let pass = |pos: usize| &desc.passes[plan.order[pos]].name;
    let at = match at {
        Where::Before(pos) => format!("in the barriers before pass '{}'", pass(pos)),
        Where::In(pos) => format!("in pass '{}'", pass(pos)),
        Where::AfterLast => "in the barriers after the last pass".to_string(),
        Where::End => "at the frame's end".to_string(),
    };
    let why = why.replace("pass #", "pass at position ");
    let (mip, layer) = match desc.resources[r].kind {
        ResourceKind::Image(info) => (sub as u32 % info.mip_levels, sub as u32 / info.mip_levels),
        ResourceKind::Buffer(_) => (0, 0),
    };
    GraphError::Unsynchronized {
        resource: desc.resources[r].name.clone(),
        mip,
        layer,
        at,
        why,
    }
    .into()
}

/// Which barriers order a resource's accesses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Chains {
    /// The resource's own barriers (linear in the plan's size; what
    /// [`verify`] does).
    Own,
    /// Every barrier, of any resource, as Vulkan's execution dependencies
    /// do (quadratic: a reference for tests, which tell a barrier that is
    /// really needed from one another resource's barrier happens to
    /// cover).
    Every,
}

/// Replays `plan` over `desc` and returns the first hazard no barrier
/// covers, naming the resource, the subresource, where and why.
pub fn verify(desc: &GraphDesc, plan: &Plan) -> Result<()> {
    verify_with(desc, plan, Chains::Own)
}

/// [`verify`], crediting execution dependencies as `chains` says.
pub fn verify_with(desc: &GraphDesc, plan: &Plan, chains: Chains) -> Result<()> {
    let dims: Vec<(u32, u32, bool)> = desc
        .resources
        .iter()
        .map(|r| match r.kind {
            ResourceKind::Image(i) => (i.mip_levels, i.layers, true),
            ResourceKind::Buffer(_) => (1, 1, false),
        })
        .collect();
    let fresh = |r: usize, first_frame: bool| -> Vec<Sub> {
        let (m, l, _) = dims[r];
        let sub = match desc.resources[r].origin {
            Origin::Transient => transient(),
            Origin::Imported(s) => start(s),
            Origin::History(pair, _) if first_frame => prepared(plan.history_states[pair].layout),
            Origin::History(pair, _) => start(plan.history_states[pair]),
        };
        vec![sub; (m * l) as usize]
    };
    let mut states: Vec<Vec<Sub>> = (0..desc.resources.len()).map(|r| fresh(r, true)).collect();
    let frames = if desc.histories.is_empty() { 1 } else { 2 };
    for frame in 0..frames {
        if frame == 1 {
            // The next frame: history pairs swap; everything else starts
            // again.
            let mut next: Vec<Vec<Sub>> =
                (0..desc.resources.len()).map(|r| fresh(r, false)).collect();
            for h in &desc.histories {
                next[h.previous] = states[h.current].clone();
                next[h.current] = states[h.previous].clone();
            }
            states = next;
        }
        replay_frame(desc, plan, &dims, &mut states, chains)?;
    }
    Ok(())
}

fn replay_frame(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    chains: Chains,
) -> Result<()> {
    let mut occupancy = Occupancy::default();
    let mut started = vec![false; desc.resources.len()];
    let mut needs: Vec<(usize, usize, Need)> = Vec::new();
    let mut seen: std::collections::HashMap<(usize, usize), usize> =
        std::collections::HashMap::new();
    for (pos, &p) in plan.order.iter().enumerate() {
        let pass = &desc.passes[p];
        // Transients starting here inherit the pending accesses of the
        // bytes they take over.
        for u in &pass.uses {
            let r = u.resource;
            if started[r] || desc.resources[r].origin != Origin::Transient {
                continue;
            }
            started[r] = true;
            let Some(place) = plan.placements[r] else {
                continue;
            };
            for q in occupancy.take_over(r, place) {
                let inherited: Vec<Sub> = states[q].clone();
                for sub in states[r].iter_mut() {
                    for s in &inherited {
                        if let Some(w) = &s.write {
                            inherit_write(sub, w);
                        }
                        sub.reads.extend(s.reads.iter().cloned());
                    }
                }
            }
        }
        batch(
            desc,
            plan,
            dims,
            states,
            &plan.barriers[pos],
            Where::Before(pos),
            chains,
        )?;
        needs.clear();
        seen.clear();
        let many = pass.uses.len() > 16;
        for u in &pass.uses {
            let (mips, _, _) = dims[u.resource];
            for layer in u.range.base_layer..u.range.base_layer + u.range.layer_count {
                for mip in u.range.base_mip..u.range.base_mip + u.range.mip_count {
                    let sub = (layer * mips + mip) as usize;
                    let n = need_of(u.access);
                    let found = if many {
                        seen.get(&(u.resource, sub)).copied()
                    } else {
                        needs
                            .iter()
                            .position(|(r, s, _)| *r == u.resource && *s == sub)
                    };
                    match found.map(|i| &mut needs[i]) {
                        Some((_, _, m)) => {
                            m.stage |= n.stage;
                            m.access |= n.access;
                            m.reads |= n.reads;
                            m.writes |= n.writes;
                        }
                        None => {
                            if many {
                                seen.insert((u.resource, sub), needs.len());
                            }
                            needs.push((u.resource, sub, n));
                        }
                    }
                }
            }
        }
        for &(r, sub, n) in &needs {
            check_use(&mut states[r][sub], &n, By::Pass(pos), dims[r].2)
                .map_err(|why| unsynchronized(desc, plan, (r, sub), Where::In(pos), why))?;
        }
    }
    batch(
        desc,
        plan,
        dims,
        states,
        &plan.final_barriers,
        Where::AfterLast,
        chains,
    )?;
    // What the frame's end needs of each resource.
    for (r, res) in desc.resources.iter().enumerate() {
        if plan.lifetimes[r].is_none() {
            continue;
        }
        let end = match (res.output, res.origin) {
            (Some(Output::Readback), _) => Some(ResourceState {
                layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                stage: Stages::COPY,
                access: Accesses::TRANSFER_READ,
            }),
            (Some(Output::Present), _) => Some(ResourceState {
                layout: vk::ImageLayout::PRESENT_SRC_KHR,
                stage: Stages::NONE,
                access: Accesses::NONE,
            }),
            (Some(Output::Export(s)), _) => s,
            (None, Origin::Imported(s)) if dims[r].2 && s.layout == vk::ImageLayout::UNDEFINED => {
                None
            }
            (None, Origin::Imported(s)) => Some(s),
            (_, Origin::History(pair, _)) => Some(plan.history_states[pair]),
            (None, Origin::Transient) => None,
        };
        let Some(end) = end else { continue };
        let is_image = dims[r].2;
        for (sub, s) in states[r].iter_mut().enumerate() {
            let fail = |why| unsynchronized(desc, plan, (r, sub), Where::End, why);
            if is_image && s.layout != end.layout {
                return Err(fail(format!(
                    "it ends the frame in {:?}, not {:?}",
                    s.layout, end.layout
                )));
            }
            if let Some(w) = s.write.as_ref().filter(|w| !w.available) {
                return Err(fail(format!(
                    "the write by {} is not made available by the frame's end",
                    by(w.by)
                )));
            }
            let reads = end.access & !WRITE_BITS;
            // Last frame's history image is written next frame (the replay
            // of that frame checks it), not read.
            let read_next = !matches!(res.origin, Origin::History(_, HistoryRole::Previous));
            if read_next && end.stage != Stages::NONE && reads != Accesses::NONE {
                // What reads it next (a readback's copy, the next frame)
                // relies on this.
                let n = Need {
                    stage: end.stage,
                    access: reads,
                    layout: end.layout,
                    reads: true,
                    writes: false,
                };
                check_use(&mut s.clone(), &n, By::Start, is_image).map_err(fail)?;
            }
        }
    }
    Ok(())
}

fn inherit_write(sub: &mut Sub, w: &Write) {
    match &mut sub.write {
        None => sub.write = Some(w.clone()),
        Some(mine) => {
            // Two pending writes: keep what both guarantee.
            mine.chain &= w.chain;
            mine.available &= w.available;
            mine.visible.retain(|v| w.visible.contains(v));
            mine.stage |= w.stage;
            mine.access |= w.access;
        }
    }
}

/// One `vkCmdPipelineBarrier2`: each barrier on its own resource, and,
/// with [`Chains::Every`], its execution dependency on every other
/// resource's pending accesses (judged by their order before the batch).
fn batch(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    barriers: &[Barrier],
    at: Where,
    chains: Chains,
) -> Result<()> {
    let before = (chains == Chains::Every).then(|| states.to_vec());
    for b in barriers {
        barrier_on(desc, plan, dims, states, b, at)?;
    }
    let Some(before) = before else {
        return Ok(());
    };
    for b in barriers {
        let second = second_scope(b.dst_stage);
        for (r, subs) in states.iter_mut().enumerate() {
            if r == b.resource {
                continue;
            }
            for (sub, old) in subs.iter_mut().zip(&before[r]) {
                if let (Some(w), Some(o)) = (&mut sub.write, &old.write) {
                    if w.by == o.by && in_first_scope(b, o.stage, o.chain) {
                        w.chain |= second;
                    }
                }
                for read in &mut sub.reads {
                    if let Some(o) = old.reads.iter().find(|o| o.by == read.by) {
                        if in_first_scope(b, o.stage, o.chain) {
                            read.chain |= second;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

fn barrier_on(
    desc: &GraphDesc,
    plan: &Plan,
    dims: &[(u32, u32, bool)],
    states: &mut [Vec<Sub>],
    b: &Barrier,
    at: Where,
) -> Result<()> {
    let (mips, _, is_image) = dims[b.resource];
    for layer in b.range.base_layer..b.range.base_layer + b.range.layer_count {
        for mip in b.range.base_mip..b.range.base_mip + b.range.mip_count {
            let sub = (layer * mips + mip) as usize;
            let Some(s) = states[b.resource].get_mut(sub) else {
                continue;
            };
            apply_barrier(s, b, is_image)
                .map_err(|why| unsynchronized(desc, plan, (b.resource, sub), at, why))?;
        }
    }
    Ok(())
}

fn need_of(a: Access) -> Need {
    Need {
        stage: a.stage(),
        access: a.access(),
        layout: a.layout(),
        reads: a.reads(),
        writes: a.writes(),
    }
}

impl Plan {
    /// Proves the plan's barriers cover every hazard of `desc` (the graph
    /// it was compiled from): read after write, write after read, write
    /// after write, layout changes, aliasing handovers, and history images
    /// across the frame boundary; the first uncovered one is a
    /// [`GraphError::Unsynchronized`]. Runs after every compile in debug
    /// builds and under [`ContextDesc::strict`](crate::ContextDesc#structfield.strict).
    pub fn verify(&self, desc: &GraphDesc) -> Result<()> {
        verify(desc, self)
    }
}

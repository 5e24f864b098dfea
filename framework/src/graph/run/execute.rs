//! Executing compiled plans: physical resources (transients aliased into
//! memory blocks, reused across frames of the same shape), one command
//! buffer a frame with each pass's barriers batched, dynamic rendering for
//! graphics passes, debug labels, frames in flight, readback.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use crate::commands::{CommandCounts, Recorder};
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::graph::compile::plan::Plan;
use crate::graph::compile::queues::{Lane, Submission};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{HistoryRole, Origin};
use crate::graph::declare::desc::{PassKind, ResourceId, ResourceKind};
use crate::graph::declare::pass_context::{FrameOutput, PassContext, Physical, Target};
use crate::graph::run::descriptor_cache::DescriptorCache;
use crate::graph::run::draw_list::{arena_bytes, Compiler, DrawList};
use crate::graph::run::frame_slot::{submit_frame, wait_slot, FrameSlot, PresentSync};
use crate::graph::run::history::{self, HistoryImages};
use crate::graph::run::parallel::chunks_of;
use crate::graph::run::profile::SlotProfile;
use crate::graph::run::readback::readback_buffers;
use crate::graph::run::record::{
    attachment_formats, prepare_pipelines, record_barriers, record_graphics, render_extent,
};
use crate::graph::run::transients::{allocate, Owned, Transients};
use crate::lru::Lru;
use crate::memory::{Buffer, BufferDesc, MemoryLocation};
use crate::pipeline::PipelineCache;

/// Plans a runner keeps unless told otherwise.
pub const DEFAULT_PLAN_LIMIT: usize = 64;

/// The most threads a runner records on.
pub const MAX_RECORDING_THREADS: usize = 8;

/// Declared draws a frame needs before its recording is split over
/// threads: below it, starting threads costs more than it saves.
pub const PARALLEL_DRAWS: usize = 2048;

/// The cores of this machine, at most [`MAX_RECORDING_THREADS`].
pub(in crate::graph) fn default_recording_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, MAX_RECORDING_THREADS)
}

/// Compiles graphs (cached by shape) and executes them, with `frames`
/// frames in flight. A graph borrows its resources for one
/// [`run`](GraphRunner::run) only, so one runner can live as long as the
/// application: a frame may still run on the device when `run` returns,
/// and a resource it uses that is dropped (or written with
/// [`Buffer::write`](crate::Buffer::write)) meanwhile first waits for it.
/// A frame with `Readback` outputs is waited for.
pub struct GraphRunner {
    pub(in crate::graph) ctx: Context,
    pub(in crate::graph) shared: Arc<Shared>,
    pub(in crate::graph) slots: Vec<FrameSlot>,
    pub(in crate::graph) frame: u64,
    pub(in crate::graph) plans: Lru<u64, Arc<Plan>>,
    pub(in crate::graph) plan_hits: u64,
    pub(in crate::graph) plan_misses: u64,
    pub(in crate::graph) pipelines: PipelineCache,
    /// A swapchain frame was acquired and not yet presented.
    pub(in crate::graph) outstanding: bool,
    /// Whether frames time their passes.
    pub(in crate::graph) profiling: bool,
    /// Descriptor sets that persist across frames.
    pub(in crate::graph) descriptors: DescriptorCache,
    /// The last frame's compiled draws (kept for their capacity).
    pub(in crate::graph) draw_list: DrawList,
    /// What the last frame recorded.
    pub(in crate::graph) counts: CommandCounts,
    /// Uniform arena buffers allocated so far, and the bytes the last frame
    /// wrote into its arena.
    pub(in crate::graph) arena_stats: (u64, u64),
    /// Threads that record declared draws (1: the calling thread alone).
    pub(in crate::graph) recording_threads: usize,
    /// How long the last frame spent compiling its declared draws, and
    /// recording its commands.
    pub(in crate::graph) compile_time: std::time::Duration,
    pub(in crate::graph) recording_time: std::time::Duration,
    /// History images by name.
    pub(in crate::graph) histories: HashMap<String, HistoryImages>,
    /// How plans order independent passes.
    pub(in crate::graph) order: crate::graph::compile::order::Order,
    /// Shapes this runner has run a frame of.
    pub(in crate::graph) warm: std::collections::HashSet<u64>,
    /// Whether compute passes that ask for it run on an async lane.
    pub(in crate::graph) async_lane: bool,
    /// The main and async lanes' timeline semaphores (made with the first
    /// frame of two lanes), and the last value each was signalled to.
    pub(in crate::graph) timelines: Option<[vk::Semaphore; 2]>,
    pub(in crate::graph) timeline_values: [u64; 2],
}

impl std::fmt::Debug for GraphRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraphRunner")
            .field("frames_in_flight", &self.slots.len())
            .field("frame", &self.frame)
            .field("cached_plans", &self.plans.len())
            .finish()
    }
}

impl GraphRunner {
    /// Compiles (cached by shape) and executes `graph` as one frame.
    pub fn run<'a>(&mut self, graph: RenderGraph<'a>) -> Result<FrameOutput> {
        self.run_edited(graph, |_| {}, None)
    }

    /// Like [`GraphRunner::run`], with the plan changed by `edit` first
    /// (tests remove barriers to prove the validator notices).
    #[cfg(feature = "testing")]
    pub fn run_with_plan_edit<'a>(
        &mut self,
        graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
    ) -> Result<FrameOutput> {
        self.run_edited(graph, edit, None)
    }

    pub(in crate::graph) fn run_edited<'a>(
        &mut self,
        graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
        present: Option<PresentSync>,
    ) -> Result<FrameOutput> {
        let mark = self.shared.strict_mark();
        let out = self.run_frame(graph, edit, present)?;
        self.shared.strict_check(mark, "a graph frame")?;
        Ok(out)
    }

    fn run_frame<'a>(
        &mut self,
        mut graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
        present: Option<PresentSync>,
    ) -> Result<FrameOutput> {
        graph.finish_declaration()?;
        let shape = self.shape_of(&graph.desc);
        let mut plan = self.plan_of_shape(&graph.desc, shape)?;
        // The first frame of a shape is a warm-up (pass times marked so).
        // Bounded: a program of ever new shapes forgets them.
        if self.warm.len() >= 4096 {
            self.warm.clear();
        }
        let new_plan = self.warm.insert(shape);
        {
            let mut edited = (*plan).clone();
            edit(&mut edited);
            if edited != *plan {
                plan = Arc::new(edited);
            }
        }
        let device = self.shared.device().clone();
        if history::stale(&self.histories, &graph.desc) {
            // Frames in flight may still use the images being replaced.
            self.wait_idle()?;
        }
        history::ensure(&self.ctx, &mut self.histories, &graph.desc)?;
        if plan.submissions.len() > 1 {
            self.timelines(&device)?;
        }
        let index = self.next_slot();
        self.frame += 1;
        let ctx = self.ctx.clone();
        let shared = self.shared.clone();
        let in_flight = self.slots.len() as u64;
        let slot = &mut self.slots[index];
        wait_slot(&device, slot)?;
        slot.workers.reset(&device)?;
        slot.readbacks.clear();
        let submissions: &[Submission] = &plan.submissions;

        // SAFETY: the slot's fence was waited for, so its pools are idle.
        unsafe { device.reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty()) }
            .vk("vkResetCommandPool")?;
        let lane_families = plan.queues.async_family.map(|f| (shared.queue_family, f));
        let cmds = slot.command_buffers(&device, submissions, lane_families)?;

        if slot.transients.as_ref().map(|t| t.shape) != Some(shape) {
            // The old shape's transients go first, so their memory is free.
            slot.transients = None;
        }
        let transients: &Transients = match &mut slot.transients {
            Some(t) => t,
            empty => empty.insert(allocate(&ctx, &graph.desc, &plan, shape)?),
        };
        let desc = &graph.desc;
        let readbacks = readback_buffers(&ctx, desc, &plan)?;
        let histories = &self.histories;
        let history_image = |pair: usize, role: HistoryRole| {
            let (current, previous) = histories[&desc.histories[pair].name].pair();
            match role {
                HistoryRole::Current => Physical::Image(current),
                HistoryRole::Previous => Physical::Image(previous),
            }
        };
        // Empty without histories: PassContext reads a missing entry as
        // valid, so most frames allocate nothing here.
        let history_valid: Vec<bool> = if desc.histories.is_empty() {
            Vec::new()
        } else {
            desc.resources
                .iter()
                .map(|res| match res.origin {
                    Origin::History(pair, HistoryRole::Previous) => {
                        histories[&desc.histories[pair].name].valid
                    }
                    _ => true,
                })
                .collect()
        };
        let physical: Vec<Physical<'_>> = (0..desc.resources.len())
            .map(|r| {
                let origin = desc.resources[r].origin;
                match (origin, &graph.imported[r], &transients.resources[r]) {
                    (Origin::History(pair, role), _, _) => history_image(pair, role),
                    (_, Some(Imported::Image(i)), _) => Physical::Image(i),
                    (_, Some(Imported::Buffer(b)), _) => Physical::Buffer(b),
                    (_, Some(Imported::Swapchain(i)), _) => Physical::Image(i),
                    (_, None, Some(Owned::Image(i))) => Physical::Image(i),
                    (_, None, Some(Owned::Buffer(b))) => Physical::Buffer(b),
                    (_, None, None) => Physical::Unused,
                }
            })
            .collect();

        let recording_started = std::time::Instant::now();
        let mut records = std::mem::take(&mut graph.records);
        let draws = std::mem::take(&mut graph.draws);
        let dispatches = std::mem::take(&mut graph.dispatches);
        let pipelines = &self.pipelines;
        // The frame's new pipelines, created together before recording. A
        // failure here creates none; each draw then builds its own and
        // reports its error with its pass.
        let format_of = |r: ResourceId| match (physical[r], &desc.resources[r].kind) {
            (Physical::Image(img), ResourceKind::Image(info)) => Some((img.format(), info.samples)),
            _ => None,
        };
        {
            let passes: Vec<_> = plan.order.iter().map(|&p| &desc.passes[p]).collect();
            let pass_draws: Vec<&[crate::graph::declare::draw::Draw<'_>]> =
                plan.order.iter().map(|&p| draws[p].as_slice()).collect();
            let _ = prepare_pipelines(pipelines, &passes, &pass_draws, &format_of);
        }
        // Declared draws compiled into plain commands, their uniform data
        // into the slot's arena.
        self.descriptors.evict(self.frame, in_flight);
        let align = shared
            .info
            .limits
            .min_uniform_buffer_offset_alignment
            .max(16);
        let need = arena_bytes(draws.iter().flatten(), align);
        if need > 0 && slot.arena.as_ref().is_none_or(|a| a.size() < need) {
            slot.arena = None;
            slot.arena = Some(Buffer::new(
                &ctx,
                &BufferDesc {
                    name: "uniform arena",
                    size: need.next_power_of_two().max(64 * 1024),
                    usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                    location: MemoryLocation::CpuToGpu,
                },
            )?);
            self.arena_stats.0 += 1;
        }
        // The slot's list (emptied by the wait above) keeps its capacity.
        let mut used = std::mem::take(&mut slot.pipelines);
        let mut list = std::mem::take(&mut self.draw_list);
        list.cmds.clear();
        list.push.clear();
        list.uniform.clear();
        let mut ranges = vec![0..0; plan.order.len()];
        let compiled = (|| -> Result<()> {
            let mut compiler = Compiler {
                ctx: &ctx,
                cache: pipelines,
                descriptors: &mut self.descriptors,
                used: &mut used,
                frame: self.frame,
                physical: &physical,
                graph: graph.id,
                arena: slot.arena.as_ref(),
                align,
                list: &mut list,
                keys: Vec::new(),
            };
            for (i, &p) in plan.order.iter().enumerate() {
                if draws[p].is_empty() {
                    continue;
                }
                let pass = &desc.passes[p];
                let (colors, depth, samples) = attachment_formats(pass, &format_of);
                ranges[i] = compiler
                    .compile_pass(
                        pass,
                        &graph.pass_bindings[p],
                        &draws[p],
                        (&colors, depth, samples),
                        graph.in_order[p],
                    )
                    .map_err(|e| in_pass(e, &pass.name))?;
            }
            if let (Some(arena), false) = (&slot.arena, list.uniform.is_empty()) {
                arena.update(0, &list.uniform)?;
            }
            Ok(())
        })();
        self.arena_stats.1 = list.uniform.len() as u64;
        if let Err(e) = compiled {
            slot.pipelines = used;
            self.draw_list = list;
            return Err(e);
        }
        let compiled_at = std::time::Instant::now();
        self.compile_time = compiled_at - recording_started;
        // Enough draws: the passes without a record closure are recorded
        // on the recording threads, into secondary command buffers.
        let mut secondaries: Vec<Vec<vk::CommandBuffer>> = vec![Vec::new(); plan.order.len()];
        let mut worker_counts = CommandCounts::default();
        let threads = self.recording_threads;
        if threads > 1 && list.cmds.len() >= PARALLEL_DRAWS {
            let mut chunks = Vec::new();
            for (i, &p) in plan.order.iter().enumerate() {
                let pass = &desc.passes[p];
                if ranges[i].is_empty() || records[p].is_some() {
                    continue;
                }
                let Some(extent) = render_extent(pass, &physical) else {
                    continue;
                };
                let (colors, depth, samples) = attachment_formats(pass, &format_of);
                chunks_of(
                    i,
                    ranges[i].clone(),
                    (&colors, depth, samples),
                    extent,
                    &mut chunks,
                );
            }
            if !chunks.is_empty() {
                let recorded =
                    slot.workers
                        .record(&device, shared.queue_family, &list, &chunks, threads);
                let (buffers, counts) = match recorded {
                    Ok(r) => r,
                    Err(e) => {
                        slot.pipelines = used;
                        self.draw_list = list;
                        return Err(e);
                    }
                };
                for (c, b) in chunks.iter().zip(buffers) {
                    secondaries[c.pass].push(b);
                }
                worker_counts = counts;
            }
        }

        if self.profiling {
            let passes = plan.order.len();
            if !slot.profile.as_ref().is_some_and(|p| p.fits(passes)) {
                if let Some(old) = slot.profile.take() {
                    old.destroy(&device);
                }
                slot.profile = Some(SlotProfile::new(
                    &device,
                    passes,
                    shared.info.limits.timestamp_period,
                    shared.info.timestamp_bits,
                )?);
            }
        }
        let profiling = self.profiling;
        // Only a profiled frame names its passes (not a per-frame cost).
        let mut profile_names: Vec<String> = if profiling {
            plan.order
                .iter()
                .map(|&p| desc.passes[p].name.clone())
                .collect()
        } else {
            Vec::new()
        };
        let first_main = submissions.iter().position(|s| s.lane == Lane::Main);
        let last_main = submissions.iter().rposition(|s| s.lane == Lane::Main);
        let mut retained: Vec<vk::DescriptorPool> = Vec::new();
        let descriptors = &mut self.descriptors;
        let frame_number = self.frame;
        let mut counts = CommandCounts::default();
        let mut begun: Vec<vk::CommandBuffer> = Vec::new();
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let recorded = (|| -> Result<()> {
            for (si, sub) in submissions.iter().enumerate() {
                let cmd = cmds[si];
                // SAFETY: the buffer was reset with its pool.
                unsafe { device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
                begun.push(cmd);
                if si == 0 && profiling {
                    if let Some(profile) = &mut slot.profile {
                        let host_reset = shared
                            .info
                            .features
                            .contains(crate::Feature::HostQueryReset);
                        profile.begin(
                            &device,
                            (host_reset, cmd),
                            (frame_number, new_plan),
                            std::mem::take(&mut profile_names),
                        );
                    }
                }
                let profile = if profiling {
                    slot.profile.as_ref()
                } else {
                    None
                };
                let mut rec = Recorder::new(&shared, cmd);
                if Some(si) == first_main {
                    history::record_prologue(&mut rec, histories, desc, &plan.history_states);
                    record_barriers(&mut rec, &plan.start_releases, &physical, desc)?;
                }
                for i in sub.passes.clone() {
                    let p = plan.order[i];
                    let pass = &desc.passes[p];
                    rec.begin_label(&pass.name);
                    record_barriers(&mut rec, &plan.barriers[i], &physical, desc)?;
                    if let Some(profile) = profile {
                        profile.stamp(&device, cmd, i, false);
                    }
                    let record = records[p].take();
                    let result = match pass.kind {
                        PassKind::Graphics => record_graphics(
                            &mut rec,
                            graph.id,
                            pass,
                            &physical,
                            &history_valid,
                            desc,
                            record,
                            &mut retained,
                            (&list, &list.cmds[ranges[i].clone()]),
                            &secondaries[i],
                        ),
                        _ => (|| {
                            for d in &dispatches[p] {
                                d.record(
                                    &ctx,
                                    &mut rec,
                                    &pass.name,
                                    &physical,
                                    graph.id,
                                    (&mut *descriptors, frame_number),
                                )?;
                            }
                            match record {
                                Some(f) => {
                                    let mut cx = PassContext {
                                        graph: graph.id,
                                        name: &pass.name,
                                        physical: &physical,
                                        history_valid: &history_valid,
                                        declared: &pass.uses,
                                        resources: &desc.resources,
                                        target: Target::Commands(&mut rec),
                                        retained: &mut retained,
                                    };
                                    f(&mut cx)
                                }
                                None => Ok(()),
                            }
                        })(),
                    };
                    if let Some(profile) = profile {
                        profile.stamp(&device, cmd, i, true);
                    }
                    rec.end_label();
                    result.map_err(|e| in_pass(e, &pass.name))?;
                    if let Some(releases) = plan.releases.get(i) {
                        record_barriers(&mut rec, releases, &physical, desc)?;
                    }
                }
                if Some(si) == last_main {
                    record_barriers(&mut rec, &plan.final_barriers, &physical, desc)?;
                    for (r, buffer) in &readbacks {
                        match physical[*r] {
                            Physical::Image(img) => rec.copy_image_to_buffer(img, buffer),
                            Physical::Buffer(b) => rec.copy_buffer(b, buffer)?,
                            Physical::Unused => {}
                        }
                    }
                    if !readbacks.is_empty() {
                        let to_host = [vk::MemoryBarrier2::default()
                            .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
                            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
                        rec.pipeline_barrier(&[], &[], &to_host);
                    }
                }
                rec.finish();
                counts += rec.counts();
            }
            Ok(())
        })();
        counts += worker_counts;
        self.counts = counts;
        self.recording_time = compiled_at.elapsed();
        drop(draws);
        self.draw_list = list;
        // Whatever happens below, the slot frees these after its next wait
        // (or when the runner is dropped).
        slot.retained.append(&mut retained);
        let mut ended = Ok(());
        for &cmd in &begun {
            // SAFETY: recording is over (also after an error, to reset
            // later).
            let e = unsafe { device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer");
            ended = ended.and(e);
        }
        recorded?;
        ended?;
        shared.submit_fault("vkQueueSubmit2")?;
        submit_frame(
            &shared,
            (submissions, &cmds),
            present.as_ref(),
            self.timelines.map(|t| (t, &mut self.timeline_values)),
            slot.fence,
        )?;
        slot.pending = true;
        history::advance(&mut self.histories, desc, &plan.history_states);
        slot.pipelines = used;
        slot.held = graph
            .imported
            .iter()
            .filter_map(|i| match i {
                Some(Imported::Swapchain(image)) => Some(image.clone()),
                _ => None,
            })
            .collect();
        let mut output = FrameOutput {
            graph: graph.id,
            data: HashMap::new(),
        };
        if !readbacks.is_empty() {
            wait_slot(&device, slot)?;
            for (r, buffer) in &readbacks {
                output
                    .data
                    .insert(*r, (desc.resources[*r].kind, buffer.read()?));
            }
        }
        slot.readbacks = readbacks;
        Ok(output)
    }
}

/// Graph errors name their pass already; anything else keeps its kind and
/// gains the pass.
fn in_pass(e: Error, pass: &str) -> Error {
    match e {
        Error::Graph(_) | Error::InPass { .. } => e,
        other => Error::InPass {
            pass: pass.to_string(),
            source: Box::new(other),
        },
    }
}

pub(crate) use crate::graph::declare::pass_context::Imported;

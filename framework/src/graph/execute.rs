//! Executing compiled plans: physical resources (transients aliased into
//! memory blocks, reused across frames of the same shape), one command
//! buffer a frame with each pass's barriers batched, dynamic rendering for
//! graphics passes, debug labels, frames in flight, readback.

use std::collections::HashMap;
use std::marker::PhantomData;
use std::sync::Arc;

use ash::vk;

use super::builder::RenderGraph;
use super::declare::{GraphDesc, Output, PassKind, ResourceId, ResourceKind};
use super::declare::{HistoryRole, Origin};
use super::descriptor_cache::DescriptorCache;
use super::draw_list::{arena_bytes, Compiler, DrawList};
use super::frame_slot::{submit_frame, wait_slot, FrameSlot, PresentSync};
use super::parallel::chunks_of;
use super::pass_context::{FrameOutput, PassContext, Physical, Target};
use super::plan::{compile_with, shape_hash, Plan};
use super::profile::SlotProfile;
use super::queues::{Lane, Submission};
use super::record::{
    attachment_formats, prepare_pipelines, record_barriers, record_graphics, render_extent,
};
use super::runner_history::{self, HistoryImages};
use super::transients::{allocate, requirements, Owned, Transients};
use crate::commands::{CommandCounts, Recorder};
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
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
fn default_recording_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, MAX_RECORDING_THREADS)
}

/// Compiles graphs (cached by shape) and executes them, with `frames`
/// frames in flight. Resources the graphs borrow (`'a`) outlive the runner,
/// so a frame may still run on the device when `run` returns; a frame with
/// `Readback` outputs is waited for.
pub struct GraphRunner<'a> {
    pub(super) ctx: Context,
    pub(super) shared: Arc<Shared>,
    pub(super) slots: Vec<FrameSlot>,
    pub(super) frame: u64,
    pub(super) plans: Lru<u64, Arc<Plan>>,
    pub(super) plan_hits: u64,
    pub(super) plan_misses: u64,
    pub(super) pipelines: PipelineCache,
    /// A swapchain frame was acquired and not yet presented.
    pub(super) outstanding: bool,
    /// Whether frames time their passes.
    pub(super) profiling: bool,
    /// Descriptor sets that persist across frames.
    pub(super) descriptors: DescriptorCache,
    /// The last frame's compiled draws (kept for their capacity).
    pub(super) draw_list: DrawList,
    /// What the last frame recorded.
    pub(super) counts: CommandCounts,
    /// Uniform arena buffers allocated so far, and the bytes the last frame
    /// wrote into its arena.
    pub(super) arena_stats: (u64, u64),
    /// Threads that record declared draws (1: the calling thread alone).
    pub(super) recording_threads: usize,
    /// How long the last frame spent compiling its declared draws, and
    /// recording its commands.
    pub(super) compile_time: std::time::Duration,
    pub(super) recording_time: std::time::Duration,
    /// History images by name.
    pub(super) histories: HashMap<String, HistoryImages>,
    /// How plans order independent passes.
    pub(super) order: super::order::Order,
    /// Whether compute passes that ask for it run on an async lane.
    pub(super) async_lane: bool,
    /// The main and async lanes' timeline semaphores (made with the first
    /// frame of two lanes), and the last value each was signalled to.
    pub(super) timelines: Option<[vk::Semaphore; 2]>,
    pub(super) timeline_values: [u64; 2],
    pub(super) _borrows: PhantomData<&'a ()>,
}

impl std::fmt::Debug for GraphRunner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraphRunner")
            .field("frames_in_flight", &self.slots.len())
            .field("frame", &self.frame)
            .field("cached_plans", &self.plans.len())
            .finish()
    }
}

impl<'a> GraphRunner<'a> {
    /// A runner with two frames in flight.
    pub fn new(ctx: &Context) -> Result<Self> {
        Self::with_frames(ctx, 2)
    }

    /// A runner with `frames` (at least 1) frames in flight.
    pub fn with_frames(ctx: &Context, frames: usize) -> Result<Self> {
        let mut runner = GraphRunner {
            ctx: ctx.clone(),
            shared: ctx.shared.clone(),
            slots: Vec::new(),
            frame: 0,
            plans: Lru::new(DEFAULT_PLAN_LIMIT),
            plan_hits: 0,
            plan_misses: 0,
            pipelines: PipelineCache::new(ctx)?,
            outstanding: false,
            profiling: false,
            descriptors: DescriptorCache::new(ctx.shared.device()),
            draw_list: DrawList::default(),
            counts: CommandCounts::default(),
            arena_stats: (0, 0),
            recording_threads: default_recording_threads(),
            compile_time: std::time::Duration::ZERO,
            recording_time: std::time::Duration::ZERO,
            histories: HashMap::new(),
            order: super::order::Order::Declaration,
            async_lane: ctx.shared.async_queue.is_some(),
            timelines: None,
            timeline_values: [0, 0],
            _borrows: PhantomData,
        };
        let device = runner.shared.device().clone();
        for _ in 0..frames.max(1) {
            runner
                .slots
                .push(FrameSlot::new(&device, runner.shared.queue_family)?);
        }
        Ok(runner)
    }

    /// Waits until the frame that last ran in [`GraphRunner::next_slot`] has
    /// finished, so its per-frame buffers may be updated (acquire does this
    /// too).
    pub fn wait_next_slot(&mut self) -> Result<()> {
        let device = self.shared.device().clone();
        let index = self.next_slot();
        wait_slot(&device, &mut self.slots[index])
    }

    /// Compiles `graph` (or reuses the plan of a graph of the same shape)
    /// and returns the plan without running it.
    pub fn plan(&mut self, graph: &mut RenderGraph<'a>) -> Result<Arc<Plan>> {
        graph.finish_declaration()?;
        self.plan_for(&graph.desc)
    }

    fn plan_for(&mut self, desc: &GraphDesc) -> Result<Arc<Plan>> {
        self.plan_of_shape(desc, self.shape_of(desc))
    }

    /// The key of a graph's plan and transients: its shape, and the order
    /// setting it was compiled under.
    fn shape_of(&self, desc: &GraphDesc) -> u64 {
        let shape = match self.order {
            super::order::Order::Declaration => shape_hash(desc),
            super::order::Order::MemorySaving => shape_hash(desc).rotate_left(1) ^ 0x9e37_79b9,
        };
        if self.async_lane {
            shape.rotate_left(7) ^ 0x85eb_ca6b
        } else {
            shape
        }
    }

    /// The queues plans are compiled for: the async lane on the context's
    /// dedicated compute family, or as a second submission to the main
    /// queue where it has none.
    pub(super) fn queues(&self) -> super::queues::Queues {
        let main_family = self.shared.queue_family;
        super::queues::Queues {
            main_family,
            async_family: self.async_lane.then(|| {
                self.shared
                    .async_queue
                    .as_ref()
                    .map_or(main_family, |q| q.family)
            }),
        }
    }

    /// The lanes' timeline semaphores, made on first use.
    fn timelines(&mut self, device: &ash::Device) -> Result<[vk::Semaphore; 2]> {
        if let Some(t) = self.timelines {
            return Ok(t);
        }
        let mut made = [vk::Semaphore::null(); 2];
        for m in &mut made {
            let mut kind = vk::SemaphoreTypeCreateInfo::default()
                .semaphore_type(vk::SemaphoreType::TIMELINE)
                .initial_value(0);
            let info = vk::SemaphoreCreateInfo::default().push_next(&mut kind);
            // SAFETY: a valid create info; timelineSemaphore is enabled on
            // every context.
            match unsafe { device.create_semaphore(&info, None) } {
                Ok(s) => *m = s,
                Err(e) => {
                    for s in made.iter().filter(|s| **s != vk::Semaphore::null()) {
                        // SAFETY: made just now, never used.
                        unsafe { device.destroy_semaphore(*s, None) };
                    }
                    return Err(e).vk("vkCreateSemaphore");
                }
            }
        }
        self.timelines = Some(made);
        Ok(made)
    }

    fn plan_of_shape(&mut self, desc: &GraphDesc, shape: u64) -> Result<Arc<Plan>> {
        if let Some(p) = self.plans.get(&shape) {
            self.plan_hits += 1;
            return Ok(p.clone());
        }
        self.plan_misses += 1;
        super::transients::check_samples(&self.shared.info.limits, desc)?;
        let device = self.shared.device();
        let need = |r: ResourceId| requirements(device, desc, r);
        let options = super::plan::CompileOptions {
            order: self.order,
            queues: self.queues(),
        };
        let plan = Arc::new(compile_with(desc, &need, options)?);
        if self.shared.strict && !cfg!(debug_assertions) {
            // Debug builds verified it in compile_with already.
            plan.verify(desc)?;
        }
        self.plans.insert(shape, plan.clone());
        Ok(plan)
    }

    /// Compiles `graph`'s plan (or finds it) and creates, in one
    /// `vkCreateGraphicsPipelines` call, every pipeline its declared draws
    /// need that the cache does not hold: what the first frame would
    /// otherwise do while recording. Returns how many were created; the
    /// graph can then be run.
    pub fn prepare(&mut self, graph: &mut RenderGraph<'a>) -> Result<usize> {
        graph.finish_declaration()?;
        let plan = self.plan_for(&graph.desc)?;
        let desc = &graph.desc;
        let passes: Vec<_> = plan.order.iter().map(|&p| &desc.passes[p]).collect();
        let pass_draws: Vec<&[super::draw::Draw<'_>]> = plan
            .order
            .iter()
            .map(|&p| graph.draws[p].as_slice())
            .collect();
        let format_of = |r: ResourceId| match desc.resources[r].kind {
            ResourceKind::Image(info) => Some((info.format, info.samples)),
            ResourceKind::Buffer(_) => None,
        };
        prepare_pipelines(&self.pipelines, &passes, &pass_draws, &format_of)
    }

    /// Waits until every frame in flight has finished.
    pub fn wait_idle(&mut self) -> Result<()> {
        let device = self.shared.device().clone();
        for slot in &mut self.slots {
            wait_slot(&device, slot)?;
        }
        Ok(())
    }

    /// Compiles (cached by shape) and executes `graph` as one frame.
    pub fn run(&mut self, graph: RenderGraph<'a>) -> Result<FrameOutput> {
        self.run_edited(graph, |_| {}, None)
    }

    /// Like [`GraphRunner::run`], with the plan changed by `edit` first
    /// (tests remove barriers to prove the validator notices).
    #[cfg(feature = "testing")]
    pub fn run_with_plan_edit(
        &mut self,
        graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
    ) -> Result<FrameOutput> {
        self.run_edited(graph, edit, None)
    }

    pub(super) fn run_edited(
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

    fn run_frame(
        &mut self,
        mut graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
        present: Option<PresentSync>,
    ) -> Result<FrameOutput> {
        graph.finish_declaration()?;
        let shape = self.shape_of(&graph.desc);
        let mut plan = self.plan_of_shape(&graph.desc, shape)?;
        {
            let mut edited = (*plan).clone();
            edit(&mut edited);
            if edited != *plan {
                plan = Arc::new(edited);
            }
        }
        let device = self.shared.device().clone();
        if runner_history::stale(&self.histories, &graph.desc) {
            // Frames in flight may still use the images being replaced.
            self.wait_idle()?;
        }
        runner_history::ensure(&self.ctx, &mut self.histories, &graph.desc)?;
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
        let single;
        let submissions: &[Submission] = if plan.submissions.is_empty() {
            single = [Submission {
                lane: Lane::Main,
                passes: 0..plan.order.len(),
                wait: None,
                value: 1,
            }];
            &single
        } else {
            &plan.submissions
        };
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
        // Readback buffers for this frame.
        let mut readbacks = Vec::new();
        for (r, res) in desc.resources.iter().enumerate() {
            if res.output != Some(Output::Readback) || plan.lifetimes[r].is_none() {
                continue;
            }
            let size = match res.kind {
                ResourceKind::Image(info) => {
                    info.width as u64
                        * info.height as u64
                        * crate::memory::texel_size(info.format).unwrap_or(4) as u64
                }
                ResourceKind::Buffer(size) => size,
            };
            let name = format!("{} (readback)", res.name);
            readbacks.push((
                r,
                Buffer::new(
                    &ctx,
                    &BufferDesc {
                        name: &name,
                        size,
                        usage: vk::BufferUsageFlags::TRANSFER_DST,
                        location: MemoryLocation::GpuToCpu,
                    },
                )?,
            ));
        }
        let histories = &self.histories;
        let history_image = |pair: usize, role: HistoryRole| {
            let (current, previous) = histories[&desc.histories[pair].name].pair();
            match role {
                HistoryRole::Current => Physical::Image(current),
                HistoryRole::Previous => Physical::Image(previous),
            }
        };
        let history_valid: Vec<bool> = desc
            .resources
            .iter()
            .map(|res| match res.origin {
                Origin::History(pair, HistoryRole::Previous) => {
                    histories[&desc.histories[pair].name].valid
                }
                _ => true,
            })
            .collect();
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
            let pass_draws: Vec<&[super::draw::Draw<'_>]> =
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
        let profile_names: Vec<String> = plan
            .order
            .iter()
            .map(|&p| desc.passes[p].name.clone())
            .collect();
        let profiling = self.profiling;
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
                        profile.begin(&device, cmd, frame_number, profile_names.clone());
                    }
                }
                let profile = if profiling {
                    slot.profile.as_ref()
                } else {
                    None
                };
                let mut rec = Recorder::new(&shared, cmd);
                if Some(si) == first_main {
                    runner_history::record_prologue(
                        &mut rec,
                        histories,
                        desc,
                        &plan.history_states,
                    );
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
        runner_history::advance(&mut self.histories, desc, &plan.history_states);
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

impl Drop for GraphRunner<'_> {
    fn drop(&mut self) {
        let device = self.shared.device().clone();
        let mut idle = true;
        for slot in &mut self.slots {
            if wait_slot(&device, slot).is_err() {
                idle = false;
                // SAFETY: idling the device makes freeing below valid even
                // when a fence wait failed.
                let _ = unsafe { device.device_wait_idle() };
            }
            slot.destroy(&device);
        }
        if !idle {
            // SAFETY: as above, nothing may be pending when the pools go.
            let _ = unsafe { device.device_wait_idle() };
        }
        self.descriptors.destroy();
        if let Some(timelines) = self.timelines.take() {
            for t in timelines {
                // SAFETY: every frame has finished (waited above).
                unsafe { device.destroy_semaphore(t, None) };
            }
        }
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

pub(crate) use super::pass_context::Imported;

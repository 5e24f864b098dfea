//! Executing compiled plans: physical resources (transients aliased into
//! memory blocks, reused across frames of the same shape), one command
//! buffer a frame with each pass's barriers batched, dynamic rendering for
//! graphics passes, debug labels, frames in flight, readback.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use crate::commands::CommandCounts;
use crate::context::{Context, Shared};
use crate::error::Result;
use crate::graph::compile::plan::Plan;
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::ResourceId;
use crate::graph::declare::pass_context::FrameOutput;
use crate::graph::run::descriptor_cache::DescriptorCache;
use crate::graph::run::draw_list::DrawList;
use crate::graph::run::frame;
use crate::graph::run::frame_slot::{FrameSlot, PresentSync};
use crate::graph::run::history::{self, HistoryImages};
use crate::graph::run::readback::readback_buffers;
use crate::graph::run::submissions;
use crate::lru::Lru;
use crate::pipeline::PipelineCache;

/// Plans a runner keeps unless told otherwise.
pub const DEFAULT_PLAN_LIMIT: usize = 64;

/// The most threads a runner records on.
pub const MAX_RECORDING_THREADS: usize = 8;

/// The recording threads a runner starts with: the cores of this machine
/// (at most [`MAX_RECORDING_THREADS`]), but 1 on a CPU device, whose
/// rasterizer runs on those same cores: on lavapipe (Mesa 25, 2 cores) a
/// second recording thread made every frame of 10,000 to 100,000 draws
/// over 8 passes slower, recording and frame alike.
pub(in crate::graph) fn default_recording_threads(device: vk::PhysicalDeviceType) -> usize {
    if device == vk::PhysicalDeviceType::CPU {
        return 1;
    }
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
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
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
    /// From `run` to the submission, on the calling thread.
    pub(in crate::graph) cpu_time: std::time::Duration,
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

    /// One frame, in its steps (each in `frame.rs`): the plan; its lanes
    /// and history images; the slot made ready; each resource's physical
    /// image or buffer; the frame's pipelines made ahead; its declared
    /// draws compiled; draws recorded on threads; the submissions recorded,
    /// ended and submitted; the histories advanced; the readbacks read.
    fn run_frame<'a>(
        &mut self,
        mut graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
        present: Option<PresentSync>,
    ) -> Result<FrameOutput> {
        let entered = std::time::Instant::now();
        let (plan, shape, new_plan) = self.frame_plan(&mut graph, edit)?;
        let device = self.shared.device().clone();
        self.prepare_histories_and_lanes(&device, &graph.desc, &plan)?;
        let index = self.next_slot();
        self.frame += 1;
        let ctx = self.ctx.clone();
        let shared = self.shared.clone();
        let in_flight = self.slots.len() as u64;
        let slot = &mut self.slots[index];
        let cmds = frame::begin_slot(&device, slot, &plan, shared.queue_family)?;
        let transients =
            frame::transients_for(&ctx, &mut slot.transients, &graph.desc, &plan, shape)?;
        let readbacks = readback_buffers(&ctx, &graph.desc, &plan)?;
        let histories = &self.histories;
        let history_valid = frame::history_validity(&graph.desc, histories);
        frame::write_uploads(
            &ctx,
            &mut slot.uploads,
            &mut graph.imported,
            &mut self.arena_stats.0,
        )?;
        let physical = frame::physical_resources(
            &graph.desc,
            &graph.imported,
            transients,
            &slot.uploads,
            histories,
        );

        let recording_started = std::time::Instant::now();
        let mut records = std::mem::take(&mut graph.records);
        let draws = std::mem::take(&mut graph.draws);
        let dispatches = std::mem::take(&mut graph.dispatches);
        let desc = &graph.desc;
        let format_of = |r: ResourceId| frame::format_of(&physical, desc, r);
        frame::pipelines_ahead(&self.pipelines, desc, &plan, &draws, &format_of);
        // Declared draws compiled into plain commands, their uniform data
        // into the slot's arena.
        self.descriptors.evict(self.frame, in_flight);
        let arena = (&mut slot.arena, &mut self.arena_stats.0);
        let align = frame::arena_for(&ctx, &shared.info, &draws, arena.0, arena.1)?;
        let rows = frame::rows_for(&ctx, &draws, &mut slot.rows, &mut self.arena_stats.0)?;
        // The slot's list (emptied by the wait above) keeps its capacity.
        let mut used = std::mem::take(&mut slot.pipelines);
        let mut list = std::mem::take(&mut self.draw_list);
        list.clear();
        let inputs = frame::DrawInputs {
            ctx: &ctx,
            cache: &self.pipelines,
            frame: self.frame,
            physical: &physical,
            graph: &graph,
            draws: &draws,
            plan: &plan,
            arena: slot.arena.as_ref(),
            align,
            rows,
            format_of: &format_of,
        };
        let prepared = frame::compile_and_split(
            &inputs,
            (&mut self.descriptors, &mut used, &mut list),
            (
                &device,
                &mut slot.workers,
                shared.queue_family,
                self.recording_threads,
            ),
            &records,
            (recording_started, &mut self.compile_time),
        );
        self.arena_stats.1 = list.uniform.len() as u64;
        let prepared = match prepared {
            Ok(r) => r,
            Err(e) => {
                slot.pipelines = used;
                self.draw_list = list;
                return Err(e);
            }
        };
        let profile = frame::profile_of(
            &device,
            (self.profiling, &mut slot.profile),
            (&plan, desc, new_plan),
            &shared.info,
        )?;
        let mut retained: Vec<vk::DescriptorPool> = Vec::new();
        let mut begun: Vec<vk::CommandBuffer> = Vec::new();
        let mut state = submissions::RecordingState {
            records: &mut records,
            retained: &mut retained,
            descriptors: &mut self.descriptors,
            profile,
            begun: &mut begun,
            counts: CommandCounts::default(),
        };
        let recording = submissions::FrameRecording {
            ctx: &ctx,
            shared: &shared,
            plan: &plan,
            graph: &graph,
            physical: &physical,
            history_valid: &history_valid,
            histories,
            dispatches: &dispatches,
            list: &list,
            ranges: &prepared.ranges,
            secondaries: &prepared.secondaries,
            readbacks: &readbacks,
            frame: self.frame,
        };
        let recorded = recording.record(&cmds, &mut state);
        (self.counts, self.recording_time) = (state.counts, prepared.compiled_at.elapsed());
        self.counts += prepared.counts;
        crate::graph::declare::draw_storage::give_back(draws);
        self.draw_list = list;
        // Whatever happens below, the slot frees these after its next wait
        // (or when the runner is dropped).
        slot.retained.append(&mut retained);
        submissions::end_buffers(&device, &begun, recorded)?;
        self.cpu_time = entered.elapsed();
        let timelines = self.timelines.map(|t| (t, &mut self.timeline_values));
        frame::submit(&shared, (&plan, &cmds), present.as_ref(), timelines, slot)?;
        history::advance(&mut self.histories, desc, &plan.history_states);
        slot.pipelines = used;
        slot.held = frame::swapchain_images(&graph.imported);
        frame::read_back(&device, slot, desc, graph.id, readbacks)
    }
}

#[cfg(feature = "window")]
pub(crate) use crate::graph::declare::pass_context::Imported;

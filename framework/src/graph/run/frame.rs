//! The steps of one frame, in the order
//! `GraphRunner::run_frame` takes
//! them: the plan (found or compiled, edited by tests), the lanes and
//! history images it needs, the frame slot made ready, each resource's
//! physical image or buffer, the frame's pipelines made ahead, its declared
//! draws compiled into plain commands, the draws recorded on threads, the
//! profiler's queries, the frame submitted (its recording is
//! `submissions.rs`), and the frame's output read back.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use ash::vk;

use crate::commands::CommandCounts;
use crate::context::{Context, DeviceInfo, Shared};
use crate::error::{Result, VkContext};
use crate::graph::compile::plan::Plan;
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{GraphDesc, HistoryRole, Origin};
use crate::graph::declare::desc::{ResourceId, ResourceKind};
use crate::graph::declare::draw::Draw;
use crate::graph::declare::pass_context::{FrameOutput, Imported, Physical, RecordFn};
use crate::graph::run::batch::{batch, sort_reorderable_runs};
use crate::graph::run::descriptor_cache::DescriptorCache;
use crate::graph::run::draw_inputs::arena_bytes;
use crate::graph::run::draw_list::{Compiler, DrawList};
use crate::graph::run::frame_slot::{submit_frame, wait_slot, FrameSlot, PresentSync};
use crate::graph::run::history::HistoryImages;
use crate::graph::run::parallel::chunks_of;
use crate::graph::run::parallel::Workers;
use crate::graph::run::parallel::{DRAWS_PER_THREAD, PARALLEL_DRAWS};
use crate::graph::run::profile::SlotProfile;
use crate::graph::run::record::in_pass;
use crate::graph::run::record::{attachment_formats, prepare_pipelines, render_extent};
use crate::graph::run::transients::{allocate, Owned, Transients};
use crate::memory::{Buffer, BufferDesc, MemoryLocation};
use crate::pipeline::{GraphicsPipeline, PipelineCache};

/// A resource's image format and sample count, for attachment formats.
pub(in crate::graph) type FormatOf<'f> = dyn Fn(ResourceId) -> Option<(vk::Format, u32)> + 'f;

/// Makes `slot` ready for a new frame: waits for its last one, resets its
/// pools and readbacks, and returns a command buffer per submission.
pub(in crate::graph) fn begin_slot(
    device: &ash::Device,
    slot: &mut FrameSlot,
    plan: &Plan,
    main_family: u32,
) -> Result<Vec<vk::CommandBuffer>> {
    wait_slot(device, slot)?;
    slot.workers.reset(device)?;
    slot.readbacks.clear();
    // SAFETY: the slot's fence was waited for, so its pools are idle.
    unsafe { device.reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty()) }
        .vk("vkResetCommandPool")?;
    let lane_families = plan.queues.async_family.map(|f| (main_family, f));
    slot.command_buffers(device, &plan.submissions, lane_families)
}

/// The slot's transients for `shape`: kept from its last frame of that
/// shape, else allocated (the old shape's freed first, so their memory is
/// free for the new ones).
pub(in crate::graph) fn transients_for<'s>(
    ctx: &Context,
    held: &'s mut Option<Transients>,
    desc: &GraphDesc,
    plan: &Plan,
    shape: u64,
) -> Result<&'s Transients> {
    if held.as_ref().map(|t| t.shape) != Some(shape) {
        *held = None;
    }
    Ok(match held {
        Some(t) => t,
        empty => empty.insert(allocate(ctx, desc, plan, shape)?),
    })
}

/// Whether each resource holds valid contents to read: false only for a
/// history's previous image before it was written. Empty without
/// histories (a pass reads a missing entry as valid), so most frames
/// allocate nothing here.
pub(in crate::graph) fn history_validity(
    desc: &GraphDesc,
    histories: &HashMap<String, HistoryImages>,
) -> Vec<bool> {
    if desc.histories.is_empty() {
        return Vec::new();
    }
    desc.resources
        .iter()
        .map(|res| match res.origin {
            Origin::History(pair, HistoryRole::Previous) => {
                histories[&desc.histories[pair].name].valid
            }
            _ => true,
        })
        .collect()
}

/// Each resource's image or buffer this frame: a history's current or
/// previous image, what the application imported, or the slot's
/// transient (none for a culled one).
pub(in crate::graph) fn physical_resources<'p>(
    desc: &GraphDesc,
    imported: &'p [Option<Imported<'_>>],
    transients: &'p Transients,
    uploads: &'p [Buffer],
    histories: &'p HashMap<String, HistoryImages>,
) -> Vec<Physical<'p>> {
    let mut upload = uploads.iter();
    let history_image = |pair: usize, role: HistoryRole| {
        let (current, previous) = histories[&desc.histories[pair].name].pair();
        match role {
            HistoryRole::Current => Physical::Image(current),
            HistoryRole::Previous => Physical::Image(previous),
        }
    };
    (0..desc.resources.len())
        .map(|r| {
            let origin = desc.resources[r].origin;
            match (origin, &imported[r], &transients.resources[r]) {
                (Origin::History(pair, role), _, _) => history_image(pair, role),
                (_, Some(Imported::Image(i)), _) => Physical::Image(i),
                (_, Some(Imported::Buffer(b)), _) => Physical::Buffer(b),
                (_, Some(Imported::Swapchain(i)), _) => Physical::Image(i),
                (_, Some(Imported::Upload(_) | Imported::UploadWith(..)), _) => {
                    upload.next().map_or(Physical::Unused, Physical::Buffer)
                }
                (_, None, Some(Owned::Image(i))) => Physical::Image(i),
                (_, None, Some(Owned::Buffer(b))) => Physical::Buffer(b),
                (_, None, None) => Physical::Unused,
            }
        })
        .collect()
}

/// Creates, in one call, the pipelines the frame's declared draws need
/// that the cache lacks. A failure here creates none; each draw then
/// builds its own and reports its error with its pass.
pub(in crate::graph) fn pipelines_ahead(
    cache: &PipelineCache,
    desc: &GraphDesc,
    plan: &Plan,
    draws: &[Vec<Draw<'_>>],
    format_of: &FormatOf<'_>,
) {
    let passes: Vec<_> = plan.order.iter().map(|&p| &desc.passes[p]).collect();
    let pass_draws: Vec<&[Draw<'_>]> = plan.order.iter().map(|&p| draws[p].as_slice()).collect();
    let _ = prepare_pipelines(cache, &passes, &pass_draws, format_of);
}

/// Writes the frame's uploads into the slot's upload buffers (the slot's
/// last frame has finished, so none is in use), each grown to a power of
/// two when its bytes do not fit; counts each new buffer in `allocated`.
pub(in crate::graph) fn write_uploads(
    ctx: &Context,
    uploads: &mut Vec<Buffer>,
    imported: &mut [Option<Imported<'_>>],
    allocated: &mut u64,
) -> Result<()> {
    let uploads_of = imported.iter_mut().filter_map(|i| match i {
        Some(Imported::Upload(d)) => Some((d.len() as u64, Some(&**d), None)),
        Some(Imported::UploadWith(len, writer)) => Some((*len, None, writer.take())),
        _ => None,
    });
    for (k, (len, data, writer)) in uploads_of.enumerate() {
        let need = len.max(4);
        if uploads.get(k).is_none_or(|b| b.size() < need) {
            let buffer = Buffer::new(
                ctx,
                &BufferDesc {
                    name: "upload",
                    size: need.next_power_of_two().max(256),
                    usage: upload_usage(ctx),
                    location: MemoryLocation::CpuToGpu,
                },
            )?;
            *allocated += 1;
            if k < uploads.len() {
                uploads[k] = buffer;
            } else {
                uploads.push(buffer);
            }
        }
        match (data, writer) {
            (Some(data), _) => uploads[k].update(0, data)?,
            (None, Some(write)) => uploads[k].update_with(len, write)?,
            (None, None) => {}
        }
    }
    Ok(())
}

/// What an upload buffer may be used as: anything a pass reads or writes
/// a buffer as.
const UPLOAD_USAGE: vk::BufferUsageFlags = vk::BufferUsageFlags::from_raw(
    vk::BufferUsageFlags::STORAGE_BUFFER.as_raw()
        | vk::BufferUsageFlags::UNIFORM_BUFFER.as_raw()
        | vk::BufferUsageFlags::VERTEX_BUFFER.as_raw()
        | vk::BufferUsageFlags::INDEX_BUFFER.as_raw()
        | vk::BufferUsageFlags::INDIRECT_BUFFER.as_raw()
        | vk::BufferUsageFlags::TRANSFER_SRC.as_raw()
        | vk::BufferUsageFlags::TRANSFER_DST.as_raw(),
);

/// [`UPLOAD_USAGE`], and what an acceleration-structure build reads from
/// (instances) where the device builds them.
fn upload_usage(ctx: &Context) -> vk::BufferUsageFlags {
    if ctx
        .features()
        .contains(crate::context::Feature::AccelerationStructure)
    {
        UPLOAD_USAGE
            | vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR
            | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS
    } else {
        UPLOAD_USAGE
    }
}

/// Grows the slot's uniform arena to hold `need` bytes (counting each new
/// buffer in `allocated`).
fn ensure_arena(
    ctx: &Context,
    arena: &mut Option<Buffer>,
    need: u64,
    allocated: &mut u64,
) -> Result<()> {
    if need > 0 && arena.as_ref().is_none_or(|a| a.size() < need) {
        *arena = None;
        *arena = Some(Buffer::new(
            ctx,
            &BufferDesc {
                name: "uniform arena",
                size: need.next_power_of_two().max(64 * 1024),
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?);
        *allocated += 1;
    }
    Ok(())
}

/// What compiling a frame's declared draws reads.
pub(in crate::graph) struct DrawInputs<'i, 'p> {
    pub ctx: &'i Context,
    pub cache: &'i PipelineCache,
    pub frame: u64,
    pub physical: &'i [Physical<'p>],
    pub graph: &'i RenderGraph<'i>,
    pub draws: &'i [Vec<Draw<'i>>],
    pub plan: &'i Plan,
    pub arena: Option<&'i Buffer>,
    pub align: u64,
    /// The row arena and where its indirect commands start.
    pub rows: Option<(&'i Buffer, u64)>,
    pub format_of: &'i FormatOf<'i>,
}

/// Compiles every pass's declared draws into `list` (plain bind-and-draw
/// commands, their uniform data uploaded into the arena); returns each
/// position's range of commands.
pub(in crate::graph) fn compile_draws(
    input: &DrawInputs<'_, '_>,
    descriptors: &mut DescriptorCache,
    used: &mut Vec<Arc<GraphicsPipeline>>,
    list: &mut DrawList,
) -> Result<Vec<Range<usize>>> {
    let (plan, desc, graph) = (input.plan, &input.graph.desc, input.graph);
    let mut ranges = vec![0..0; plan.order.len()];
    let mut compiler = Compiler {
        ctx: input.ctx,
        cache: input.cache,
        descriptors,
        used,
        frame: input.frame,
        physical: input.physical,
        graph: graph.id,
        arena: input.arena,
        align: input.align,
        rows: input.rows,
        multi_draw: input
            .ctx
            .features()
            .contains(crate::Feature::MultiDrawIndirect),
        list,
        keys: Vec::new(),
    };
    for (i, &p) in plan.order.iter().enumerate() {
        if input.draws[p].is_empty() {
            continue;
        }
        let pass = &desc.passes[p];
        let (colors, depth, samples) = attachment_formats(pass, input.format_of);
        ranges[i] = compiler
            .compile_pass(
                pass,
                (&graph.pass_bindings[p], &graph.pass_sets[p]),
                &input.draws[p],
                (&colors, depth, samples),
                graph.in_order[p],
            )
            .map_err(|e| in_pass(e, &pass.name))?;
        // Ordered by state; then runs of draws with rows that bind the
        // same state become one indirect draw each.
        let list = &mut *compiler.list;
        sort_reorderable_runs(&mut list.cmds[ranges[i].clone()]);
        if let (Some((_, base)), true) = (input.rows, compiler.multi_draw) {
            batch(&mut list.cmds, ranges[i].start, &mut list.indirect, base);
            ranges[i].end = list.cmds.len();
        }
    }
    if let (Some(arena), false) = (input.arena, list.uniform.is_empty()) {
        arena.update(0, &list.uniform)?;
    }
    if let (Some((arena, base)), false) = (input.rows, list.rows.is_empty()) {
        arena.update(0, &list.rows)?;
        if !list.indirect.is_empty() {
            arena.update(base, &list.indirect)?;
        }
    }
    Ok(ranges)
}

/// A frame's compiled draws: each position's range of commands and its
/// secondaries, what the recording threads recorded, and when compiling
/// ended (recording is timed from there).
pub(in crate::graph) struct PreparedDraws {
    pub ranges: Vec<Range<usize>>,
    pub secondaries: Vec<Vec<vk::CommandBuffer>>,
    pub counts: CommandCounts,
    pub compiled_at: std::time::Instant,
}

/// [`compile_draws`] (its time, from `started`, into `compile_time`),
/// then [`record_on_threads`].
pub(in crate::graph) fn compile_and_split(
    input: &DrawInputs<'_, '_>,
    (descriptors, used, list): (
        &mut DescriptorCache,
        &mut Vec<Arc<GraphicsPipeline>>,
        &mut DrawList,
    ),
    (device, workers, family, threads): (&ash::Device, &mut Workers, u32, usize),
    records: &[Option<RecordFn<'_>>],
    (started, compile_time): (std::time::Instant, &mut std::time::Duration),
) -> Result<PreparedDraws> {
    let ranges = compile_draws(input, descriptors, used, list)?;
    let compiled_at = std::time::Instant::now();
    *compile_time = compiled_at - started;
    let (secondaries, counts) = record_on_threads(
        device,
        workers,
        family,
        (&input.graph.desc, input.plan),
        (list, &ranges),
        records,
        (input.physical, input.format_of),
        threads,
    )?;
    Ok(PreparedDraws {
        ranges,
        secondaries,
        counts,
        compiled_at,
    })
}

/// The slot's uniform arena grown for `draws`' uniform data (counting each
/// new buffer in `allocated`); returns the offset alignment of a draw's
/// window.
pub(in crate::graph) fn arena_for(
    ctx: &Context,
    info: &DeviceInfo,
    draws: &[Vec<Draw<'_>>],
    arena: &mut Option<Buffer>,
    allocated: &mut u64,
) -> Result<u64> {
    let align = info.limits.min_uniform_buffer_offset_alignment.max(16);
    let need = arena_bytes(draws.iter().flatten(), align);
    ensure_arena(ctx, arena, need, allocated)?;
    Ok(align)
}

/// The slot's row arena grown for `draws`' rows and their batches'
/// commands (counting each new buffer in `allocated`); returns where the
/// commands start. `None` without rows.
pub(in crate::graph) fn rows_for<'r>(
    ctx: &Context,
    draws: &[Vec<Draw<'_>>],
    rows: &'r mut Option<Buffer>,
    allocated: &mut u64,
) -> Result<Option<(&'r Buffer, u64)>> {
    let (bytes, commands) = crate::graph::run::batch::row_bytes(draws.iter().flatten());
    if bytes == 0 {
        return Ok(None);
    }
    let need = bytes + commands;
    if rows.as_ref().is_none_or(|b| b.size() < need) {
        *rows = None;
        *rows = Some(Buffer::new(
            ctx,
            &BufferDesc {
                name: "row arena",
                size: need.next_power_of_two().max(64 * 1024),
                usage: vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::INDIRECT_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?);
        *allocated += 1;
    }
    Ok(rows.as_ref().map(|b| (b, bytes)))
}

/// Submits the frame's command buffers (`cmds`, one a submission) on
/// their lanes, the slot's fence signalled by the last, and marks the slot
/// pending.
pub(in crate::graph) fn submit(
    shared: &Shared,
    (plan, cmds): (&Plan, &[vk::CommandBuffer]),
    present: Option<&PresentSync>,
    timelines: Option<([vk::Semaphore; 2], &mut [u64; 2])>,
    slot: &mut FrameSlot,
) -> Result<()> {
    shared.submit_fault("vkQueueSubmit2")?;
    submit_frame(
        shared,
        (&plan.submissions, cmds),
        present,
        timelines,
        slot.fence,
    )?;
    slot.pending = true;
    Ok(())
}

/// With enough draws and threads, records the passes without a record
/// closure on the recording threads, into secondary command buffers:
/// each position's secondaries, and what the threads recorded.
#[allow(clippy::too_many_arguments)]
pub(in crate::graph) fn record_on_threads(
    device: &ash::Device,
    workers: &mut Workers,
    family: u32,
    (desc, plan): (&GraphDesc, &Plan),
    (list, ranges): (&DrawList, &[Range<usize>]),
    records: &[Option<RecordFn<'_>>],
    (physical, format_of): (&[Physical<'_>], &FormatOf<'_>),
    threads: usize,
) -> Result<(Vec<Vec<vk::CommandBuffer>>, CommandCounts)> {
    let mut secondaries: Vec<Vec<vk::CommandBuffer>> = vec![Vec::new(); plan.order.len()];
    // As many threads as the work fills: each records DRAWS_PER_THREAD
    // draws at least.
    let threads = threads.min(list.cmds.len().div_ceil(DRAWS_PER_THREAD));
    if threads <= 1 || list.cmds.len() < PARALLEL_DRAWS {
        return Ok((secondaries, CommandCounts::default()));
    }
    let mut chunks = Vec::new();
    for (i, &p) in plan.order.iter().enumerate() {
        let pass = &desc.passes[p];
        if ranges[i].is_empty() || records[p].is_some() {
            continue;
        }
        let Some(extent) = render_extent(pass, physical) else {
            continue;
        };
        let (colors, depth, samples) = attachment_formats(pass, format_of);
        chunks_of(
            i,
            ranges[i].clone(),
            (&colors, depth, samples),
            extent,
            &mut chunks,
        );
    }
    if chunks.is_empty() {
        return Ok((secondaries, CommandCounts::default()));
    }
    let (buffers, counts) = workers.record(device, family, list, &chunks, threads)?;
    for (c, b) in chunks.iter().zip(buffers) {
        secondaries[c.pass].push(b);
    }
    Ok((secondaries, counts))
}

/// When `profiling`, the slot's timestamp queries (made to fit the plan)
/// with the names of the frame's passes (only a profiled frame names them:
/// not a per-frame cost) and whether it is a warm-up.
pub(in crate::graph) fn profile_of<'s>(
    device: &ash::Device,
    (profiling, profile): (bool, &'s mut Option<SlotProfile>),
    (plan, desc, new_plan): (&Plan, &GraphDesc, bool),
    info: &DeviceInfo,
) -> Result<Option<(&'s mut SlotProfile, Vec<String>, bool)>> {
    if !profiling {
        return Ok(None);
    }
    ensure_profile(device, profile, plan.order.len(), info)?;
    let names = plan.order.iter().map(|&p| desc.passes[p].name.clone());
    Ok(profile.as_mut().map(|p| (p, names.collect(), new_plan)))
}

/// The slot's timestamp queries, made again when they do not fit `passes`.
fn ensure_profile(
    device: &ash::Device,
    profile: &mut Option<SlotProfile>,
    passes: usize,
    info: &DeviceInfo,
) -> Result<()> {
    if !profile.as_ref().is_some_and(|p| p.fits(passes)) {
        if let Some(old) = profile.take() {
            old.destroy(device);
        }
        *profile = Some(SlotProfile::new(
            device,
            passes,
            info.limits.timestamp_period,
            info.timestamp_bits,
        )?);
    }
    Ok(())
}

/// The frame's readbacks, waited for and read, as its output.
pub(in crate::graph) fn read_back(
    device: &ash::Device,
    slot: &mut FrameSlot,
    desc: &GraphDesc,
    graph: u64,
    readbacks: Vec<(ResourceId, Buffer)>,
) -> Result<FrameOutput> {
    let mut output = FrameOutput {
        graph,
        data: HashMap::new(),
    };
    if !readbacks.is_empty() {
        wait_slot(device, slot)?;
        for (r, buffer) in &readbacks {
            output
                .data
                .insert(*r, (desc.resources[*r].kind, buffer.read()?));
        }
    }
    slot.readbacks = readbacks;
    Ok(output)
}

/// The swapchain images a frame renders to (its slot holds them until the
/// frame ends).
pub(in crate::graph) fn swapchain_images(
    imported: &[Option<Imported<'_>>],
) -> Vec<Arc<crate::memory::Image>> {
    imported
        .iter()
        .filter_map(|i| match i {
            Some(Imported::Swapchain(image)) => Some(image.clone()),
            _ => None,
        })
        .collect()
}

/// The image format and samples of resource `r`, where it is an image.
pub(in crate::graph) fn format_of(
    physical: &[Physical<'_>],
    desc: &GraphDesc,
    r: ResourceId,
) -> Option<(vk::Format, u32)> {
    match (physical[r], &desc.resources[r].kind) {
        (Physical::Image(img), ResourceKind::Image(info)) => Some((img.format(), info.samples)),
        _ => None,
    }
}

//! Executing compiled plans: physical resources (transients aliased into
//! memory blocks, reused across frames of the same shape), one command
//! buffer a frame with each pass's barriers batched, dynamic rendering for
//! graphics passes, debug labels, frames in flight, readback.

use std::collections::HashMap;
use std::marker::PhantomData;
use std::sync::Arc;

use ash::vk;

use super::access::{Access, DepthLoad, LoadOp};
use super::builder::RenderGraph;
use super::declare::{
    BufferHandle, GraphDesc, ImageHandle, Origin, Output, PassKind, ResourceId, ResourceKind,
};
use super::draw::{Bound, Draw};
use super::memory::MemoryNeed;
use super::plan::{compile_with, shape_hash, Plan};
use crate::commands::{ColorLoad, ColorTarget, DepthLoadOp, DepthTarget, Recorder, Rendering};
use crate::context::{Context, Shared};
use crate::descriptors::{DescriptorSet, FrameSet};
use crate::error::{Error, Result, VkContext};
use crate::memory::{Buffer, BufferDesc, Image, ImageDesc, MemoryBlock, MemoryLocation};
use crate::pipeline::{GraphicsPipelineDesc, PipelineCache};

/// A resource the application gave the graph.
pub(crate) enum Imported<'a> {
    Image(&'a Image),
    Buffer(&'a Buffer),
}

/// A pass's record closure.
pub(crate) type RecordFn<'a> = Box<dyn FnOnce(&mut PassContext<'_, '_, '_>) -> Result<()> + 'a>;

/// The physical resource behind a handle, during recording.
#[derive(Clone, Copy)]
enum Physical<'p> {
    Image(&'p Image),
    Buffer(&'p Buffer),
    Unused,
}

enum Target<'r, 'a> {
    Rendering(Rendering<'r, 'a>),
    Commands(&'r mut Recorder<'a>),
}

/// What a pass's record closure receives: the physical resources behind its
/// handles, and the open rendering scope (graphics passes) or the command
/// recorder (compute and transfer passes).
pub struct PassContext<'p, 'r, 'a> {
    graph: u64,
    name: &'p str,
    physical: &'p [Physical<'p>],
    target: Target<'r, 'a>,
    retained: &'p mut Vec<vk::DescriptorPool>,
}

impl<'p, 'r, 'a> PassContext<'p, 'r, 'a> {
    /// The pass's name.
    pub fn pass_name(&self) -> &str {
        self.name
    }

    /// The rendering scope over the pass's attachments (graphics passes).
    pub fn rendering(&mut self) -> Result<&mut Rendering<'r, 'a>> {
        match &mut self.target {
            Target::Rendering(r) => Ok(r),
            Target::Commands(_) => Err(Error::Graph {
                reason: format!(
                    "pass '{}' is not a graphics pass: use commands()",
                    self.name
                ),
            }),
        }
    }

    /// The command recorder (compute and transfer passes).
    pub fn commands(&mut self) -> Result<&mut Recorder<'a>> {
        match &mut self.target {
            Target::Commands(r) => Ok(r),
            Target::Rendering(_) => Err(Error::Graph {
                reason: format!("pass '{}' is a graphics pass: use rendering()", self.name),
            }),
        }
    }

    /// Keeps `set` alive until this frame has finished on the device, and
    /// returns what binds it. Descriptor sets made inside a pass must go
    /// through here: the pass's commands run after the closure returns.
    pub fn retain(&mut self, set: DescriptorSet<'_>) -> FrameSet {
        let (pool, frame_set) = set.detach();
        self.retained.push(pool);
        frame_set
    }

    /// The image behind `handle`.
    pub fn image(&self, handle: ImageHandle) -> Result<&'p Image> {
        match self.lookup(handle.graph, handle.id) {
            Physical::Image(i) => Ok(i),
            _ => Err(self.not_here("image")),
        }
    }

    /// The buffer behind `handle`.
    pub fn buffer(&self, handle: BufferHandle) -> Result<&'p Buffer> {
        match self.lookup(handle.graph, handle.id) {
            Physical::Buffer(b) => Ok(b),
            _ => Err(self.not_here("buffer")),
        }
    }

    fn lookup(&self, graph: u64, id: ResourceId) -> Physical<'p> {
        if graph != self.graph {
            return Physical::Unused;
        }
        self.physical.get(id).copied().unwrap_or(Physical::Unused)
    }

    fn not_here(&self, what: &str) -> Error {
        Error::Graph {
            reason: format!(
                "pass '{}' asked for a{} {what} of another graph, or one no running pass uses",
                self.name,
                if what == "image" { "n" } else { "" }
            ),
        }
    }
}

/// What a frame read back: the bytes of every `Readback` output.
#[derive(Debug, Default)]
pub struct FrameOutput {
    graph: u64,
    data: HashMap<ResourceId, (ResourceKind, Vec<u8>)>,
}

impl FrameOutput {
    /// The bytes of a read-back image (level 0, layer 0, tightly packed).
    pub fn image_bytes(&self, handle: ImageHandle) -> Option<&[u8]> {
        (handle.graph == self.graph)
            .then(|| self.data.get(&handle.id).map(|d| d.1.as_slice()))
            .flatten()
    }

    /// The bytes of a read-back buffer.
    pub fn buffer_bytes(&self, handle: BufferHandle) -> Option<&[u8]> {
        (handle.graph == self.graph)
            .then(|| self.data.get(&handle.id).map(|d| d.1.as_slice()))
            .flatten()
    }

    /// A read-back `R8G8B8A8` or `B8G8R8A8` image.
    pub fn rgba8(&self, handle: ImageHandle) -> Result<image::RgbaImage> {
        let missing = || Error::Graph {
            reason: "no such read-back image in this frame (mark it Output::Readback)".to_string(),
        };
        if handle.graph != self.graph {
            return Err(missing());
        }
        let (kind, bytes) = self.data.get(&handle.id).ok_or_else(missing)?;
        let ResourceKind::Image(info) = kind else {
            return Err(missing());
        };
        let mut bytes = bytes.clone();
        match info.format {
            vk::Format::R8G8B8A8_UNORM | vk::Format::R8G8B8A8_SRGB => {}
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB => {
                for px in bytes.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            other => {
                return Err(Error::Graph {
                    reason: format!("image is {other:?}, not RGBA8: use image_bytes"),
                })
            }
        }
        image::RgbaImage::from_raw(info.width, info.height, bytes).ok_or_else(missing)
    }
}

/// Transients of one shape, in one frame slot.
struct Transients {
    shape: u64,
    _blocks: Vec<Arc<MemoryBlock>>,
    resources: Vec<Option<Owned>>,
}

enum Owned {
    Image(Image),
    Buffer(Buffer),
}

struct FrameSlot {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    pending: bool,
    transients: Option<Transients>,
    readbacks: Vec<(ResourceId, Buffer)>,
    /// Descriptor pools of sets retained by the slot's frame.
    retained: Vec<vk::DescriptorPool>,
}

/// Compiles graphs (cached by shape) and executes them, with `frames`
/// frames in flight. Resources the graphs borrow (`'a`) outlive the runner,
/// so a frame may still run on the device when `run` returns; a frame with
/// `Readback` outputs is waited for.
pub struct GraphRunner<'a> {
    ctx: Context,
    shared: Arc<Shared>,
    slots: Vec<FrameSlot>,
    frame: u64,
    plans: HashMap<u64, Arc<Plan>>,
    plan_hits: u64,
    plan_misses: u64,
    pipelines: PipelineCache,
    _borrows: PhantomData<&'a ()>,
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
            plans: HashMap::new(),
            plan_hits: 0,
            plan_misses: 0,
            pipelines: PipelineCache::new(ctx)?,
            _borrows: PhantomData,
        };
        let device = runner.shared.device().clone();
        for _ in 0..frames.max(1) {
            let pool_info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(runner.shared.queue_family)
                .flags(vk::CommandPoolCreateFlags::TRANSIENT);
            // SAFETY: valid create info on a live device.
            let pool = unsafe { device.create_command_pool(&pool_info, None) }
                .vk("vkCreateCommandPool")?;
            // Owned by the runner from here, so an error below frees it.
            runner.slots.push(FrameSlot {
                pool,
                cmd: vk::CommandBuffer::null(),
                fence: vk::Fence::null(),
                pending: false,
                transients: None,
                readbacks: Vec::new(),
                retained: Vec::new(),
            });
            let slot = runner.slots.last_mut().expect("just pushed");
            let alloc = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(1);
            // SAFETY: the pool is this slot's own.
            slot.cmd = unsafe { device.allocate_command_buffers(&alloc) }
                .vk("vkAllocateCommandBuffers")?[0];
            // SAFETY: plain fence creation.
            slot.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
                .vk("vkCreateFence")?;
        }
        Ok(runner)
    }

    /// Plans answered from the shape cache, and plans compiled.
    pub fn plan_cache_stats(&self) -> (u64, u64) {
        (self.plan_hits, self.plan_misses)
    }

    /// The cache of the pipelines of declared draws.
    pub fn pipeline_cache(&self) -> &PipelineCache {
        &self.pipelines
    }

    /// Frames run so far.
    pub fn frames(&self) -> u64 {
        self.frame
    }

    /// Compiles `graph` (or reuses the plan of a graph of the same shape)
    /// and returns the plan without running it.
    pub fn plan(&mut self, graph: &mut RenderGraph<'a>) -> Result<Arc<Plan>> {
        graph.finish_declaration()?;
        self.plan_for(&graph.desc)
    }

    fn plan_for(&mut self, desc: &GraphDesc) -> Result<Arc<Plan>> {
        let shape = shape_hash(desc);
        if let Some(p) = self.plans.get(&shape) {
            self.plan_hits += 1;
            return Ok(p.clone());
        }
        self.plan_misses += 1;
        let device = self.shared.device();
        let need = |r: ResourceId| requirements(device, desc, r);
        let plan = Arc::new(compile_with(desc, &need)?);
        self.plans.insert(shape, plan.clone());
        Ok(plan)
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
        self.run_edited(graph, |_| {})
    }

    /// Like [`GraphRunner::run`], with the plan changed by `edit` first
    /// (tests remove barriers to prove the validator notices).
    #[cfg(feature = "testing")]
    pub fn run_with_plan_edit(
        &mut self,
        graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
    ) -> Result<FrameOutput> {
        self.run_edited(graph, edit)
    }

    fn run_edited(
        &mut self,
        mut graph: RenderGraph<'a>,
        edit: impl FnOnce(&mut Plan),
    ) -> Result<FrameOutput> {
        graph.finish_declaration()?;
        let mut plan = self.plan_for(&graph.desc)?;
        {
            let mut edited = (*plan).clone();
            edit(&mut edited);
            if edited != *plan {
                plan = Arc::new(edited);
            }
        }
        let shape = shape_hash(&graph.desc);
        let device = self.shared.device().clone();
        let index = (self.frame % self.slots.len() as u64) as usize;
        self.frame += 1;
        let ctx = self.ctx.clone();
        let shared = self.shared.clone();
        let slot = &mut self.slots[index];
        wait_slot(&device, slot)?;
        slot.readbacks.clear();
        if slot.transients.as_ref().map(|t| t.shape) != Some(shape) {
            slot.transients = None;
            slot.transients = Some(allocate(&ctx, &graph.desc, &plan, shape)?);
        }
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
        let transients = slot.transients.as_ref().expect("allocated above");
        let physical: Vec<Physical<'_>> = (0..desc.resources.len())
            .map(|r| match (&graph.imported[r], &transients.resources[r]) {
                (Some(Imported::Image(i)), _) => Physical::Image(i),
                (Some(Imported::Buffer(b)), _) => Physical::Buffer(b),
                (None, Some(Owned::Image(i))) => Physical::Image(i),
                (None, Some(Owned::Buffer(b))) => Physical::Buffer(b),
                (None, None) => Physical::Unused,
            })
            .collect();

        // SAFETY: the slot's fence was waited for, so its pool is idle.
        unsafe { device.reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty()) }
            .vk("vkResetCommandPool")?;
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the buffer was reset with its pool.
        unsafe { device.begin_command_buffer(slot.cmd, &begin) }.vk("vkBeginCommandBuffer")?;
        let mut rec = Recorder::new(&shared, slot.cmd);
        let mut records = std::mem::take(&mut graph.records);
        let mut draws = std::mem::take(&mut graph.draws);
        let pipelines = &self.pipelines;
        let mut retained: Vec<vk::DescriptorPool> = Vec::new();
        let recorded = (|| -> Result<()> {
            for (i, &p) in plan.order.iter().enumerate() {
                let pass = &desc.passes[p];
                rec.begin_label(&pass.name);
                record_barriers(&mut rec, &plan.barriers[i], &physical, desc)?;
                let record = records[p].take();
                let result = match pass.kind {
                    PassKind::Graphics => {
                        let env = DrawEnv {
                            ctx: &ctx,
                            cache: pipelines,
                            draws: std::mem::take(&mut draws[p]),
                        };
                        record_graphics(
                            &mut rec,
                            graph.id,
                            pass,
                            &physical,
                            desc,
                            record,
                            &mut retained,
                            env,
                        )
                    }
                    _ => match record {
                        Some(f) => {
                            let mut cx = PassContext {
                                graph: graph.id,
                                name: &pass.name,
                                physical: &physical,
                                target: Target::Commands(&mut rec),
                                retained: &mut retained,
                            };
                            f(&mut cx)
                        }
                        None => Ok(()),
                    },
                };
                rec.end_label();
                result.map_err(|e| match e {
                    Error::Graph { .. } => e,
                    other => Error::Graph {
                        reason: format!("pass '{}': {other}", pass.name),
                    },
                })?;
            }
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
            Ok(())
        })();
        rec.finish();
        // Whatever happens below, the slot frees these after its next wait
        // (or when the runner is dropped).
        slot.retained.append(&mut retained);
        // SAFETY: recording is over (also after an error, to reset later).
        let ended = unsafe { device.end_command_buffer(slot.cmd) }.vk("vkEndCommandBuffer");
        recorded?;
        ended?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(slot.cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        {
            let queue = shared.queue.lock().unwrap_or_else(|p| p.into_inner());
            // SAFETY: the queue is locked; the buffer is fully recorded; the
            // fence is unsignaled (reset when last waited for).
            unsafe { device.queue_submit2(*queue, &submit, slot.fence) }.vk("vkQueueSubmit2")?;
        }
        slot.pending = true;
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
        for slot in &mut self.slots {
            if wait_slot(&device, slot).is_err() {
                // SAFETY: idling the device makes freeing below valid even
                // when a fence wait failed.
                let _ = unsafe { device.device_wait_idle() };
            }
            slot.transients = None;
            slot.readbacks.clear();
            // SAFETY: nothing of this slot is pending any more.
            unsafe {
                for pool in slot.retained.drain(..) {
                    device.destroy_descriptor_pool(pool, None);
                }
                if slot.fence != vk::Fence::null() {
                    device.destroy_fence(slot.fence, None);
                }
                device.destroy_command_pool(slot.pool, None);
            }
        }
    }
}

fn wait_slot(device: &ash::Device, slot: &mut FrameSlot) -> Result<()> {
    if slot.pending {
        // SAFETY: the fence was submitted with the slot's last frame.
        unsafe { device.wait_for_fences(&[slot.fence], true, u64::MAX) }.vk("vkWaitForFences")?;
        // SAFETY: the fence is signaled and no longer in use.
        unsafe { device.reset_fences(&[slot.fence]) }.vk("vkResetFences")?;
        slot.pending = false;
    }
    for pool in slot.retained.drain(..) {
        // SAFETY: the frame that used the pool's set has finished.
        unsafe { device.destroy_descriptor_pool(pool, None) };
    }
    Ok(())
}

/// Usage flags of a resource: every use's, plus readback's copy source.
fn image_usage(desc: &GraphDesc, r: ResourceId) -> vk::ImageUsageFlags {
    let mut usage = vk::ImageUsageFlags::empty();
    for p in &desc.passes {
        for u in p.uses.iter().filter(|u| u.resource == r) {
            usage |= u.access.image_usage();
        }
    }
    if desc.resources[r].output == Some(Output::Readback) {
        usage |= vk::ImageUsageFlags::TRANSFER_SRC;
    }
    usage
}

fn buffer_usage(desc: &GraphDesc, r: ResourceId) -> vk::BufferUsageFlags {
    let mut usage = vk::BufferUsageFlags::empty();
    for p in &desc.passes {
        for u in p.uses.iter().filter(|u| u.resource == r) {
            usage |= u.access.buffer_usage();
        }
    }
    if desc.resources[r].output == Some(Output::Readback) {
        usage |= vk::BufferUsageFlags::TRANSFER_SRC;
    }
    usage
}

fn image_create_info(desc: &GraphDesc, r: ResourceId) -> Option<vk::ImageCreateInfo<'static>> {
    let ResourceKind::Image(info) = desc.resources[r].kind else {
        return None;
    };
    Some(
        vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(info.format)
            .extent(vk::Extent3D {
                width: info.width,
                height: info.height,
                depth: 1,
            })
            .mip_levels(info.mip_levels)
            .array_layers(info.layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(image_usage(desc, r))
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED),
    )
}

/// The device's memory requirements of a transient, without creating it.
fn requirements(device: &ash::Device, desc: &GraphDesc, r: ResourceId) -> MemoryNeed {
    let mut req = vk::MemoryRequirements2::default();
    match desc.resources[r].kind {
        ResourceKind::Image(_) => {
            let info = image_create_info(desc, r).expect("an image");
            let query = vk::DeviceImageMemoryRequirements::default().create_info(&info);
            // SAFETY: a valid create info; Vulkan 1.3 core.
            unsafe { device.get_device_image_memory_requirements(&query, &mut req) };
        }
        ResourceKind::Buffer(size) => {
            let info = vk::BufferCreateInfo::default()
                .size(size)
                .usage(buffer_usage(desc, r))
                .sharing_mode(vk::SharingMode::EXCLUSIVE);
            let query = vk::DeviceBufferMemoryRequirements::default().create_info(&info);
            // SAFETY: a valid create info; Vulkan 1.3 core.
            unsafe { device.get_device_buffer_memory_requirements(&query, &mut req) };
        }
    }
    let m = req.memory_requirements;
    MemoryNeed {
        size: m.size,
        alignment: m.alignment,
        type_bits: m.memory_type_bits,
        linear: matches!(desc.resources[r].kind, ResourceKind::Buffer(_)),
    }
}

/// Memory blocks for every aliasing group and the transients bound into
/// them.
fn allocate(ctx: &Context, desc: &GraphDesc, plan: &Plan, shape: u64) -> Result<Transients> {
    let mut blocks = Vec::new();
    for (g, &(type_bits, _, size)) in plan.memory.groups.iter().enumerate() {
        let alignment = desc
            .resources
            .iter()
            .enumerate()
            .filter(|(r, _)| plan.placements[*r].is_some_and(|p| p.group == g))
            .map(|(r, _)| requirements(ctx.shared.device(), desc, r).alignment)
            .max()
            .unwrap_or(256);
        blocks.push(MemoryBlock::new(
            ctx,
            &format!("graph transients, group {g}"),
            size,
            alignment,
            type_bits,
        )?);
    }
    let mut resources = Vec::with_capacity(desc.resources.len());
    for (r, res) in desc.resources.iter().enumerate() {
        let owned = match (res.origin, plan.placements[r]) {
            (Origin::Transient, Some(place)) => {
                let block = &blocks[place.group];
                Some(match res.kind {
                    ResourceKind::Image(info) => Owned::Image(Image::new_in_block(
                        ctx,
                        &ImageDesc {
                            name: &res.name,
                            format: info.format,
                            width: info.width,
                            height: info.height,
                            mip_levels: info.mip_levels,
                            array_layers: info.layers,
                            usage: image_usage(desc, r),
                            cube: false,
                        },
                        block,
                        place.offset,
                    )?),
                    ResourceKind::Buffer(size) => Owned::Buffer(Buffer::new_in_block(
                        ctx,
                        &BufferDesc {
                            name: &res.name,
                            size,
                            usage: buffer_usage(desc, r),
                            location: MemoryLocation::GpuOnly,
                        },
                        block,
                        place.offset,
                    )?),
                })
            }
            _ => None,
        };
        resources.push(owned);
    }
    Ok(Transients {
        shape,
        _blocks: blocks,
        resources,
    })
}

fn record_barriers(
    rec: &mut Recorder<'_>,
    barriers: &[super::barriers::Barrier],
    physical: &[Physical<'_>],
    desc: &GraphDesc,
) -> Result<()> {
    let mut images = Vec::new();
    let mut buffers = Vec::new();
    for b in barriers {
        match physical[b.resource] {
            Physical::Image(img) => images.push(
                vk::ImageMemoryBarrier2::default()
                    .src_stage_mask(b.src_stage)
                    .src_access_mask(b.src_access)
                    .dst_stage_mask(b.dst_stage)
                    .dst_access_mask(b.dst_access)
                    .old_layout(b.old_layout)
                    .new_layout(b.new_layout)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .image(img.raw())
                    .subresource_range(vk::ImageSubresourceRange {
                        aspect_mask: img.full_range().aspect_mask,
                        base_mip_level: b.range.base_mip,
                        level_count: b.range.mip_count,
                        base_array_layer: b.range.base_layer,
                        layer_count: b.range.layer_count,
                    }),
            ),
            Physical::Buffer(buf) => buffers.push(
                vk::BufferMemoryBarrier2::default()
                    .src_stage_mask(b.src_stage)
                    .src_access_mask(b.src_access)
                    .dst_stage_mask(b.dst_stage)
                    .dst_access_mask(b.dst_access)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .buffer(buf.raw())
                    .offset(0)
                    .size(vk::WHOLE_SIZE),
            ),
            Physical::Unused => {
                return Err(Error::Graph {
                    reason: format!(
                        "barrier for '{}', which has no physical resource",
                        desc.resources[b.resource].name
                    ),
                })
            }
        }
    }
    rec.pipeline_barrier(&images, &buffers, &[]);
    Ok(())
}

/// What declared draws need while a pass records.
struct DrawEnv<'e, 'd> {
    ctx: &'e Context,
    cache: &'e PipelineCache,
    draws: Vec<Draw<'d>>,
}

/// Builds (or finds) a declared draw's pipeline, writes its bindings by
/// name, and draws.
#[allow(clippy::too_many_arguments)]
fn record_draw(
    r: &mut Rendering<'_, '_>,
    pass: &super::declare::PassDesc,
    draw: &Draw<'_>,
    colors: &[vk::Format],
    depth: Option<vk::Format>,
    physical: &[Physical<'_>],
    graph: u64,
    retained: &mut Vec<vk::DescriptorPool>,
    env: &DrawEnv<'_, '_>,
) -> Result<()> {
    let mut desc = GraphicsPipelineDesc::new(&pass.name, draw.vertex, draw.fragment)
        .topology(draw.mesh.topology)
        .cull(draw.cull);
    desc.vertex_bindings = draw.mesh.bindings.clone();
    desc.color_formats = colors.to_vec();
    desc.depth_format = depth;
    let pipeline = env.cache.graphics(&desc)?;
    r.bind_pipeline(&pipeline)?;
    let layout = pipeline.resources();
    let mut sets: Vec<u32> = Vec::new();
    for (name, _) in &draw.bindings {
        let (set, _) = layout.find(name).ok_or_else(|| Error::Graph {
            reason: format!(
                "pass '{}': the draw binds '{name}', which its shaders do not declare",
                pass.name
            ),
        })?;
        if !sets.contains(&set) {
            sets.push(set);
        }
    }
    let lookup = |h_graph: u64, id: ResourceId| {
        if h_graph == graph {
            physical.get(id).copied()
        } else {
            None
        }
    };
    for set in sets {
        let mut builder = crate::descriptors::DescriptorSetBuilder::new(env.ctx, &*pipeline, set);
        for (name, bound) in &draw.bindings {
            if layout.find(name).map(|(s, _)| s) != Some(set) {
                continue;
            }
            let name = name.as_str();
            builder = match *bound {
                Bound::GraphImage(h) => match lookup(h.graph, h.id) {
                    Some(Physical::Image(img)) => builder.image(name, img)?,
                    _ => return Err(foreign(pass, name)),
                },
                Bound::GraphBuffer(h) => match lookup(h.graph, h.id) {
                    Some(Physical::Buffer(b)) => builder.buffer(name, b)?,
                    _ => return Err(foreign(pass, name)),
                },
                Bound::Image(img) => builder.image(name, img)?,
                Bound::Buffer(b) => builder.buffer(name, b)?,
                Bound::Sampler(s) => builder.sampler(name, s)?,
            };
        }
        let (pool, frame_set) = builder.build()?.detach();
        retained.push(pool);
        r.bind_descriptor_set(&frame_set)?;
    }
    if !draw.push.is_empty() {
        r.push_constants(0, &draw.push)?;
    }
    for (binding, buffer) in draw.mesh.buffers.iter().enumerate() {
        r.bind_vertex_buffer(binding as u32, buffer);
    }
    match &draw.mesh.indices {
        Some((buffer, ty, count)) => {
            r.bind_index_buffer(buffer, *ty);
            r.draw_indexed(*count, draw.instances)
        }
        None => r.draw(draw.mesh.vertex_count, draw.instances),
    }
}

fn foreign(pass: &super::declare::PassDesc, name: &str) -> Error {
    Error::Graph {
        reason: format!(
            "pass '{}': '{name}' is bound to a handle of another graph",
            pass.name
        ),
    }
}

/// Begins rendering over the pass's attachments, runs its closure, ends.
#[allow(clippy::too_many_arguments)]
fn record_graphics(
    rec: &mut Recorder<'_>,
    graph: u64,
    pass: &super::declare::PassDesc,
    physical: &[Physical<'_>],
    desc: &GraphDesc,
    record: Option<RecordFn<'_>>,
    retained: &mut Vec<vk::DescriptorPool>,
    env: DrawEnv<'_, '_>,
) -> Result<()> {
    let mut colors = Vec::new();
    let mut depth = None;
    let mut extent = None;
    for u in &pass.uses {
        let Physical::Image(img) = physical[u.resource] else {
            continue;
        };
        let range = vk::ImageSubresourceRange {
            aspect_mask: img.full_range().aspect_mask,
            base_mip_level: u.range.base_mip,
            level_count: u.range.mip_count,
            base_array_layer: u.range.base_layer,
            layer_count: u.range.layer_count,
        };
        let size = img.extent_2d();
        let mip_extent = vk::Extent2D {
            width: (size.width >> u.range.base_mip).max(1),
            height: (size.height >> u.range.base_mip).max(1),
        };
        match u.access {
            Access::ColorAttachment(load) => {
                colors.push(ColorTarget {
                    view: img.range_view(range)?,
                    format: img.format(),
                    load: match load {
                        LoadOp::Clear(c) => ColorLoad::Clear(c),
                        LoadOp::Load => ColorLoad::Load,
                        LoadOp::DontCare => ColorLoad::DontCare,
                    },
                });
                extent.get_or_insert(mip_extent);
            }
            Access::DepthAttachment(_) | Access::DepthRead if depth.is_none() => {
                let load = match u.access {
                    Access::DepthAttachment(DepthLoad::Clear(v)) => DepthLoadOp::Clear(v),
                    Access::DepthAttachment(DepthLoad::DontCare) => DepthLoadOp::DontCare,
                    _ => DepthLoadOp::Load,
                };
                // Stored when a later pass uses it.
                let store = desc.passes.iter().any(|q| {
                    q.uses
                        .iter()
                        .any(|v| v.resource == u.resource && !std::ptr::eq(q, pass))
                }) || desc.resources[u.resource].output.is_some();
                depth = Some(DepthTarget {
                    view: img.range_view(range)?,
                    format: img.format(),
                    load,
                    store,
                });
                extent.get_or_insert(mip_extent);
            }
            _ => {}
        }
    }
    let extent = extent.ok_or_else(|| Error::Graph {
        reason: format!(
            "graphics pass '{}' has no color or depth attachment",
            pass.name
        ),
    })?;
    let mut rendering = rec.begin_rendering_with(&colors, depth, extent);
    let formats: Vec<vk::Format> = colors.iter().map(|c| c.format).collect();
    for draw in &env.draws {
        record_draw(
            &mut rendering,
            pass,
            draw,
            &formats,
            depth.map(|d| d.format),
            physical,
            graph,
            retained,
            &env,
        )?;
    }
    let mut cx = PassContext {
        graph,
        name: &pass.name,
        physical,
        target: Target::Rendering(rendering),
        retained,
    };
    match record {
        Some(f) => f(&mut cx),
        None => Ok(()),
    }
}

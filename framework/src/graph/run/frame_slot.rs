//! One frame in flight: its command pool and buffer, fence, transients,
//! readbacks, and what it holds until the device has finished with it.

use std::sync::Arc;

use ash::vk;

use crate::context::Shared;
use crate::error::{Result, VkContext};
use crate::graph::compile::queues::{Lane, Submission};
use crate::graph::declare::desc::ResourceId;
use crate::graph::run::parallel::Workers;
use crate::graph::run::transients::Transients;
use crate::memory::Buffer;

pub(in crate::graph) struct FrameSlot {
    pub(in crate::graph) pool: vk::CommandPool,
    pub(in crate::graph) cmd: vk::CommandBuffer,
    pub(in crate::graph) fence: vk::Fence,
    pub(in crate::graph) pending: bool,
    pub(in crate::graph) transients: Option<Transients>,
    pub(in crate::graph) readbacks: Vec<(ResourceId, Buffer)>,
    /// Descriptor pools of sets retained by the slot's frame.
    pub(in crate::graph) retained: Vec<vk::DescriptorPool>,
    /// Signalled by the swapchain acquire of this slot's frame (made on the
    /// first acquire).
    pub(in crate::graph) acquired: vk::Semaphore,
    /// Swapchain images the slot's frame renders to, held until it ends.
    pub(in crate::graph) held: Vec<Arc<crate::memory::Image>>,
    /// Pipelines the slot's frame binds, held until it ends.
    pub(in crate::graph) pipelines: Vec<Arc<crate::pipeline::GraphicsPipeline>>,
    /// Timestamp queries, when profiling.
    pub(in crate::graph) profile: Option<crate::graph::run::profile::SlotProfile>,
    /// The slot's uniform arena: every declared draw's uniform data of its
    /// frame, in one host-visible buffer (grown when a frame needs more).
    pub(in crate::graph) arena: Option<Buffer>,
    /// The buffers of the frame's uploads (`RenderGraph::upload`), in
    /// declaration order, kept and grown across frames.
    pub(in crate::graph) uploads: Vec<Buffer>,
    /// The slot's row arena: declared draws' rows, then their batches'
    /// indirect commands (grown when a frame needs more).
    pub(in crate::graph) rows: Option<Buffer>,
    /// The recording threads' command pools.
    pub(in crate::graph) workers: Workers,
    /// Command buffers of the frame's later submissions (the first is
    /// `cmd`), from `pool`, kept across frames.
    pub(in crate::graph) extra: Vec<vk::CommandBuffer>,
    /// The async family's pool and buffers, when it is another family.
    pub(in crate::graph) async_pool: vk::CommandPool,
    pub(in crate::graph) async_cmds: Vec<vk::CommandBuffer>,
}

/// The semaphores of a presented frame's submission.
pub(in crate::graph) struct PresentSync {
    pub(in crate::graph) wait: vk::Semaphore,
    pub(in crate::graph) signal: vk::Semaphore,
}

impl FrameSlot {
    /// A slot with its own command pool on `queue_family`.
    pub(in crate::graph) fn new(device: &ash::Device, queue_family: u32) -> Result<FrameSlot> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: valid create info on a live device.
        let pool =
            unsafe { device.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        // An error below frees what was made.
        let mut slot = FrameSlot {
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            pending: false,
            transients: None,
            readbacks: Vec::new(),
            retained: Vec::new(),
            acquired: vk::Semaphore::null(),
            held: Vec::new(),
            pipelines: Vec::new(),
            profile: None,
            arena: None,
            uploads: Vec::new(),
            rows: None,
            workers: Workers::default(),
            extra: Vec::new(),
            async_pool: vk::CommandPool::null(),
            async_cmds: Vec::new(),
        };
        Self::fill(device, &mut slot).inspect_err(|_| slot.destroy(device))?;
        Ok(slot)
    }

    /// The slot's command buffer and fence.
    fn fill(device: &ash::Device, slot: &mut FrameSlot) -> Result<()> {
        {
            let pool = slot.pool;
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
        Ok(())
    }

    /// One primary command buffer a submission (reset with their pools):
    /// `cmd` first, then the main pool's for the main lane and, when the
    /// async lane is another family (`families`: main, async), that
    /// family's pool's for it.
    pub(in crate::graph) fn command_buffers(
        &mut self,
        device: &ash::Device,
        submissions: &[Submission],
        families: Option<(u32, u32)>,
    ) -> Result<Vec<vk::CommandBuffer>> {
        let other_family = families.filter(|(m, a)| m != a).map(|(_, a)| a);
        if let (Some(family), true) = (other_family, self.async_pool == vk::CommandPool::null()) {
            let info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(family)
                .flags(vk::CommandPoolCreateFlags::TRANSIENT);
            // SAFETY: valid create info on a live device.
            self.async_pool =
                unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        } else if self.async_pool != vk::CommandPool::null() {
            // SAFETY: the slot's frame has finished (its fence was waited).
            unsafe {
                device.reset_command_pool(self.async_pool, vk::CommandPoolResetFlags::empty())
            }
            .vk("vkResetCommandPool")?;
        }
        let mut out = Vec::with_capacity(submissions.len());
        let (mut main_used, mut async_used) = (0usize, 0usize);
        for (i, sub) in submissions.iter().enumerate() {
            let own_pool = other_family.is_some() && sub.lane == Lane::Async;
            let (pool, list, used) = if own_pool {
                (self.async_pool, &mut self.async_cmds, &mut async_used)
            } else if i == 0 {
                out.push(self.cmd);
                continue;
            } else {
                (self.pool, &mut self.extra, &mut main_used)
            };
            if *used == list.len() {
                let alloc = vk::CommandBufferAllocateInfo::default()
                    .command_pool(pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1);
                // SAFETY: the pool is this slot's own.
                list.push(
                    unsafe { device.allocate_command_buffers(&alloc) }
                        .vk("vkAllocateCommandBuffers")?[0],
                );
            }
            out.push(list[*used]);
            *used += 1;
        }
        Ok(out)
    }

    /// Frees everything of the slot; nothing of it may be pending.
    pub(in crate::graph) fn destroy(&mut self, device: &ash::Device) {
        self.transients = None;
        self.readbacks.clear();
        if let Some(profile) = self.profile.take() {
            profile.destroy(device);
        }
        // SAFETY: nothing of this slot is pending any more.
        unsafe {
            for pool in self.retained.drain(..) {
                device.destroy_descriptor_pool(pool, None);
            }
            if self.fence != vk::Fence::null() {
                device.destroy_fence(self.fence, None);
            }
            if self.acquired != vk::Semaphore::null() {
                device.destroy_semaphore(self.acquired, None);
            }
            device.destroy_command_pool(self.pool, None);
        }
        self.arena = None;
        self.workers.destroy(device);
    }
}

pub(in crate::graph) fn wait_slot(device: &ash::Device, slot: &mut FrameSlot) -> Result<()> {
    if slot.pending {
        // SAFETY: the fence was submitted with the slot's last frame.
        unsafe { device.wait_for_fences(&[slot.fence], true, u64::MAX) }.vk("vkWaitForFences")?;
        // SAFETY: the fence is signaled and no longer in use.
        unsafe { device.reset_fences(&[slot.fence]) }.vk("vkResetFences")?;
        slot.pending = false;
        if let Some(profile) = &mut slot.profile {
            profile.collect(device);
        }
    }
    slot.held.clear();
    slot.pipelines.clear();
    for pool in slot.retained.drain(..) {
        // SAFETY: the frame that used the pool's set has finished.
        unsafe { device.destroy_descriptor_pool(pool, None) };
    }
    Ok(())
}

/// Submits a frame's command buffers (`cmds`, one a submission) in order:
/// each waits for the other lane's timeline value it needs and signals its
/// own; the first async one also waits for the previous frame's main lane
/// (history images and imports cross frames); the first main one waits for
/// the swapchain acquire and the last main one signals the present and the
/// frame's fence. One submission and no timelines: today's single submit.
pub(in crate::graph) fn submit_frame(
    shared: &Shared,
    (submissions, cmds): (&[Submission], &[vk::CommandBuffer]),
    present: Option<&PresentSync>,
    timelines: Option<([vk::Semaphore; 2], &mut [u64; 2])>,
    fence: vk::Fence,
) -> Result<()> {
    let device = shared.device();
    let last_main = submissions.iter().rposition(|s| s.lane == Lane::Main);
    let first_main = submissions.iter().position(|s| s.lane == Lane::Main);
    let first_async = submissions.iter().position(|s| s.lane == Lane::Async);
    let base = timelines.as_ref().map_or([0, 0], |(_, v)| **v);
    for (i, (sub, &cmd)) in submissions.iter().zip(cmds).enumerate() {
        let lane = (sub.lane == Lane::Async) as usize;
        let mut waits = Vec::new();
        let mut signals = Vec::new();
        if let (true, Some(sync)) = (Some(i) == first_main, present) {
            waits.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(sync.wait)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        if let Some((t, _)) = &timelines {
            let other = 1 - lane;
            let mut wait = sub.wait.map(|v| base[other] + v);
            if Some(i) == first_async && base[0] > 0 {
                wait = Some(wait.map_or(base[0], |w| w.max(base[0])));
            }
            if let Some(value) = wait {
                waits.push(
                    vk::SemaphoreSubmitInfo::default()
                        .semaphore(t[other])
                        .value(value)
                        .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
                );
            }
            signals.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(t[lane])
                    .value(base[lane] + sub.value)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        let last = Some(i) == last_main;
        let queue = match (&shared.async_queue, sub.lane) {
            (Some(q), Lane::Async) => &q.queue,
            _ => &shared.queue,
        };
        let queue = queue.lock().unwrap_or_else(|p| p.into_inner());
        // The frame timeline's next serial, taken under the main queue's
        // lock so serials reach the queue in order.
        let serial = last.then(|| shared.frames.next());
        if let Some((semaphore, value)) = serial {
            signals.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(semaphore)
                    .value(value)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        if let (true, Some(sync)) = (last, present) {
            signals.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(sync.signal)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        let infos = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&infos)
            .wait_semaphore_infos(&waits)
            .signal_semaphore_infos(&signals)];
        let fence = if last { fence } else { vk::Fence::null() };
        // SAFETY: the queue is locked; the buffer is fully recorded; waits
        // name values signalled by earlier submissions (or frames); the
        // fence is unsignaled (reset when last waited for).
        unsafe { device.queue_submit2(*queue, &submit, fence) }.vk("vkQueueSubmit2")?;
        if let Some((_, value)) = serial {
            shared.frames.mark_submitted(value);
        }
    }
    if let Some((_, values)) = timelines {
        for sub in submissions {
            let lane = (sub.lane == Lane::Async) as usize;
            values[lane] = values[lane].max(base[lane] + sub.value);
        }
    }
    Ok(())
}

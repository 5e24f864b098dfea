//! One frame in flight: its command pool and buffer, fence, transients,
//! readbacks, and what it holds until the device has finished with it.

use std::sync::Arc;

use ash::vk;

use super::declare::ResourceId;
use super::parallel::Workers;
use super::transients::Transients;
use crate::error::{Result, VkContext};
use crate::memory::Buffer;

pub(super) struct FrameSlot {
    pub(super) pool: vk::CommandPool,
    pub(super) cmd: vk::CommandBuffer,
    pub(super) fence: vk::Fence,
    pub(super) pending: bool,
    pub(super) transients: Option<Transients>,
    pub(super) readbacks: Vec<(ResourceId, Buffer)>,
    /// Descriptor pools of sets retained by the slot's frame.
    pub(super) retained: Vec<vk::DescriptorPool>,
    /// Signalled by the swapchain acquire of this slot's frame (made on the
    /// first acquire).
    pub(super) acquired: vk::Semaphore,
    /// Swapchain images the slot's frame renders to, held until it ends.
    pub(super) held: Vec<Arc<crate::memory::Image>>,
    /// Pipelines the slot's frame binds, held until it ends.
    pub(super) pipelines: Vec<Arc<crate::pipeline::GraphicsPipeline>>,
    /// Timestamp queries, when profiling.
    pub(super) profile: Option<super::profile::SlotProfile>,
    /// The slot's uniform arena: every declared draw's uniform data of its
    /// frame, in one host-visible buffer (grown when a frame needs more).
    pub(super) arena: Option<Buffer>,
    /// The recording threads' command pools.
    pub(super) workers: Workers,
}

/// The semaphores of a presented frame's submission.
pub(super) struct PresentSync {
    pub(super) wait: vk::Semaphore,
    pub(super) signal: vk::Semaphore,
}

impl FrameSlot {
    /// A slot with its own command pool on `queue_family`.
    pub(super) fn new(device: &ash::Device, queue_family: u32) -> Result<FrameSlot> {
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
            workers: Workers::default(),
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

    /// Frees everything of the slot; nothing of it may be pending.
    pub(super) fn destroy(&mut self, device: &ash::Device) {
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

pub(super) fn wait_slot(device: &ash::Device, slot: &mut FrameSlot) -> Result<()> {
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

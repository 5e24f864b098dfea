//! One-shot submissions: record a command buffer, submit it, wait for it.
//! (On `Context`, but here with the recorder it records through, so that
//! the device layer does not reach up to the recording layer.)

use ash::vk;

use super::Recorder;
use crate::context::Context;
use crate::error::{Result, VkContext};

impl Context {
    /// Records commands into a fresh command buffer, submits it to the queue
    /// and waits until the device has finished it. Everything `record`
    /// borrows stays alive until then. In strict mode
    /// ([`ContextDesc::strict`](crate::ContextDesc::strict)), a validation
    /// error while it is recorded or submitted is its
    /// [`Error::Validation`](crate::Error::Validation).
    pub fn submit<R>(&self, record: impl FnOnce(&mut Recorder<'_>) -> Result<R>) -> Result<R> {
        let mark = self.shared.strict_mark();
        let value = self.submit_inner(record)?;
        self.shared.strict_check(mark, "Context::submit")?;
        Ok(value)
    }

    fn submit_inner<R>(&self, record: impl FnOnce(&mut Recorder<'_>) -> Result<R>) -> Result<R> {
        let shared = &*self.shared;
        let device = shared.device();
        let pool = shared
            .command_pool
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        let alloc_info = vk::CommandBufferAllocateInfo::default()
            .command_pool(*pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is locked for the whole recording and submission.
        let cmd = unsafe { device.allocate_command_buffers(&alloc_info) }
            .vk("vkAllocateCommandBuffers")?[0];
        let guard = OneShot {
            device,
            pool: *pool,
            cmd,
            fence: vk::Fence::null(),
        };
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: `cmd` is a fresh primary command buffer.
        unsafe { device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
        let mut recorder = Recorder::new(shared, cmd);
        let value = record(&mut recorder)?;
        recorder.finish();
        // SAFETY: recording has ended without error.
        unsafe { device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
        let mut guard = guard;
        // SAFETY: plain fence creation.
        guard.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .vk("vkCreateFence")?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        shared.submit_fault("vkQueueSubmit2")?;
        {
            let queue = shared.queue.lock().unwrap_or_else(|p| p.into_inner());
            // SAFETY: the queue is locked; `cmd` is fully recorded.
            unsafe { device.queue_submit2(*queue, &submit, guard.fence) }.vk("vkQueueSubmit2")?;
        }
        // SAFETY: the fence was just submitted with the work.
        unsafe { device.wait_for_fences(&[guard.fence], true, u64::MAX) }.vk("vkWaitForFences")?;
        drop(guard);
        drop(pool);
        Ok(value)
    }
}

/// Frees a one-shot command buffer and its fence, on success and error paths.
struct OneShot<'a> {
    device: &'a ash::Device,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl Drop for OneShot<'_> {
    fn drop(&mut self) {
        // SAFETY: either the fence was waited for, or the buffer was never
        // submitted (or the submit failed); in the rare case of a failed
        // wait, idle the device first so nothing in flight is freed.
        unsafe {
            if self.fence != vk::Fence::null() {
                if self.device.get_fence_status(self.fence) != Ok(true) {
                    let _ = self.device.device_wait_idle();
                }
                self.device.destroy_fence(self.fence, None);
            }
            self.device.free_command_buffers(self.pool, &[self.cmd]);
        }
    }
}

//! Frames in flight and the resources they may use.
//!
//! Every runner frame's last submission signals the context's frame
//! timeline with the next serial. A resource notes the serial submitted
//! when it was made; when it is dropped (or written through `&mut`) after
//! a later frame was submitted, it first waits for the frames submitted
//! since, which are the only ones that can use it. So a `GraphRunner`
//! borrows the resources of a graph for one `run` only, not for its whole
//! life, and dropping a resource a frame in flight still reads is safe.

use std::sync::atomic::{AtomicU64, Ordering};

use ash::vk;

use crate::error::{Result, VkContext};

/// The frame timeline and the last serial submitted on it.
pub(crate) struct FrameSerials {
    semaphore: vk::Semaphore,
    submitted: AtomicU64,
}

impl FrameSerials {
    /// A timeline semaphore at 0.
    pub fn new(device: &ash::Device) -> Result<Self> {
        let mut kind = vk::SemaphoreTypeCreateInfo::default()
            .semaphore_type(vk::SemaphoreType::TIMELINE)
            .initial_value(0);
        let info = vk::SemaphoreCreateInfo::default().push_next(&mut kind);
        // SAFETY: a valid create info; timelineSemaphore is enabled.
        let semaphore = unsafe { device.create_semaphore(&info, None) }
            .vk("vkCreateSemaphore (frame timeline)")?;
        Ok(FrameSerials {
            semaphore,
            submitted: AtomicU64::new(0),
        })
    }

    /// The serial of the newest frame submitted (0: none yet). A resource
    /// made now can be used only by frames with a greater serial.
    pub fn submitted(&self) -> u64 {
        self.submitted.load(Ordering::Acquire)
    }

    /// The serial of the newest frame the device has finished (0: none, or
    /// a lost device).
    pub fn completed(&self, device: &ash::Device) -> u64 {
        // SAFETY: the semaphore is a live timeline of this device.
        unsafe { device.get_semaphore_counter_value(self.semaphore) }.unwrap_or(0)
    }

    /// The semaphore and value the next frame's last submission signals.
    /// Called with the main queue locked, and followed by
    /// [`FrameSerials::mark_submitted`] under the same lock, so the values
    /// reach the queue in increasing order.
    pub fn next(&self) -> (vk::Semaphore, u64) {
        (self.semaphore, self.submitted() + 1)
    }

    /// Records that the frame signalling `value` was submitted.
    pub fn mark_submitted(&self, value: u64) {
        self.submitted.store(value, Ordering::Release);
    }

    /// Waits for every frame submitted after serial `born` to finish (at
    /// once when none was). A lost device ends the wait; what follows
    /// reports it.
    pub fn wait_since(&self, device: &ash::Device, born: u64) {
        let target = self.submitted();
        if target <= born {
            return;
        }
        let semaphores = [self.semaphore];
        let values = [target];
        let info = vk::SemaphoreWaitInfo::default()
            .semaphores(&semaphores)
            .values(&values);
        // SAFETY: the semaphore is a live timeline of this device, and the
        // value was submitted, so the wait ends.
        if let Err(e) = unsafe { device.wait_semaphores(&info, u64::MAX) } {
            log::error!("lanterna: waiting for frames in flight: {e}");
        }
    }

    /// Destroys the semaphore; the device is idle.
    pub fn destroy(&self, device: &ash::Device) {
        // SAFETY: called from the context's drop after waiting for idle.
        unsafe { device.destroy_semaphore(self.semaphore, None) };
    }
}

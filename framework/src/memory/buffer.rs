//! Buffers and their memory.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;

use super::block::MemoryBlock;
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};

/// Where a resource's memory lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryLocation {
    /// Device-local; the host cannot map it.
    GpuOnly,
    /// Host-visible, written by the host and read by the device (staging,
    /// per-frame uniforms).
    CpuToGpu,
    /// Host-visible and cached, written by the device and read by the host
    /// (readback).
    GpuToCpu,
}

impl MemoryLocation {
    fn to_allocator(self) -> gpu_allocator::MemoryLocation {
        match self {
            MemoryLocation::GpuOnly => gpu_allocator::MemoryLocation::GpuOnly,
            MemoryLocation::CpuToGpu => gpu_allocator::MemoryLocation::CpuToGpu,
            MemoryLocation::GpuToCpu => gpu_allocator::MemoryLocation::GpuToCpu,
        }
    }
}

/// How to create a [`Buffer`].
#[derive(Debug, Clone)]
pub struct BufferDesc<'a> {
    /// A name for the allocator's reports and for error messages.
    pub name: &'a str,
    /// Size in bytes; at least 1.
    pub size: u64,
    /// How the buffer is used.
    pub usage: vk::BufferUsageFlags,
    /// Where its memory lives.
    pub location: MemoryLocation,
}

/// A Vulkan buffer with its memory. Destroyed, and its memory freed, when
/// dropped.
pub struct Buffer {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Buffer,
    uid: u64,
    allocation: Option<Allocation>,
    size: u64,
    usage: vk::BufferUsageFlags,
    location: MemoryLocation,
    name: String,
    _block: Option<Arc<MemoryBlock>>,
    /// Serialises host writes through `&self` ([`Buffer::update`]) with
    /// each other and with reads.
    host: std::sync::Mutex<()>,
}

impl std::fmt::Debug for Buffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Buffer")
            .field("name", &self.name)
            .field("size", &self.size)
            .finish()
    }
}

impl Buffer {
    /// Creates a buffer and binds fresh memory to it.
    pub fn new(ctx: &Context, desc: &BufferDesc<'_>) -> Result<Self> {
        Self::create(ctx, desc, None)
    }

    /// Creates a device-local buffer bound into `block` at `offset`
    /// (aliasing). `desc.location` must be `GpuOnly`.
    pub fn new_in_block(
        ctx: &Context,
        desc: &BufferDesc<'_>,
        block: &Arc<MemoryBlock>,
        offset: u64,
    ) -> Result<Self> {
        if desc.location != MemoryLocation::GpuOnly {
            return Err(Error::InvalidInput {
                what: format!("buffer '{}'", desc.name),
                why: "only GpuOnly buffers live in memory blocks".to_string(),
            });
        }
        Self::create(ctx, desc, Some((block, offset)))
    }

    fn create(
        ctx: &Context,
        desc: &BufferDesc<'_>,
        block: Option<(&Arc<MemoryBlock>, u64)>,
    ) -> Result<Self> {
        if desc.size == 0 {
            return Err(Error::InvalidInput {
                what: format!("buffer '{}'", desc.name),
                why: "size is 0; a buffer holds at least one byte".to_string(),
            });
        }
        let shared = ctx.shared.clone();
        let device = shared.device();
        let info = vk::BufferCreateInfo::default()
            .size(desc.size)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        // From here on, dropping `buffer` cleans up whatever was made.
        let mut buffer = Buffer {
            born: shared.born(),
            shared: shared.clone(),
            raw,
            uid: super::next_uid(),
            allocation: None,
            size: desc.size,
            usage: desc.usage,
            location: desc.location,
            name: desc.name.to_string(),
            _block: block.map(|(b, _)| b.clone()),
            host: std::sync::Mutex::new(()),
        };
        // SAFETY: `raw` is a live buffer of this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        if let Some((block, offset)) = block {
            let (memory, at) =
                block.bind_point(offset, &requirements, &format!("buffer '{}'", desc.name))?;
            // SAFETY: `bind_point` checked size, alignment and memory type.
            unsafe { device.bind_buffer_memory(raw, memory, at) }.vk("vkBindBufferMemory")?;
            return Ok(buffer);
        }
        let allocation =
            shared.allocate(desc.name, requirements, desc.location.to_allocator(), true)?;
        // SAFETY: the allocation satisfies the buffer's requirements and
        // neither is bound yet.
        let bound =
            unsafe { device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        buffer.allocation = Some(allocation);
        bound.vk("vkBindBufferMemory")?;
        Ok(buffer)
    }

    /// The Vulkan handle, for code inside the framework.
    /// This buffer's identity, never shared with another buffer.
    pub(crate) fn uid(&self) -> u64 {
        self.uid
    }

    pub(crate) fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// The newest frame serial submitted now: frames up to it may have
    /// read the buffer.
    pub(crate) fn born_now(&self) -> u64 {
        self.shared.born()
    }

    /// The buffer's device address (`vkGetBufferDeviceAddress`), for a
    /// buffer made with `SHADER_DEVICE_ADDRESS` on a device with buffer
    /// device addresses.
    pub fn device_address(&self) -> u64 {
        // SAFETY: a live buffer of this device; its memory is bound. A
        // buffer made without SHADER_DEVICE_ADDRESS is a validation error
        // (the callers inside Lanterna ask for it).
        unsafe {
            self.shared
                .device()
                .get_buffer_device_address(&vk::BufferDeviceAddressInfo::default().buffer(self.raw))
        }
    }

    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// How the buffer may be used (what it was created with).
    pub fn usage(&self) -> vk::BufferUsageFlags {
        self.usage
    }

    /// The name given at creation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Writes `data` at `offset` into a host-visible buffer.
    ///
    /// When a frame submitted since the buffer was made may still read it,
    /// this waits for that frame first (so a buffer written every frame
    /// stalls the frames in flight: give per-frame data with
    /// [`Draw::uniform_data`](crate::graph::Draw::uniform_data), or keep one
    /// buffer a frame slot and [`Buffer::update`] it).
    pub fn write(&mut self, offset: u64, data: &[u8]) -> Result<()> {
        self.shared.wait_frames_since(self.born);
        self.update(offset, data)
    }

    /// Writes `data` at `offset` into a host-visible buffer that frames
    /// borrow (a per-frame uniform buffer). No frame the device is still
    /// running may read these bytes: keep one buffer per frame in flight and
    /// update the one of [`GraphRunner::next_slot`](crate::graph::GraphRunner::next_slot)
    /// after [`GraphRunner::acquire`](crate::graph::GraphRunner::acquire) or
    /// [`GraphRunner::wait_next_slot`](crate::graph::GraphRunner::wait_next_slot).
    pub fn update(&self, offset: u64, data: &[u8]) -> Result<()> {
        self.check_host_access()?;
        let end = offset.saturating_add(data.len() as u64);
        if end > self.size {
            return Err(Error::SizeMismatch {
                what: format!("write into buffer '{}' at offset {offset}", self.name),
                given: data.len() as u64,
                expected: self.size.saturating_sub(offset),
            });
        }
        let ptr = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_ptr())
            .ok_or_else(|| not_mapped(&self.name))?;
        let _host = self.host.lock().unwrap_or_else(|p| p.into_inner());
        // SAFETY: the mapping covers `size` bytes and `offset..end` lies in
        // it; no Rust reference into the mapping exists while `self` is
        // borrowed shared (reads copy out under the same lock).
        unsafe {
            std::ptr::copy_nonoverlapping(
                data.as_ptr(),
                (ptr.as_ptr() as *mut u8).add(offset as usize),
                data.len(),
            );
        }
        self.sync_host(false)
    }

    /// Lets `write` fill the first `len` bytes of a host-visible buffer in
    /// place (what [`Buffer::update`] copies, without the copy). Frames in
    /// flight must not read them, as for `update`.
    pub(crate) fn update_with(&self, len: u64, write: impl FnOnce(&mut [u8])) -> Result<()> {
        self.check_host_access()?;
        if len > self.size {
            return Err(Error::SizeMismatch {
                what: format!("write into buffer '{}'", self.name),
                given: len,
                expected: self.size,
            });
        }
        let ptr = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_ptr())
            .ok_or_else(|| not_mapped(&self.name))?;
        let _host = self.host.lock().unwrap_or_else(|p| p.into_inner());
        // SAFETY: the mapping covers `size` >= `len` bytes; while the host
        // lock is held no other Rust reference into the mapping exists (reads
        // and writes take the same lock), and the device does not read
        // these bytes now (the caller's contract).
        let bytes =
            unsafe { std::slice::from_raw_parts_mut(ptr.as_ptr() as *mut u8, len as usize) };
        write(bytes);
        self.sync_host(false)
    }

    /// The contents of a host-visible buffer.
    pub fn read(&self) -> Result<Vec<u8>> {
        self.check_host_access()?;
        let _host = self.host.lock().unwrap_or_else(|p| p.into_inner());
        self.sync_host(true)?;
        let allocation = self
            .allocation
            .as_ref()
            .ok_or_else(|| not_mapped(&self.name))?;
        let slice = allocation
            .mapped_slice()
            .ok_or_else(|| not_mapped(&self.name))?;
        Ok(slice[..self.size as usize].to_vec())
    }

    /// Host access follows the location asked for, not what the device
    /// happens to give (on lavapipe all memory is host-visible): code that
    /// maps a `GpuOnly` buffer would break on a discrete GPU.
    fn check_host_access(&self) -> Result<()> {
        match self.location {
            MemoryLocation::GpuOnly => Err(not_mapped(&self.name)),
            MemoryLocation::CpuToGpu | MemoryLocation::GpuToCpu => Ok(()),
        }
    }

    /// Where the buffer's memory lives.
    pub fn location(&self) -> MemoryLocation {
        self.location
    }

    /// Flushes host writes (`invalidate == false`) or invalidates host
    /// caches before a read, when the memory is not host-coherent.
    fn sync_host(&self, invalidate: bool) -> Result<()> {
        let Some(allocation) = &self.allocation else {
            return Ok(());
        };
        if allocation
            .memory_properties()
            .contains(vk::MemoryPropertyFlags::HOST_COHERENT)
        {
            return Ok(());
        }
        let atom = self.shared.info.limits.non_coherent_atom_size.max(1);
        // SAFETY: the allocation is live and persistently mapped by the
        // allocator, which maps whole blocks, so the rounded range is mapped.
        unsafe {
            let range = vk::MappedMemoryRange::default()
                .memory(allocation.memory())
                .offset(allocation.offset() / atom * atom)
                .size(vk::WHOLE_SIZE);
            let device = self.shared.device();
            if invalidate {
                device
                    .invalidate_mapped_memory_ranges(&[range])
                    .vk("vkInvalidateMappedMemoryRanges")
            } else {
                device
                    .flush_mapped_memory_ranges(&[range])
                    .vk("vkFlushMappedMemoryRanges")
            }
        }
    }
}

fn not_mapped(name: &str) -> Error {
    Error::InvalidInput {
        what: format!("buffer '{name}'"),
        why: "its memory is not host-visible; create it with MemoryLocation::CpuToGpu or GpuToCpu"
            .to_string(),
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // Frames submitted since it was made may still use it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: one-shot submissions are waited for before `submit`
        // returns, and the frames that could use it were waited for above.
        unsafe { self.shared.device().destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            if let Err(e) = self.shared.allocator().free(allocation) {
                log::error!("freeing buffer '{}': {e}", self.name);
            }
        }
    }
}

//! Device memory: buffers and images allocated through gpu-allocator, uploads
//! through a staging buffer and readback to the host.

mod acceleration;
mod block;
mod buffer;
mod format;
mod image;
mod sampler;

/// A process-wide identity for a buffer, image or sampler: never reused,
/// unlike Vulkan handles, so a cache keyed by it (the render graph's
/// persistent descriptor sets) cannot mistake a new object for a freed one.
pub(crate) fn next_uid() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

pub use acceleration::{AccelerationLevel, AccelerationStructure};
pub(crate) use acceleration::{CompactionQuery, Contents};
pub use block::MemoryBlock;
pub use buffer::{Buffer, BufferDesc, MemoryLocation};
pub use format::{aspect_of, texel_size};
pub use image::{Image, ImageDesc};
pub use sampler::{Sampler, SamplerDesc};

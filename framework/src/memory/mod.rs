//! Device memory: buffers and images allocated through gpu-allocator, uploads
//! through a staging buffer and readback to the host.

mod block;
mod buffer;
mod format;
mod image;
mod sampler;

pub use block::MemoryBlock;
pub use buffer::{Buffer, BufferDesc, MemoryLocation};
pub use format::{aspect_of, texel_size};
pub use image::{Image, ImageDesc};
pub use sampler::{Sampler, SamplerDesc};

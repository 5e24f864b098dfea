//! A block of device memory that several resources are bound into at
//! offsets: how the render graph aliases transients.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;

use crate::context::{Context, Shared};
use crate::error::{Error, Result};

/// Device-local memory from gpu-allocator, shared (through `Arc`) by the
/// images and buffers bound into it. Freed when the last of them is gone.
pub struct MemoryBlock {
    pub(crate) shared: Arc<Shared>,
    allocation: Option<Allocation>,
    size: u64,
    type_bits: u32,
    name: String,
}

impl std::fmt::Debug for MemoryBlock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MemoryBlock")
            .field("name", &self.name)
            .field("size", &self.size)
            .finish()
    }
}

impl MemoryBlock {
    /// `size` bytes aligned to `alignment`, in a memory type among
    /// `type_bits`.
    pub fn new(
        ctx: &Context,
        name: &str,
        size: u64,
        alignment: u64,
        type_bits: u32,
    ) -> Result<Arc<Self>> {
        let requirements = vk::MemoryRequirements {
            size: size.max(1),
            alignment: alignment.max(1),
            memory_type_bits: type_bits,
        };
        let allocation = ctx.shared.allocate(
            name,
            requirements,
            gpu_allocator::MemoryLocation::GpuOnly,
            false,
        )?;
        Ok(Arc::new(MemoryBlock {
            shared: ctx.shared.clone(),
            allocation: Some(allocation),
            size,
            type_bits,
            name: name.to_string(),
        }))
    }

    /// Bytes in the block.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// The memory and the block's offset in it, after checking that
    /// `requirements` fit at `offset`.
    pub(crate) fn bind_point(
        &self,
        offset: u64,
        requirements: &vk::MemoryRequirements,
        what: &str,
    ) -> Result<(vk::DeviceMemory, u64)> {
        let allocation = self
            .allocation
            .as_ref()
            .ok_or_else(|| Error::InvalidInput {
                what: what.to_string(),
                why: "the memory block was freed".to_string(),
            })?;
        let base = allocation.offset() + offset;
        let fits = offset + requirements.size <= self.size
            && base.is_multiple_of(requirements.alignment.max(1))
            && requirements.memory_type_bits & self.type_bits != 0;
        if !fits {
            return Err(Error::InvalidInput {
                what: what.to_string(),
                why: format!(
                    "needs {} bytes aligned to {} (types {:#x}) at offset {offset}, but block '{}' has {} bytes (types {:#x})",
                    requirements.size, requirements.alignment, requirements.memory_type_bits, self.name, self.size, self.type_bits
                ),
            });
        }
        // SAFETY: the allocation is live as long as `self`.
        Ok((unsafe { allocation.memory() }, base))
    }
}

impl Drop for MemoryBlock {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            if let Err(e) = self.shared.allocator().free(a) {
                log::error!("freeing memory block '{}': {e}", self.name);
            }
        }
    }
}

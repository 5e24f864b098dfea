//! Running a compute pipeline on one storage buffer, as the
//! specialization and GLSL tests do: the buffer (set 0, binding 0) filled
//! with `input`, `groups` workgroups dispatched, the buffer read back.

use lanterna::{vk, Buffer, BufferDesc, ComputePipeline, Context, MemoryLocation, Result};

/// Dispatches `pipeline` over a host-visible storage buffer holding
/// `input` (set 0, binding 0) and returns its bytes afterwards.
pub fn run_on_buffer(
    ctx: &Context,
    pipeline: &ComputePipeline,
    input: &[u8],
    groups: u32,
) -> Result<Vec<u8>> {
    let mut buffer = Buffer::new(
        ctx,
        &BufferDesc {
            name: "values",
            size: input.len() as u64,
            usage: vk::BufferUsageFlags::STORAGE_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    buffer.write(0, input)?;
    let set = pipeline
        .descriptor_set(ctx, 0)
        .buffer((0u32, 0u32), &buffer)?
        .build()?;
    ctx.submit(|rec| {
        let mut c = rec.compute(pipeline);
        c.bind_descriptor_set(&set)?;
        c.dispatch(groups, 1, 1);
        Ok(())
    })?;
    buffer.read()
}

/// `bytes` as native-endian 4-byte words of type `T` (u32, f32, ...).
pub fn words<T: bytemuck::Pod>(bytes: &[u8]) -> Vec<T> {
    bytes
        .chunks_exact(4)
        .map(|c| bytemuck::pod_read_unaligned(c))
        .collect()
}

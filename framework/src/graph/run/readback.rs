//! A frame's readback buffers: one host-visible buffer for each live
//! `Output::Readback` resource, sized for its texels or bytes, that the
//! frame's last submission copies into and the runner reads after its wait.

use ash::vk;

use crate::context::Context;
use crate::error::Result;
use crate::graph::compile::plan::Plan;
use crate::graph::declare::desc::{GraphDesc, Output, ResourceId, ResourceKind};
use crate::memory::{Buffer, BufferDesc, MemoryLocation};

/// The buffers, by resource, for the outputs read back this frame.
pub(in crate::graph) fn readback_buffers(
    ctx: &Context,
    desc: &GraphDesc,
    plan: &Plan,
) -> Result<Vec<(ResourceId, Buffer)>> {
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
                ctx,
                &BufferDesc {
                    name: &name,
                    size,
                    usage: vk::BufferUsageFlags::TRANSFER_DST,
                    location: MemoryLocation::GpuToCpu,
                },
            )?,
        ));
    }
    Ok(readbacks)
}

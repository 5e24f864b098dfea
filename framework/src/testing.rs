//! Deliberate rule-breaking, for tests that prove the validation harness
//! catches what it must. Compiled only with the `testing` feature.

use ash::vk;

use crate::context::Context;

/// Calls `vkCreateBuffer` with a size of 0, which breaks
/// `VUID-VkBufferCreateInfo-size-00912`. The validation layer reports it (and
/// does not pass the call on); without the layer the driver may create a
/// buffer, which is destroyed at once.
pub fn provoke_validation_error(ctx: &Context) {
    let info = vk::BufferCreateInfo::default()
        .size(0)
        .usage(vk::BufferUsageFlags::VERTEX_BUFFER)
        .sharing_mode(vk::SharingMode::EXCLUSIVE);
    let device = ctx.shared.device();
    // SAFETY: deliberately invalid create info, the point of this function;
    // the layer rejects it before the driver sees it. Any buffer the driver
    // returns anyway is destroyed immediately.
    unsafe {
        if let Ok(buffer) = device.create_buffer(&info, None) {
            device.destroy_buffer(buffer, None);
        }
    }
}

/// The VUID that [`provoke_validation_error`] breaks.
pub const PROVOKED_VUID: &str = "VUID-VkBufferCreateInfo-size-00912";

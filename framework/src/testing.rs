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

/// Records two clears of one image with no barrier between them, a
/// write-after-write hazard that synchronization validation reports as
/// `SYNC-HAZARD-WRITE-AFTER-WRITE`. The commands themselves are valid, so
/// without synchronization validation nothing is reported.
pub fn provoke_sync_hazard(ctx: &Context) -> crate::Result<()> {
    use crate::commands::ResourceState;
    use crate::memory::{Image, ImageDesc};

    let image = Image::new(
        ctx,
        &ImageDesc::new_2d(
            "sync hazard",
            vk::Format::R8G8B8A8_UNORM,
            4,
            4,
            vk::ImageUsageFlags::TRANSFER_DST,
        ),
    )?;
    let general = ResourceState {
        layout: vk::ImageLayout::GENERAL,
        stage: vk::PipelineStageFlags2::CLEAR,
        access: vk::AccessFlags2::TRANSFER_WRITE,
    };
    ctx.submit(|rec| {
        rec.transition(&image, ResourceState::UNDEFINED, general);
        let color = vk::ClearColorValue { float32: [1.0; 4] };
        let range = [image.full_range()];
        // SAFETY: valid commands on a live image in GENERAL layout; only the
        // missing barrier between them is wrong, on purpose.
        unsafe {
            rec.device().cmd_clear_color_image(
                rec.raw(),
                image.raw(),
                vk::ImageLayout::GENERAL,
                &color,
                &range,
            );
            rec.device().cmd_clear_color_image(
                rec.raw(),
                image.raw(),
                vk::ImageLayout::GENERAL,
                &color,
                &range,
            );
        }
        Ok(())
    })
}

/// Creates a raw `VkBuffer` and never destroys it. The validation layer's
/// object tracker reports it when the device is destroyed
/// ([`LEAK_VUID`]); this proves teardown leaks are caught.
pub fn leak_a_buffer(ctx: &Context) -> crate::Result<()> {
    use crate::error::VkContext;
    let info = vk::BufferCreateInfo::default()
        .size(256)
        .usage(vk::BufferUsageFlags::VERTEX_BUFFER)
        .sharing_mode(vk::SharingMode::EXCLUSIVE);
    // SAFETY: a valid buffer; leaking it is the point, and the device's
    // destruction reclaims it.
    unsafe { ctx.shared.device().create_buffer(&info, None) }.vk("vkCreateBuffer")?;
    Ok(())
}

/// The VUID the layer reports for an object left alive at vkDestroyDevice.
pub const LEAK_VUID: &str = "VUID-vkDestroyDevice-device-00378";

/// Plans compiled by any runner of this process while capturing is on,
/// with the graphs they came from.
static CAPTURED: std::sync::Mutex<Option<Vec<(crate::graph::GraphDesc, crate::graph::Plan)>>> =
    std::sync::Mutex::new(None);

/// Starts keeping every plan a [`GraphRunner`](crate::graph::GraphRunner)
/// compiles (for tests that check every plan a program makes).
pub fn capture_plans() {
    let mut c = CAPTURED.lock().unwrap_or_else(|p| p.into_inner());
    c.get_or_insert_with(Vec::new);
    crate::graph::set_plan_observer(Some(record_plan));
}

/// The plans kept since [`capture_plans`], which stops keeping them.
pub fn captured_plans() -> Vec<(crate::graph::GraphDesc, crate::graph::Plan)> {
    let mut c = CAPTURED.lock().unwrap_or_else(|p| p.into_inner());
    crate::graph::set_plan_observer(None);
    c.take().unwrap_or_default()
}

/// Keeps a runner's newly compiled plan while capturing.
fn record_plan(desc: &crate::graph::GraphDesc, plan: &crate::graph::Plan) {
    let mut c = CAPTURED.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(list) = c.as_mut() {
        list.push((desc.clone(), plan.clone()));
    }
}

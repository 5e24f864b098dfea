//! Offscreen render targets: a color image and a depth image, drawn with
//! dynamic rendering and read back to the host.

use ash::vk;

use crate::commands::{Rendering, ResourceState};
use crate::context::Context;
use crate::error::Result;
use crate::memory::{Image, ImageDesc};

/// The color format of offscreen targets (no sRGB: formulas are evaluated
/// without gamma).
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// The depth format of offscreen targets.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// An offscreen `R8G8B8A8_UNORM` color target with a `D32_SFLOAT` depth
/// buffer.
#[derive(Debug)]
pub struct RenderTarget {
    color: Image,
    depth: Image,
    color_state: ResourceState,
}

impl RenderTarget {
    /// A `width`×`height` target.
    pub fn new(ctx: &Context, width: u32, height: u32) -> Result<Self> {
        let color = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "offscreen color",
                COLOR_FORMAT,
                width,
                height,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
        )?;
        let depth = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "offscreen depth",
                DEPTH_FORMAT,
                width,
                height,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            ),
        )?;
        Ok(RenderTarget {
            color,
            depth,
            color_state: ResourceState::UNDEFINED,
        })
    }

    /// Width and height.
    pub fn extent(&self) -> vk::Extent2D {
        self.color.extent_2d()
    }

    /// Clears color to `clear` and depth to 1.0, then runs `draw` inside one
    /// dynamic-rendering scope, submits and waits.
    pub fn render(
        &mut self,
        ctx: &Context,
        clear: [f32; 4],
        draw: impl FnOnce(&mut Rendering<'_, '_>) -> Result<()>,
    ) -> Result<()> {
        let (color, depth) = (&self.color, &self.depth);
        ctx.submit(|rec| {
            rec.begin_label("offscreen frame");
            // Both are cleared, so their old contents need not be kept.
            rec.transition(
                color,
                ResourceState::UNDEFINED,
                ResourceState::COLOR_ATTACHMENT,
            );
            rec.transition(
                depth,
                ResourceState::UNDEFINED,
                ResourceState::DEPTH_ATTACHMENT,
            );
            let mut rendering = rec.begin_rendering(color, clear, Some(depth));
            let drawn = draw(&mut rendering);
            drop(rendering);
            rec.end_label();
            drawn
        })?;
        self.color_state = ResourceState::COLOR_ATTACHMENT;
        Ok(())
    }

    /// The color image as last rendered.
    pub fn read_color(&self, ctx: &Context) -> Result<image::RgbaImage> {
        ctx.read_rgba8(&self.color, self.color_state)
    }
}

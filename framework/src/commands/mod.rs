//! The safe command recorder: what a closure passed to
//! [`Context::submit`](crate::Context::submit) may record.

use std::ffi::CString;

use ash::vk;

use crate::context::Shared;
use crate::memory::Image;
use crate::pipeline::{ComputePipeline, RayTracingPipeline};

/// Where an image or a buffer stands for synchronization: its layout
/// (ignored for buffers) and the last stage and access that touched it.
/// What a recorder's transitions take, and where an imported graph resource
/// stands when its frame starts (and, for an export, is left).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ResourceState {
    /// The current layout.
    pub layout: vk::ImageLayout,
    /// The pipeline stages of the last access.
    pub stage: vk::PipelineStageFlags2,
    /// The last access.
    pub access: vk::AccessFlags2,
}

impl ResourceState {
    /// Contents undefined (freshly created, or about to be overwritten).
    pub const UNDEFINED: ResourceState = ResourceState {
        layout: vk::ImageLayout::UNDEFINED,
        stage: vk::PipelineStageFlags2::NONE,
        access: vk::AccessFlags2::NONE,
    };

    /// Written as a color attachment.
    pub const COLOR_ATTACHMENT: ResourceState = ResourceState {
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
    };

    /// Read and written as a depth attachment.
    pub const DEPTH_ATTACHMENT: ResourceState = ResourceState {
        layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
        ),
    };

    /// Sampled by fragment shaders.
    pub const SHADER_READ: ResourceState = ResourceState {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };

    /// Source of a copy.
    pub const TRANSFER_SRC: ResourceState = ResourceState {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_READ,
    };
}

/// Records commands into one command buffer. Obtained from
/// [`Context::submit`](crate::Context::submit); everything it references is
/// borrowed for the recording, and the submission completes before the
/// borrows end.
pub struct Recorder<'a> {
    shared: &'a Shared,
    cmd: vk::CommandBuffer,
    open_labels: u32,
    /// What the buffer has bound at the graphics bind point.
    pub(crate) graphics: BindState,
}

impl<'a> Recorder<'a> {
    pub(crate) fn new(shared: &'a Shared, cmd: vk::CommandBuffer) -> Self {
        Recorder {
            shared,
            cmd,
            open_labels: 0,
            graphics: BindState::default(),
        }
    }

    /// Executes `buffers` (secondary command buffers recorded for the open
    /// rendering scope, begun with `secondary`), in order. The bound state
    /// is undefined afterwards.
    pub(crate) fn execute_secondaries(&mut self, buffers: &[vk::CommandBuffer]) {
        if buffers.is_empty() {
            return;
        }
        // SAFETY: the buffers are fully recorded secondaries that continue
        // this rendering scope (formats inherited), and live until the
        // frame has finished.
        unsafe { self.device().cmd_execute_commands(self.cmd, buffers) };
        self.graphics.forget();
        self.graphics.counts.secondary_buffers += buffers.len() as u64;
    }

    /// The graphics commands recorded so far, and the binds skipped
    /// because they changed nothing.
    pub fn counts(&self) -> CommandCounts {
        self.graphics.counts
    }

    pub(crate) fn device(&self) -> &ash::Device {
        self.shared.device()
    }

    pub(crate) fn raw(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// Closes labels left open; called before the buffer ends.
    pub(crate) fn finish(&mut self) {
        while self.open_labels > 0 {
            self.end_label();
        }
    }

    /// Opens a debug-utils label (shown by RenderDoc and in validation
    /// messages). Does nothing without VK_EXT_debug_utils.
    pub fn begin_label(&mut self, name: &str) {
        if let Some(du) = &self.shared.debug_device {
            let name = CString::new(name.replace('\0', " ")).unwrap_or_default();
            let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
            // SAFETY: `cmd` is recording; the label string outlives the call.
            unsafe { du.cmd_begin_debug_utils_label(self.cmd, &label) };
            self.open_labels += 1;
        }
    }

    /// Closes the innermost label opened by [`Recorder::begin_label`].
    pub fn end_label(&mut self) {
        if self.open_labels == 0 {
            return;
        }
        if let Some(du) = &self.shared.debug_device {
            // SAFETY: a label is open on this command buffer.
            unsafe { du.cmd_end_debug_utils_label(self.cmd) };
            self.open_labels -= 1;
        }
    }

    /// Moves `image` (all of its mips and layers) from `from` to `to`: one
    /// synchronization2 barrier with the layout transition.
    pub fn transition(&mut self, image: &Image, from: ResourceState, to: ResourceState) {
        self.transition_range(image, image.full_range(), from, to);
    }

    /// Moves subresources `range` of `image` from `from` to `to`: one
    /// synchronization2 barrier with the layout transition (a mip chain
    /// made level by level moves one level at a time).
    pub fn transition_range(
        &mut self,
        image: &Image,
        range: vk::ImageSubresourceRange,
        from: ResourceState,
        to: ResourceState,
    ) {
        let barrier = vk::ImageMemoryBarrier2::default()
            .src_stage_mask(from.stage)
            .src_access_mask(from.access)
            .dst_stage_mask(to.stage)
            .dst_access_mask(to.access)
            .old_layout(from.layout)
            .new_layout(to.layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image.raw())
            .subresource_range(range);
        let barriers = [barrier];
        let dep = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: `cmd` is recording outside a render pass instance; the image
        // is borrowed for the recording.
        unsafe { self.device().cmd_pipeline_barrier2(self.cmd, &dep) };
    }

    /// Binds `pipeline` for dispatches; the returned scope binds sets, sets
    /// push constants and dispatches.
    pub fn compute<'r>(&'r mut self, pipeline: &'r ComputePipeline) -> Compute<'r, 'a> {
        // Push constants pushed for compute may overlap the graphics
        // pipeline's: forget what the graphics state knows of them.
        self.graphics.forget_push();
        // SAFETY: recording outside a render pass; the pipeline outlives it.
        unsafe {
            self.device().cmd_bind_pipeline(
                self.cmd,
                vk::PipelineBindPoint::COMPUTE,
                pipeline.raw(),
            )
        };
        Compute {
            rec: self,
            pipeline,
        }
    }

    /// Binds ray-tracing `pipeline`; the scope binds its sets, pushes and
    /// traces rays.
    pub fn ray_tracing<'r>(&'r mut self, pipeline: &'r RayTracingPipeline) -> Tracing<'r, 'a> {
        // Push constants pushed here may overlap the graphics pipeline's.
        self.graphics.forget_push();
        // SAFETY: recording outside a render pass; the pipeline outlives it.
        unsafe {
            self.device().cmd_bind_pipeline(
                self.cmd,
                vk::PipelineBindPoint::RAY_TRACING_KHR,
                pipeline.raw(),
            )
        };
        Tracing {
            rec: self,
            pipeline,
        }
    }

    /// Clears every level and layer of a color image, which must be in
    /// `TRANSFER_DST_OPTIMAL` (a transfer pass's `copy_dst`).
    pub fn clear_color_image(&mut self, image: &Image, color: [f32; 4]) {
        let value = vk::ClearColorValue { float32: color };
        // SAFETY: the image is borrowed for the recording and, per the
        // graph's barriers, in TRANSFER_DST_OPTIMAL.
        unsafe {
            self.device().cmd_clear_color_image(
                self.cmd,
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &value,
                &[image.full_range()],
            )
        };
    }

    /// Clears every level and layer of a depth (or depth-stencil) image, in
    /// `TRANSFER_DST_OPTIMAL`, to `depth` (and stencil 0).
    pub fn clear_depth_image(&mut self, image: &Image, depth: f32) {
        let value = vk::ClearDepthStencilValue { depth, stencil: 0 };
        // SAFETY: the image is borrowed for the recording and in
        // TRANSFER_DST_OPTIMAL, as its caller's barrier left it.
        unsafe {
            self.device().cmd_clear_depth_stencil_image(
                self.cmd,
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &value,
                &[image.full_range()],
            )
        };
    }

    /// A global memory barrier: `src` work and writes finish and become
    /// visible to `dst` (for work outside the render graph, such as a
    /// compute result read by the host).
    pub fn memory_barrier(
        &mut self,
        src_stage: vk::PipelineStageFlags2,
        src_access: vk::AccessFlags2,
        dst_stage: vk::PipelineStageFlags2,
        dst_access: vk::AccessFlags2,
    ) {
        let barrier = [vk::MemoryBarrier2::default()
            .src_stage_mask(src_stage)
            .src_access_mask(src_access)
            .dst_stage_mask(dst_stage)
            .dst_access_mask(dst_access)];
        self.pipeline_barrier(&[], &[], &barrier);
    }

    /// Records one batch of barriers (the render graph's, per pass).
    pub(crate) fn pipeline_barrier(
        &mut self,
        images: &[vk::ImageMemoryBarrier2<'_>],
        buffers: &[vk::BufferMemoryBarrier2<'_>],
        memory: &[vk::MemoryBarrier2<'_>],
    ) {
        if images.is_empty() && buffers.is_empty() && memory.is_empty() {
            return;
        }
        let dep = vk::DependencyInfo::default()
            .image_memory_barriers(images)
            .buffer_memory_barriers(buffers)
            .memory_barriers(memory);
        // SAFETY: recording outside a render pass; the barriers name live
        // resources borrowed for the recording.
        unsafe { self.device().cmd_pipeline_barrier2(self.cmd, &dep) };
    }

    /// Begins dynamic rendering into `color` (cleared to `clear`) and,
    /// optionally, `depth` (cleared to 1.0). The viewport and scissor cover
    /// the color image. Rendering ends when the returned scope is dropped.
    ///
    /// Both images must already be in their attachment layouts
    /// ([`ResourceState::COLOR_ATTACHMENT`], [`ResourceState::DEPTH_ATTACHMENT`]).
    pub fn begin_rendering<'r>(
        &'r mut self,
        color: &'r Image,
        clear: [f32; 4],
        depth: Option<&'r Image>,
    ) -> Rendering<'r, 'a> {
        let colors = [ColorTarget {
            view: color.view(),
            format: color.format(),
            load: ColorLoad::Clear(clear),
            resolve: None,
        }];
        let depth = depth.map(|d| DepthTarget {
            view: d.view(),
            format: d.format(),
            load: DepthLoadOp::Clear(1.0),
            store: false,
        });
        self.begin_rendering_with(&colors, depth, color.extent_2d(), false)
    }

    /// Begins dynamic rendering into any color attachments and a depth
    /// attachment over `extent`; the render graph's entry point. With
    /// `secondary`, the scope's contents come from secondary command
    /// buffers ([`Recorder::execute_secondaries`]) alone.
    pub(crate) fn begin_rendering_with<'r>(
        &'r mut self,
        colors: &[ColorTarget],
        depth: Option<DepthTarget>,
        extent: vk::Extent2D,
        secondary: bool,
    ) -> Rendering<'r, 'a> {
        let color_att: Vec<_> = colors
            .iter()
            .map(|c| {
                let (load_op, clear) = match c.load {
                    ColorLoad::Clear(v) => (vk::AttachmentLoadOp::CLEAR, v),
                    ColorLoad::Load => (vk::AttachmentLoadOp::LOAD, [0.0; 4]),
                    ColorLoad::DontCare => (vk::AttachmentLoadOp::DONT_CARE, [0.0; 4]),
                };
                let info = vk::RenderingAttachmentInfo::default()
                    .image_view(c.view)
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(load_op)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(vk::ClearValue {
                        color: vk::ClearColorValue { float32: clear },
                    });
                match c.resolve {
                    // The average of the samples (colour formats are float
                    // or normalized here).
                    Some(view) => info
                        .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                        .resolve_image_view(view)
                        .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
                    None => info,
                }
            })
            .collect();
        let depth_att = depth.map(|d| {
            let (load_op, value) = match d.load {
                DepthLoadOp::Clear(v) => (vk::AttachmentLoadOp::CLEAR, v),
                DepthLoadOp::Load => (vk::AttachmentLoadOp::LOAD, 1.0),
                DepthLoadOp::DontCare => (vk::AttachmentLoadOp::DONT_CARE, 1.0),
            };
            vk::RenderingAttachmentInfo::default()
                .image_view(d.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(load_op)
                .store_op(if d.store {
                    vk::AttachmentStoreOp::STORE
                } else {
                    vk::AttachmentStoreOp::DONT_CARE
                })
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue {
                        depth: value,
                        stencil: 0,
                    },
                })
        });
        let area = vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent,
        };
        let mut info = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&color_att);
        if secondary {
            info = info.flags(vk::RenderingFlags::CONTENTS_SECONDARY_COMMAND_BUFFERS);
        }
        if let Some(d) = depth_att.as_ref() {
            info = info.depth_attachment(d);
        }
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // Dynamic state, set before the scope (a scope whose contents are
        // secondary command buffers takes no other commands).
        let device = self.shared.device();
        self.graphics.set_viewport(device, self.cmd, viewport);
        self.graphics.set_scissor(device, self.cmd, area);
        // SAFETY: `cmd` is recording; the attachment views belong to images
        // borrowed for longer than the recording, already in attachment
        // layouts.
        unsafe { self.device().cmd_begin_rendering(self.cmd, &info) };
        Rendering {
            rec: self,
            bound: None,
            bound_sets: Vec::new(),
            index_bound: false,
            bound_vertex: None,
            mesh_checked: None,
            color_formats: colors.iter().map(|c| c.format).collect(),
            depth_format: depth.map(|d| d.format),
        }
    }
}

pub(crate) mod acceleration_build;
mod acceleration_compact;
mod acceleration_geometry;
mod acceleration_record;
mod acceleration_update;
pub use acceleration_build::{AccelerationInstance, MAX_ACCELERATION_PRIMITIVES};
pub use acceleration_record::{AccelerationFlags, TriangleInput};
pub use acceleration_update::Moved;
mod compute;
mod copies;
mod mipmaps;
pub use mipmaps::mip_count;
mod oneshot;
mod ray_tracing;
pub use ray_tracing::Tracing;
mod rendering;
mod state;
mod transfer;

pub(crate) use state::BindState;
pub use state::CommandCounts;

pub use compute::Compute;
pub use rendering::Rendering;
pub(crate) use rendering::{ColorLoad, ColorTarget, DepthLoadOp, DepthTarget};

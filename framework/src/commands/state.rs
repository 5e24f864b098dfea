//! State tracking for graphics commands: what a command buffer has bound,
//! so that a bind which changes nothing is not recorded, and a count of
//! what was recorded and what was skipped.
//!
//! Vulkan keeps bound state for the whole command buffer, across rendering
//! scopes, so the tracker lives with the [`Recorder`](super::Recorder); it
//! forgets everything when the buffer executes secondary command buffers
//! (after which the bound state is undefined).

use ash::vk;

/// The commands a recording emitted, by kind, and the binds it skipped
/// because they would have changed nothing. Read with
/// [`Recorder::counts`](super::Recorder::counts) or, for a graph frame,
/// [`GraphRunner::command_counts`](crate::graph::GraphRunner::command_counts).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CommandCounts {
    /// `vkCmdBindPipeline` (graphics).
    pub pipeline_binds: u64,
    /// `vkCmdBindDescriptorSets` (graphics), one a set.
    pub descriptor_set_binds: u64,
    /// `vkCmdBindVertexBuffers`, one a binding.
    pub vertex_buffer_binds: u64,
    /// `vkCmdBindIndexBuffer`.
    pub index_buffer_binds: u64,
    /// `vkCmdPushConstants` (graphics).
    pub push_constants: u64,
    /// `vkCmdSetViewport`.
    pub viewports: u64,
    /// `vkCmdSetScissor`.
    pub scissors: u64,
    /// `vkCmdDraw` and `vkCmdDrawIndexed`.
    pub draws: u64,
    /// `vkCmdDraw(Indexed)Indirect(Count)`: one a call, however many
    /// commands it reads.
    pub indirect_draws: u64,
    /// `vkCmdExecuteCommands`, one a secondary command buffer.
    pub secondary_buffers: u64,
    /// Binds (of any kind above) not recorded because they changed nothing.
    pub skipped: u64,
}

impl std::ops::AddAssign for CommandCounts {
    fn add_assign(&mut self, o: CommandCounts) {
        self.pipeline_binds += o.pipeline_binds;
        self.descriptor_set_binds += o.descriptor_set_binds;
        self.vertex_buffer_binds += o.vertex_buffer_binds;
        self.index_buffer_binds += o.index_buffer_binds;
        self.push_constants += o.push_constants;
        self.viewports += o.viewports;
        self.scissors += o.scissors;
        self.draws += o.draws;
        self.indirect_draws += o.indirect_draws;
        self.secondary_buffers += o.secondary_buffers;
        self.skipped += o.skipped;
    }
}

/// The most dynamic offsets one bound set carries.
const MAX_DYNAMIC_OFFSETS: usize = 4;

/// Push-constant bytes the tracker remembers (pushes past them are always
/// recorded): every device's push constants fit in 256 bytes but a few.
const PUSH_SHADOW: usize = 256;

/// A bound descriptor set with its dynamic offsets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct BoundSet {
    set: vk::DescriptorSet,
    offsets: [u32; MAX_DYNAMIC_OFFSETS],
    count: u8,
}

/// What one command buffer has bound at the graphics bind point.
#[derive(Debug, Clone)]
pub(crate) struct BindState {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    sets: Vec<Option<BoundSet>>,
    vertex: Vec<Option<(vk::Buffer, u64)>>,
    index: Option<(vk::Buffer, u64, vk::IndexType)>,
    /// The bytes pushed at `push_lo..push_hi` since the layout was bound
    /// (none when `push_lo == push_hi`).
    push: [u8; PUSH_SHADOW],
    push_lo: u32,
    push_hi: u32,
    viewport: Option<[u32; 6]>,
    scissor: Option<vk::Rect2D>,
    pub(crate) counts: CommandCounts,
}

impl Default for BindState {
    fn default() -> Self {
        BindState {
            pipeline: vk::Pipeline::null(),
            layout: vk::PipelineLayout::null(),
            sets: Vec::new(),
            vertex: Vec::new(),
            index: None,
            push: [0; PUSH_SHADOW],
            push_lo: 0,
            push_hi: 0,
            viewport: None,
            scissor: None,
            counts: CommandCounts::default(),
        }
    }
}

impl BindState {
    /// Forgets everything bound (the counts stay): after
    /// `vkCmdExecuteCommands` the bound state is undefined.
    pub(crate) fn forget(&mut self) {
        let counts = self.counts;
        *self = BindState {
            counts,
            ..BindState::default()
        };
    }

    /// The bound pipeline.
    pub(crate) fn pipeline(&self) -> vk::Pipeline {
        self.pipeline
    }

    /// Forgets the push-constant bytes (another bind point pushed).
    pub(crate) fn forget_push(&mut self) {
        self.push_hi = self.push_lo;
    }

    /// Binds `pipeline` (with `layout`) unless it is bound. A new layout
    /// forgets the sets and push constants bound with the old one.
    pub(crate) fn bind_pipeline(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        pipeline: vk::Pipeline,
        layout: vk::PipelineLayout,
    ) {
        if pipeline == self.pipeline {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording; the caller keeps the pipeline alive
        // until the command buffer has executed.
        unsafe { device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline) };
        self.counts.pipeline_binds += 1;
        self.pipeline = pipeline;
        if layout != self.layout {
            self.layout = layout;
            self.sets.clear();
            self.forget_push();
        }
    }

    /// Binds `set` at set number `index` with `offsets` (its dynamic
    /// offsets, at most [`MAX_DYNAMIC_OFFSETS`]) unless exactly that is
    /// bound.
    pub(crate) fn bind_set(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        index: u32,
        set: vk::DescriptorSet,
        offsets: &[u32],
    ) {
        let mut bound = BoundSet {
            set,
            offsets: [0; MAX_DYNAMIC_OFFSETS],
            count: offsets.len().min(MAX_DYNAMIC_OFFSETS) as u8,
        };
        bound.offsets[..bound.count as usize].copy_from_slice(&offsets[..bound.count as usize]);
        let i = index as usize;
        if self.sets.get(i).copied().flatten() == Some(bound) {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording with a pipeline of `self.layout`
        // bound; the caller checked the set against that layout and keeps
        // it alive until the command buffer has executed.
        unsafe {
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                index,
                &[set],
                offsets,
            )
        };
        self.counts.descriptor_set_binds += 1;
        if self.sets.len() <= i {
            self.sets.resize(i + 1, None);
        }
        // Binding set i disturbs the sets after it whose layouts differ;
        // forget them rather than reason about compatibility.
        self.sets.truncate(i + 1);
        self.sets[i] = Some(bound);
    }

    /// Binds `buffer` at `offset` as vertex binding `binding` unless it is
    /// bound there.
    pub(crate) fn bind_vertex_buffer(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        binding: u32,
        buffer: vk::Buffer,
        offset: u64,
    ) {
        let i = binding as usize;
        if self.vertex.get(i).copied().flatten() == Some((buffer, offset)) {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording; the caller keeps the buffer alive.
        unsafe { device.cmd_bind_vertex_buffers(cmd, binding, &[buffer], &[offset]) };
        self.counts.vertex_buffer_binds += 1;
        if self.vertex.len() <= i {
            self.vertex.resize(i + 1, None);
        }
        self.vertex[i] = Some((buffer, offset));
    }

    /// Binds `buffer` as the index buffer unless it is bound.
    pub(crate) fn bind_index_buffer(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        buffer: vk::Buffer,
        offset: u64,
        index_type: vk::IndexType,
    ) {
        if self.index == Some((buffer, offset, index_type)) {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording; the caller keeps the buffer alive.
        unsafe { device.cmd_bind_index_buffer(cmd, buffer, offset, index_type) };
        self.counts.index_buffer_binds += 1;
        self.index = Some((buffer, offset, index_type));
    }

    /// Pushes `data` at `offset` for `stages` of the bound layout unless
    /// those bytes are already there.
    pub(crate) fn push_constants(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        stages: vk::ShaderStageFlags,
        offset: u32,
        data: &[u8],
    ) {
        let (lo, hi) = (self.push_lo as usize, self.push_hi as usize);
        let (at, end) = (offset as usize, offset as usize + data.len());
        if at >= lo && end <= hi && self.push[at..end] == *data {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: the caller checked the range against the bound layout's
        // push-constant range and its stages.
        unsafe { device.cmd_push_constants(cmd, self.layout, stages, offset, data) };
        self.counts.push_constants += 1;
        if end > PUSH_SHADOW {
            self.forget_push();
            return;
        }
        self.push[at..end].copy_from_slice(data);
        if lo == hi || at > hi || end < lo {
            // Not touching what is known: remember only these bytes.
            (self.push_lo, self.push_hi) = (at as u32, end as u32);
        } else {
            (self.push_lo, self.push_hi) = (lo.min(at) as u32, hi.max(end) as u32);
        }
    }

    /// Sets the viewport unless it is set.
    pub(crate) fn set_viewport(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        viewport: vk::Viewport,
    ) {
        let key = [
            viewport.x.to_bits(),
            viewport.y.to_bits(),
            viewport.width.to_bits(),
            viewport.height.to_bits(),
            viewport.min_depth.to_bits(),
            viewport.max_depth.to_bits(),
        ];
        if self.viewport == Some(key) {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording; the viewport is dynamic state of
        // every Lanterna pipeline.
        unsafe { device.cmd_set_viewport(cmd, 0, &[viewport]) };
        self.counts.viewports += 1;
        self.viewport = Some(key);
    }

    /// Sets the scissor unless it is set.
    pub(crate) fn set_scissor(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        scissor: vk::Rect2D,
    ) {
        if self.scissor == Some(scissor) {
            self.counts.skipped += 1;
            return;
        }
        // SAFETY: `cmd` is recording; the scissor is dynamic state of every
        // Lanterna pipeline.
        unsafe { device.cmd_set_scissor(cmd, 0, &[scissor]) };
        self.counts.scissors += 1;
        self.scissor = Some(scissor);
    }
}

impl BindState {
    /// Records `vkCmdDrawIndexed`.
    pub(crate) fn draw_indexed(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        index_count: u32,
        instance_count: u32,
        (first_index, vertex_offset, first_instance): (u32, i32, u32),
    ) {
        // SAFETY: the caller checked that a pipeline and indices are bound
        // inside a rendering scope.
        unsafe {
            device.cmd_draw_indexed(
                cmd,
                index_count,
                instance_count,
                first_index,
                vertex_offset,
                first_instance,
            )
        };
        self.counts.draws += 1;
    }

    /// Records `vkCmdDrawIndirect` (`indexed`: `vkCmdDrawIndexedIndirect`)
    /// of `count` commands from `buffer` at `offset`, `stride` bytes apart.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn draw_indirect(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        indexed: bool,
        buffer: vk::Buffer,
        offset: u64,
        count: u32,
        stride: u32,
    ) {
        // SAFETY: the caller checked the pipeline (and indices), the
        // buffer's usage and range, and the multi-draw feature, inside a
        // rendering scope.
        unsafe {
            if indexed {
                device.cmd_draw_indexed_indirect(cmd, buffer, offset, count, stride);
            } else {
                device.cmd_draw_indirect(cmd, buffer, offset, count, stride);
            }
        };
        self.counts.indirect_draws += 1;
    }

    /// Records `vkCmdDrawIndirectCount` (`indexed`:
    /// `vkCmdDrawIndexedIndirectCount`): at most `max` commands from
    /// `commands`, as many as the u32 in `count` says.
    pub(crate) fn draw_indirect_count(
        &mut self,
        (device, cmd): (&ash::Device, vk::CommandBuffer),
        indexed: bool,
        (commands, offset): (vk::Buffer, u64),
        (count, count_offset): (vk::Buffer, u64),
        (max, stride): (u32, u32),
    ) {
        // SAFETY: as for draw_indirect, and the count buffer's usage and
        // range and the drawIndirectCount feature were checked.
        unsafe {
            if indexed {
                device.cmd_draw_indexed_indirect_count(
                    cmd,
                    commands,
                    offset,
                    count,
                    count_offset,
                    max,
                    stride,
                );
            } else {
                device.cmd_draw_indirect_count(
                    cmd,
                    commands,
                    offset,
                    count,
                    count_offset,
                    max,
                    stride,
                );
            }
        };
        self.counts.indirect_draws += 1;
    }

    /// Records `vkCmdDraw`.
    pub(crate) fn draw(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        vertex_count: u32,
        instance_count: u32,
        first_vertex: u32,
    ) {
        // SAFETY: the caller checked that a pipeline is bound inside a
        // rendering scope.
        unsafe { device.cmd_draw(cmd, vertex_count, instance_count, first_vertex, 0) };
        self.counts.draws += 1;
    }
}

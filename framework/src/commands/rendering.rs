//! The dynamic-rendering scope: what may be recorded between
//! vkCmdBeginRendering and vkCmdEndRendering.

use ash::vk;

use super::{BindState, Recorder};
use crate::descriptors::BindableSet;
use crate::error::{Error, Result};
use crate::memory::Buffer;
use crate::mesh::{Mesh, Topology};
use crate::pipeline::{GraphicsPipeline, LayoutBinding, LayoutSource, PushRange};

/// How a color attachment starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ColorLoad {
    Clear([f32; 4]),
    Load,
    DontCare,
}

/// How a depth attachment starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DepthLoadOp {
    Clear(f32),
    Load,
    DontCare,
}

/// A color attachment of a rendering scope.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ColorTarget {
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub load: ColorLoad,
    /// The single-sampled view this (multisampled) attachment resolves
    /// into when rendering ends.
    pub resolve: Option<vk::ImageView>,
}

/// The depth attachment of a rendering scope.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DepthTarget {
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub load: DepthLoadOp,
    pub store: bool,
}

/// An open dynamic-rendering scope; ends rendering when dropped.
pub struct Rendering<'r, 'a> {
    pub(super) rec: &'r mut Recorder<'a>,
    /// The bound pipeline's layout and push-constant range.
    pub(super) bound: Option<(vk::PipelineLayout, Option<PushRange>)>,
    /// The bound pipeline's descriptor sets, to check sets against.
    pub(super) bound_sets: Vec<Vec<LayoutBinding>>,
    pub(super) index_bound: bool,
    /// The bound pipeline's name, vertex bindings and topology, to check
    /// meshes against.
    pub(super) bound_vertex: Option<(String, Vec<vk::VertexInputBindingDescription>, Topology)>,
    /// The mesh (its address and first buffer) last checked against the
    /// bound pipeline: drawing it again skips the check.
    pub(super) mesh_checked: Option<(usize, Option<vk::Buffer>, vk::Pipeline)>,
    pub(super) color_formats: Vec<vk::Format>,
    pub(super) depth_format: Option<vk::Format>,
}

impl Rendering<'_, '_> {
    /// Executes secondary command buffers recorded for this scope (begun
    /// for secondary contents), in order.
    pub(crate) fn execute_secondaries(&mut self, buffers: &[vk::CommandBuffer]) {
        self.rec.execute_secondaries(buffers);
    }

    /// The device, the command buffer and its bound state, for the render
    /// graph's recording of compiled draws.
    pub(crate) fn raw_state(&mut self) -> (&ash::Device, vk::CommandBuffer, &mut BindState) {
        (
            self.rec.shared.device(),
            self.rec.cmd,
            &mut self.rec.graphics,
        )
    }

    /// Binds a graphics pipeline. Fails when it was built for other
    /// attachment formats than this rendering's.
    pub fn bind_pipeline(&mut self, pipeline: &GraphicsPipeline) -> Result<()> {
        let (colors, depth) = pipeline.attachment_formats();
        if colors != self.color_formats.as_slice() || depth != self.depth_format {
            return Err(Error::InvalidInput {
                what: format!("pipeline '{}'", pipeline.name()),
                why: format!(
                    "it was built for color {colors:?} and depth {depth:?}, but this rendering \
                     has color {:?} and depth {:?}",
                    self.color_formats, self.depth_format
                ),
            });
        }
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .bind_pipeline(device, cmd, pipeline.raw(), pipeline.raw_layout());
        self.bound = Some((pipeline.raw_layout(), pipeline.resources().push_constants));
        self.bound_sets = pipeline.resources().sets.clone();
        self.bound_vertex = Some((
            pipeline.name().to_string(),
            pipeline.vertex_layout().bindings.clone(),
            pipeline.topology(),
        ));
        Ok(())
    }

    /// Binds `set` at its set number for the bound pipeline. Fails without a
    /// pipeline, or when the set was written for another layout.
    pub fn bind_descriptor_set(&mut self, set: &impl BindableSet) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        let expected = self.bound_sets.get(set.index() as usize);
        if expected.map(Vec::as_slice) != Some(set.bindings()) {
            return Err(Error::InvalidInput {
                what: format!("descriptor set {}", set.index()),
                why: "it was written for a pipeline whose set has other bindings".to_string(),
            });
        }
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .bind_set(device, cmd, set.index(), set.raw(), &[]);
        Ok(())
    }

    /// Binds `buffer` as the index buffer (`UINT16` or `UINT32`).
    pub fn bind_index_buffer(&mut self, buffer: &Buffer, index_type: vk::IndexType) {
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .bind_index_buffer(device, cmd, buffer.raw(), 0, index_type);
        self.index_bound = true;
    }

    /// Sets push constants `data` at `offset` for every stage of the bound
    /// pipeline's range. Fails without a pipeline, or outside its range.
    pub fn push_constants(&mut self, offset: u32, data: &[u8]) -> Result<()> {
        let (_, range) = self.bound.ok_or_else(no_pipeline)?;
        let end = offset as u64 + data.len() as u64;
        let Some((lo, size, stages)) = range.filter(|&(lo, size, _)| {
            offset >= lo
                && end <= (lo + size) as u64
                && offset.is_multiple_of(4)
                && data.len().is_multiple_of(4)
        }) else {
            return Err(Error::InvalidInput {
                what: format!("push constants at {offset}..{end}"),
                why: match range {
                    Some((lo, size, _)) => format!(
                        "the pipeline's push-constant range is {lo}..{} (offsets and sizes are \
                         multiples of 4)",
                        lo + size
                    ),
                    None => "the pipeline's shaders declare no push constants".to_string(),
                },
            });
        };
        let _ = (lo, size);
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .push_constants(device, cmd, stages, offset, data);
        Ok(())
    }

    /// Draws `index_count` indices, `instance_count` times. Fails without a
    /// pipeline or an index buffer.
    pub fn draw_indexed(&mut self, index_count: u32, instance_count: u32) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        self.need_indices("draw_indexed")?;
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .draw_indexed(device, cmd, index_count, instance_count, (0, 0, 0));
        Ok(())
    }

    /// Draws one slice of a [`MeshPool`](crate::MeshPool) (its pool bound
    /// with [`Rendering::bind_mesh`]), `instance_count` times from instance
    /// `first_instance` (a row index the shader reads at
    /// `gl_InstanceIndex`). Fails without a pipeline or an index buffer.
    pub fn draw_slice(
        &mut self,
        slice: &crate::MeshSlice,
        instance_count: u32,
        first_instance: u32,
    ) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        self.need_indices("draw_slice")?;
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        let at = (slice.first_index, slice.vertex_offset, first_instance);
        self.rec
            .graphics
            .draw_indexed(device, cmd, slice.index_count, instance_count, at);
        Ok(())
    }

    /// Draws `count` commands (`VkDrawIndirectCommand`, 16 bytes each,
    /// `stride` apart) read from `buffer` at `offset` on the device: a GPU
    /// pass can write them (declare that pass's buffer as
    /// [`PassBuilder::indirect_read`](crate::graph::PassBuilder::indirect_read)
    /// here, so the graph places the barrier). More than one command needs
    /// [`Feature::MultiDrawIndirect`](crate::Feature::MultiDrawIndirect), a
    /// command's `firstInstance` other than 0 needs it too (the device
    /// reads the commands; Lanterna cannot check them).
    pub fn draw_indirect(
        &mut self,
        buffer: &Buffer,
        offset: u64,
        count: u32,
        stride: u32,
    ) -> Result<()> {
        self.indirect(false, buffer, (offset, count, stride))
    }

    /// [`Rendering::draw_indirect`] of `VkDrawIndexedIndirectCommand`s (20
    /// bytes each) with the bound index buffer.
    pub fn draw_indexed_indirect(
        &mut self,
        buffer: &Buffer,
        offset: u64,
        count: u32,
        stride: u32,
    ) -> Result<()> {
        self.need_indices("draw_indexed_indirect")?;
        self.indirect(true, buffer, (offset, count, stride))
    }

    /// [`Rendering::draw_indirect`] of as many commands as the `u32` at
    /// `count_offset` of `count` says, at most `max`: a GPU pass (culling,
    /// say) writes both. Needs
    /// [`Feature::DrawIndirectCount`](crate::Feature::DrawIndirectCount).
    pub fn draw_indirect_count(
        &mut self,
        (commands, offset): (&Buffer, u64),
        (count, count_offset): (&Buffer, u64),
        max: u32,
        stride: u32,
    ) -> Result<()> {
        self.indirect_count(
            false,
            (commands, offset),
            (count, count_offset),
            (max, stride),
        )
    }

    /// [`Rendering::draw_indirect_count`] of `VkDrawIndexedIndirectCommand`s
    /// with the bound index buffer.
    pub fn draw_indexed_indirect_count(
        &mut self,
        (commands, offset): (&Buffer, u64),
        (count, count_offset): (&Buffer, u64),
        max: u32,
        stride: u32,
    ) -> Result<()> {
        self.need_indices("draw_indexed_indirect_count")?;
        self.indirect_count(
            true,
            (commands, offset),
            (count, count_offset),
            (max, stride),
        )
    }

    fn indirect(
        &mut self,
        indexed: bool,
        buffer: &Buffer,
        (offset, count, stride): (u64, u32, u32),
    ) -> Result<()> {
        self.check_indirect(indexed, buffer, (offset, count, stride))?;
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .draw_indirect(device, cmd, indexed, buffer.raw(), offset, count, stride);
        Ok(())
    }

    fn indirect_count(
        &mut self,
        indexed: bool,
        (commands, offset): (&Buffer, u64),
        (count, count_offset): (&Buffer, u64),
        (max, stride): (u32, u32),
    ) -> Result<()> {
        self.check_indirect(indexed, commands, (offset, max, stride))?;
        let info = &self.rec.shared.info;
        if !info.features.contains(crate::Feature::DrawIndirectCount) {
            return Err(Error::MissingFeatures {
                device: info.name.clone(),
                missing: crate::Feature::DrawIndirectCount.into(),
            });
        }
        let what = || format!("the draw count in buffer '{}'", count.name());
        if !count
            .usage()
            .contains(vk::BufferUsageFlags::INDIRECT_BUFFER)
        {
            return Err(Error::InvalidInput {
                what: what(),
                why: "the buffer was not created with INDIRECT_BUFFER usage".to_string(),
            });
        }
        if count_offset % 4 != 0 || count_offset + 4 > count.size() {
            return Err(Error::SizeMismatch {
                what: format!("{} at offset {count_offset}", what()),
                given: count.size(),
                expected: count_offset + 4,
            });
        }
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec.graphics.draw_indirect_count(
            (device, cmd),
            indexed,
            (commands.raw(), offset),
            (count.raw(), count_offset),
            (max, stride),
        );
        Ok(())
    }

    /// A pipeline is bound, and `count` commands at `offset`, `stride`
    /// apart, fit `buffer`, which has INDIRECT_BUFFER usage; more than one
    /// needs multi-draw indirect.
    fn check_indirect(
        &self,
        indexed: bool,
        buffer: &Buffer,
        (offset, count, stride): (u64, u32, u32),
    ) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        let what = || format!("an indirect draw from buffer '{}'", buffer.name());
        let command = if indexed { 20u64 } else { 16 };
        if !buffer
            .usage()
            .contains(vk::BufferUsageFlags::INDIRECT_BUFFER)
        {
            return Err(Error::InvalidInput {
                what: what(),
                why: "the buffer was not created with INDIRECT_BUFFER usage (a graph buffer \
                      gets it when a pass declares indirect_read)"
                    .to_string(),
            });
        }
        if count > 1 && ((stride as u64) < command || stride % 4 != 0) {
            return Err(Error::InvalidInput {
                what: what(),
                why: format!("stride {stride}: it must be a multiple of 4 and at least {command}"),
            });
        }
        let end = offset + (count.max(1) as u64 - 1) * stride as u64 + command;
        if offset % 4 != 0 || (count > 0 && end > buffer.size()) {
            return Err(Error::SizeMismatch {
                what: format!("{} ({count} commands at offset {offset})", what()),
                given: buffer.size(),
                expected: end,
            });
        }
        let features = self.rec.shared.info.features;
        if count > 1 && !features.contains(crate::Feature::MultiDrawIndirect) {
            return Err(Error::MissingFeatures {
                device: self.rec.shared.info.name.clone(),
                missing: crate::Feature::MultiDrawIndirect.into(),
            });
        }
        Ok(())
    }

    /// Binds `buffer` as vertex binding `binding`.
    pub fn bind_vertex_buffer(&mut self, binding: u32, buffer: &Buffer) {
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .bind_vertex_buffer(device, cmd, binding, buffer.raw(), 0);
    }

    /// Draws `vertex_count` vertices, `instance_count` times. Fails when no
    /// pipeline is bound.
    pub fn draw(&mut self, vertex_count: u32, instance_count: u32) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec
            .graphics
            .draw(device, cmd, vertex_count, instance_count, 0);
        Ok(())
    }

    /// Draws `vertex_count` vertices starting at vertex `first` of the bound
    /// vertex buffers, once: one triangle of a strip, say (`first` = k,
    /// 3 vertices). Fails when no pipeline is bound.
    pub fn draw_range(&mut self, first: u32, vertex_count: u32) -> Result<()> {
        self.bound.ok_or_else(no_pipeline)?;
        // Reading past the bound buffers' ends is the caller's range, which
        // the validation layer checks.
        let device = self.rec.shared.device();
        let cmd = self.rec.cmd;
        self.rec.graphics.draw(device, cmd, vertex_count, 1, first);
        Ok(())
    }

    /// Binds `mesh`'s vertex buffers and indices and draws it (its own
    /// instance count). Fails when the bound pipeline was built for other
    /// vertex bindings (stride, rate) or another topology.
    pub fn draw_mesh(&mut self, mesh: &Mesh) -> Result<()> {
        self.draw_mesh_instances(mesh, mesh.instance_count())
    }

    /// [`Rendering::draw_mesh`], `instances` times.
    pub fn draw_mesh_instances(&mut self, mesh: &Mesh, instances: u32) -> Result<()> {
        let Some((pipeline, bindings, topology)) = &self.bound_vertex else {
            return Err(no_pipeline());
        };
        let checked = (
            mesh as *const Mesh as usize,
            mesh.buffers.first().map(|b| b.raw()),
            self.rec.graphics.pipeline(),
        );
        if self.mesh_checked != Some(checked) {
            self.check_mesh(mesh, pipeline, bindings, *topology)?;
            self.mesh_checked = Some(checked);
        }
        self.bind_mesh_buffers(mesh);
        match mesh.indices() {
            Some(i) => self.draw_indexed(i.count, instances),
            None => self.draw(mesh.vertex_count(), instances),
        }
    }

    /// Binds `mesh`'s vertex buffers and indices without drawing (for
    /// [`Rendering::draw_slice`] and indirect draws of a
    /// [`MeshPool`](crate::MeshPool)'s [`MeshPool::mesh`](crate::MeshPool::mesh)).
    /// Fails as [`Rendering::draw_mesh`] does when the bound pipeline reads
    /// other vertex bindings or another topology.
    pub fn bind_mesh(&mut self, mesh: &Mesh) -> Result<()> {
        let Some((pipeline, bindings, topology)) = &self.bound_vertex else {
            return Err(no_pipeline());
        };
        self.check_mesh(mesh, pipeline, bindings, *topology)?;
        self.bind_mesh_buffers(mesh);
        Ok(())
    }

    fn bind_mesh_buffers(&mut self, mesh: &Mesh) {
        for (binding, buffer) in mesh.buffers.iter().enumerate() {
            self.bind_vertex_buffer(binding as u32, buffer);
        }
        if let Some(i) = mesh.indices() {
            self.bind_index_buffer(&i.buffer, i.index_type);
        }
    }

    /// Whether `mesh` feeds the bound pipeline (`pipeline`, reading
    /// `bindings` as `topology`): the same topology, every binding the
    /// pipeline reads with its stride and rate.
    fn check_mesh(
        &self,
        mesh: &Mesh,
        pipeline: &str,
        bindings: &[vk::VertexInputBindingDescription],
        topology: Topology,
    ) -> Result<()> {
        let mismatch = |why: String| Error::InvalidInput {
            what: format!("mesh '{}' with pipeline '{pipeline}'", mesh.name()),
            why,
        };
        if topology != mesh.topology() {
            return Err(mismatch(format!(
                "the mesh is {:?}, the pipeline was built for {topology:?}",
                mesh.topology()
            )));
        }
        for b in bindings {
            let ours = mesh.bindings().iter().find(|m| m.binding == b.binding);
            match ours {
                Some(m) if m.stride == b.stride && m.input_rate == b.input_rate => {}
                Some(m) => {
                    return Err(mismatch(format!(
                        "binding {} is {} ({} bytes, {:?}) in the mesh, but the pipeline reads \
                         {} bytes {:?}: build the pipeline with the mesh's vertex type",
                        b.binding, m.type_name, m.stride, m.input_rate, b.stride, b.input_rate
                    )))
                }
                None => {
                    return Err(mismatch(format!(
                        "the pipeline reads vertex binding {}, which the mesh does not have",
                        b.binding
                    )))
                }
            }
        }
        Ok(())
    }
}

impl Rendering<'_, '_> {
    /// An index buffer is bound, for the indexed draw `what`.
    fn need_indices(&self, what: &str) -> Result<()> {
        if self.index_bound {
            return Ok(());
        }
        Err(Error::InvalidInput {
            what: what.to_string(),
            why: "no index buffer is bound: call bind_index_buffer first".to_string(),
        })
    }
}

fn no_pipeline() -> Error {
    Error::InvalidInput {
        what: "draw".to_string(),
        why: "no pipeline is bound: call bind_pipeline first".to_string(),
    }
}

impl Drop for Rendering<'_, '_> {
    fn drop(&mut self) {
        // SAFETY: this scope began rendering on this command buffer.
        unsafe { self.rec.device().cmd_end_rendering(self.rec.raw()) };
    }
}

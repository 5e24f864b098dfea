//! Acceleration structures on the graph (issue 31): their builds, refits
//! and compaction as passes, each a function from handles to the handle of
//! what it built, as the graph's other library passes are. A pass's
//! scratch is one transient (aliased like any other), its inputs are
//! graph buffers (uploaded with the frame or imported), and the graph
//! places the barriers between a bottom level's build, the top-level
//! build that instances it, and the traces of that.
//!
//! ```
//! # fn main() -> lanterna::Result<()> {
//! use lanterna::graph::{GraphRunner, Output, RenderGraph};
//! use lanterna::{AccelerationFlags, AccelerationInstance, AccelerationStructure, Context};
//! # let ctx = Context::new()?;
//! # let (positions, indices): (Vec<[f32; 3]>, Vec<u32>) = (vec![[0.0; 3]; 3], vec![0, 1, 2]);
//! let blas = AccelerationStructure::for_triangles(
//!     &ctx, "mesh", (1, 3), true, AccelerationFlags::STATIC)?;
//! let tlas = AccelerationStructure::for_instances(&ctx, "scene", 1, AccelerationFlags::MOVING)?;
//! let instances = [AccelerationInstance::new(&blas, lanterna::glam::Mat4::IDENTITY)];
//! let mut runner = GraphRunner::new(&ctx)?;
//! let mut g = RenderGraph::new();
//! let triangles = g.upload_triangles("mesh", &positions, &indices);
//! g.build_bottom_levels("build mesh", &[(&blas, triangles)]);
//! let scene = g.build_top_level("build scene", &tlas, &instances);
//! g.output(scene, Output::Export(None));
//! runner.run(g)?;
//! # Ok(()) }
//! ```

use std::sync::Arc;

use ash::vk;

use crate::commands::{AccelerationInstance, TriangleInput};
use crate::graph::declare::access::Access;
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{BufferHandle, ResourceState};
use crate::memory::{AccelerationStructure, Buffer};

/// Where a bottom level's triangles are, in graph buffers: as
/// [`TriangleInput`] says, with handles in place of buffers
/// ([`RenderGraph::import_triangles`], [`RenderGraph::upload_triangles`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GraphTriangles {
    /// The buffer the positions are in.
    pub vertices: BufferHandle,
    /// The first position's byte offset.
    pub vertex_offset: u64,
    /// Bytes from one position to the next.
    pub stride: u32,
    /// How many vertices the indices may name.
    pub vertex_count: u32,
    /// The buffer the u32 indices are in.
    pub indices: BufferHandle,
    /// The first index's byte offset.
    pub index_offset: u64,
    /// How many triangles.
    pub triangle_count: u32,
}

/// Where an imported build input stands when the frame starts: written by
/// anything before (a mesh upload, a skinning pass of an earlier frame).
const INPUT_STATE: ResourceState = ResourceState {
    layout: vk::ImageLayout::UNDEFINED,
    stage: vk::PipelineStageFlags2::ALL_COMMANDS,
    access: vk::AccessFlags2::MEMORY_WRITE,
};

impl<'a> RenderGraph<'a> {
    /// The buffers of `input` (a mesh's or a mesh pool slice's:
    /// [`MeshPool::triangle_input`](crate::mesh_pool::MeshPool::triangle_input))
    /// as graph buffers, each imported once a graph, for a build pass to
    /// read.
    pub fn import_triangles(&mut self, input: &TriangleInput<'a>) -> GraphTriangles {
        let vertices = self.import_input(input.vertices);
        let indices = self.import_input(input.indices);
        GraphTriangles {
            vertices,
            vertex_offset: input.vertex_offset,
            stride: input.stride,
            vertex_count: input.vertex_count,
            indices,
            index_offset: input.index_offset,
            triangle_count: input.triangle_count,
        }
    }

    /// `buffer` imported as a build input, once a graph.
    fn import_input(&mut self, buffer: &'a Buffer) -> BufferHandle {
        let raw = buffer.raw();
        if let Some(&(_, h)) = self.build_inputs.iter().find(|(b, _)| *b == raw) {
            return h;
        }
        let h = self.import_buffer(buffer.name(), buffer, INPUT_STATE);
        self.build_inputs.push((raw, h));
        h
    }

    /// Triangles given on the CPU (`indices`, three a triangle, into
    /// `positions`), uploaded with the frame for a build pass to read.
    /// Their problems (no triangle, an index past the positions) are the
    /// build's errors when it records.
    pub fn upload_triangles(
        &mut self,
        name: &str,
        positions: &[[f32; 3]],
        indices: &[u32],
    ) -> GraphTriangles {
        let vertex_bytes: Vec<u8> = positions
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vertices = self.upload(&format!("{name} positions"), vertex_bytes);
        let indices_handle = self.upload(&format!("{name} indices"), index_bytes);
        GraphTriangles {
            vertices,
            vertex_offset: 0,
            stride: 12,
            vertex_count: positions.len() as u32,
            indices: indices_handle,
            index_offset: 0,
            triangle_count: (indices.len() / 3) as u32,
        }
    }

    /// A structure's handle in this graph: imported once, whatever asks.
    fn structure(&mut self, structure: &'a AccelerationStructure) -> BufferHandle {
        self.import_acceleration_structure(structure.name(), structure)
    }

    /// Declares pass `name`, which builds each bottom level (made by
    /// [`AccelerationStructure::for_triangles`]) from its triangles, one
    /// transient scratch shared by them; a compactable one also writes its
    /// compacted size ([`AccelerationStructure::compacted_size`] once the
    /// frame is done). Returns the structures' handles, for the top-level
    /// build and the traces after.
    pub fn build_bottom_levels(
        &mut self,
        name: &str,
        builds: &[(&'a AccelerationStructure, GraphTriangles)],
    ) -> Vec<BufferHandle> {
        self.bottom_level_pass(name, builds, false)
    }

    /// [`RenderGraph::build_bottom_levels`] as refits: each structure
    /// (built before, with [`AccelerationFlags::MOVING`](crate::AccelerationFlags::MOVING)
    /// or another that allows updates) keeps its tree and moves its boxes to
    /// the triangles' new positions (skinned or morphed vertices; the same
    /// counts).
    pub fn refit_bottom_levels(
        &mut self,
        name: &str,
        builds: &[(&'a AccelerationStructure, GraphTriangles)],
    ) -> Vec<BufferHandle> {
        self.bottom_level_pass(name, builds, true)
    }

    fn bottom_level_pass(
        &mut self,
        name: &str,
        builds: &[(&'a AccelerationStructure, GraphTriangles)],
        update: bool,
    ) -> Vec<BufferHandle> {
        let handles: Vec<BufferHandle> = builds.iter().map(|(s, _)| self.structure(s)).collect();
        // Each build's scratch from its own offset of one transient.
        let mut offsets = Vec::with_capacity(builds.len());
        let mut size = 0u64;
        for (s, _) in builds {
            offsets.push(size);
            size += s.build_scratch_size();
        }
        let scratch = self.buffer(&format!("{name} scratch"), size.max(1));
        let mut pass =
            self.add_compute_pass(name)
                .access(scratch, Access::AccelerationScratch, None);
        for ((_, t), &h) in builds.iter().zip(&handles) {
            pass = pass
                .access(t.vertices, Access::AccelerationBuildInput, None)
                .access(t.indices, Access::AccelerationBuildInput, None)
                .access(h, Access::AccelerationBuild, None);
        }
        let builds: Vec<(&'a AccelerationStructure, GraphTriangles, u64)> = builds
            .iter()
            .zip(offsets)
            .map(|(&(s, t), o)| (s, t, o))
            .collect();
        pass.record(move |cx| {
            let scratch = cx.buffer(scratch)?;
            for (s, t, offset) in &builds {
                let input = TriangleInput {
                    vertices: cx.buffer(t.vertices)?,
                    vertex_offset: t.vertex_offset,
                    stride: t.stride,
                    vertex_count: t.vertex_count,
                    indices: cx.buffer(t.indices)?,
                    index_offset: t.index_offset,
                    triangle_count: t.triangle_count,
                };
                s.record_build_at(cx.commands()?, &input, (scratch, *offset), update)?;
            }
            Ok(())
        });
        handles
    }

    /// Declares pass `name`, which builds top level `tlas` (made by
    /// [`AccelerationStructure::for_instances`]) from `instances`, uploaded
    /// with the frame, in place. A bottom level built in this graph is
    /// read after its build (the barrier between is the graph's). Returns
    /// the top level's handle, for the traces
    /// ([`Dispatch::trace`](crate::graph::Dispatch::trace)). The
    /// instances' problems (more than it was sized for, a transform that
    /// is not finite, a bottom level never built) are errors when it
    /// records.
    pub fn build_top_level(
        &mut self,
        name: &str,
        tlas: &'a AccelerationStructure,
        instances: &'a [AccelerationInstance],
    ) -> BufferHandle {
        let handle = self.structure(tlas);
        let bytes = Arc::new(crate::commands::acceleration_build::instance_bytes(
            instances,
        ));
        let upload = bytes.clone();
        let input = self.upload_with(
            &format!("{name} instances"),
            (bytes.len() as u64).max(64),
            move |out| out[..upload.len()].copy_from_slice(&upload),
        );
        let scratch = self.buffer(&format!("{name} scratch"), tlas.build_scratch_size());
        // The bottom levels this graph builds, each once.
        let mut read: Vec<BufferHandle> = Vec::new();
        for i in instances {
            if let Some(h) = self.structure_handle(&i.blas) {
                if !read.contains(&h) {
                    read.push(h);
                }
            }
        }
        let mut pass = self
            .add_compute_pass(name)
            .access(input, Access::AccelerationBuildInput, None)
            .access(scratch, Access::AccelerationScratch, None)
            .access(handle, Access::AccelerationBuild, None);
        for h in read {
            pass = pass.access(h, Access::AccelerationBuildRead, None);
        }
        pass.record(move |cx| {
            let (input, scratch) = (cx.buffer(input)?, cx.buffer(scratch)?);
            tlas.record_instances(cx.commands()?, instances, (input, bytes), scratch)
        });
        handle
    }

    /// Declares pass `name`, which copies bottom level `from` (built with
    /// compaction allowed, its compacted size known) into `into` (made by
    /// `from`'s [`compaction_target`](AccelerationStructure::compaction_target)).
    /// Returns `into`'s handle; instance `into` in the top levels built
    /// after, and drop `from` once they replace it.
    pub fn compact_bottom_level(
        &mut self,
        name: &str,
        from: &'a AccelerationStructure,
        into: &'a AccelerationStructure,
    ) -> BufferHandle {
        let source = self.structure(from);
        let handle = self.structure(into);
        self.add_compute_pass(name)
            .access(source, Access::AccelerationBuildRead, None)
            .access(handle, Access::AccelerationBuild, None)
            .record(move |cx| from.record_compact(cx.commands()?, into));
        handle
    }
}

//! Building, refitting and compacting acceleration structures in graph
//! passes (issue 31). A structure is sized and created first
//! ([`AccelerationStructure::for_triangles`],
//! [`AccelerationStructure::for_instances`]: its storage allocated, not
//! yet built); a pass then records its build from buffers on the device,
//! with its scratch a transient of the frame's. The graph's own passes do
//! this ([`RenderGraph::build_bottom_levels`](crate::graph::RenderGraph::build_bottom_levels),
//! [`build_top_level`](crate::graph::RenderGraph::build_top_level),
//! [`compact_bottom_level`](crate::graph::RenderGraph::compact_bottom_level));
//! these are what they record.
//!
//! Compaction, which the builds here start (a compactable build writes its
//! compacted size), is in `acceleration_compact`.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use ash::vk;

use crate::commands::acceleration_build::{
    create_sized, instance_bytes, instances_at, instances_problem, loader, triangle_geometry,
    type_of, AccelerationInstance, Shape, TriangleAddresses, MAX_ACCELERATION_PRIMITIVES,
};
use crate::commands::Recorder;
use crate::context::Context;
use crate::error::{Error, Result};
use crate::memory::{AccelerationLevel, AccelerationStructure, Buffer, Contents};

/// How a structure is built: what it is fast at, and what may be done to
/// it after.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AccelerationFlags {
    /// Build fast rather than trace fast (a structure rebuilt every
    /// frame).
    pub prefer_fast_build: bool,
    /// Refits (update builds) allowed: animated instances, skinned
    /// triangles.
    pub allow_update: bool,
    /// Compaction allowed: a recorded build writes the compacted size
    /// ([`AccelerationStructure::compacted_size`]).
    pub allow_compaction: bool,
}

impl AccelerationFlags {
    /// Static geometry: traced fast, compactable.
    pub const STATIC: Self = AccelerationFlags {
        prefer_fast_build: false,
        allow_update: false,
        allow_compaction: true,
    };
    /// Geometry or instances that move: traced fast, refittable.
    pub const MOVING: Self = AccelerationFlags {
        prefer_fast_build: false,
        allow_update: true,
        allow_compaction: false,
    };
    /// Rebuilt every frame: built fast.
    pub const REBUILT: Self = AccelerationFlags {
        prefer_fast_build: true,
        allow_update: false,
        allow_compaction: false,
    };

    /// The Vulkan flags.
    pub fn raw(self) -> vk::BuildAccelerationStructureFlagsKHR {
        use vk::BuildAccelerationStructureFlagsKHR as F;
        let mut f = if self.prefer_fast_build {
            F::PREFER_FAST_BUILD
        } else {
            F::PREFER_FAST_TRACE
        };
        if self.allow_update {
            f |= F::ALLOW_UPDATE;
        }
        if self.allow_compaction {
            f |= F::ALLOW_COMPACTION;
        }
        f
    }
}

/// Where a bottom level's triangles are on the device, for a build
/// recorded in a pass: `R32G32B32_SFLOAT` positions every `stride` bytes
/// from `vertex_offset` in `vertices` (`vertex_count` of them), and
/// `triangle_count` triangles of u32 indices from `index_offset` in
/// `indices`.
#[derive(Debug, Clone, Copy)]
pub struct TriangleInput<'b> {
    /// The buffer the positions are in.
    pub vertices: &'b Buffer,
    /// The first position's byte offset.
    pub vertex_offset: u64,
    /// Bytes from one position to the next (at least 12, a multiple of 4).
    pub stride: u32,
    /// How many vertices the indices may name.
    pub vertex_count: u32,
    /// The buffer the indices are in.
    pub indices: &'b Buffer,
    /// The first index's byte offset (a multiple of 4).
    pub index_offset: u64,
    /// How many triangles (three indices each).
    pub triangle_count: u32,
}

/// An acceleration-structure build or copy recorded into a pass, its
/// object and what it needs (in the messages).
pub(crate) fn refuse(structure: &AccelerationStructure, why: String) -> Error {
    Error::InvalidInput {
        what: format!(
            "a recorded build of acceleration structure '{}'",
            structure.name()
        ),
        why,
    }
}

impl AccelerationStructure {
    /// A bottom level sized for up to `triangles` triangles of up to
    /// `vertices` vertices, created but not built: a graph pass builds it
    /// ([`RenderGraph::build_bottom_levels`](crate::graph::RenderGraph::build_bottom_levels)).
    /// `opaque` geometry skips any-hit work. Errors: no acceleration
    /// structures, no triangle or vertex, more than
    /// [`MAX_ACCELERATION_PRIMITIVES`].
    pub fn for_triangles(
        ctx: &Context,
        name: &str,
        (triangles, vertices): (u32, u32),
        opaque: bool,
        flags: AccelerationFlags,
    ) -> Result<Arc<Self>> {
        let loader = loader(ctx)?;
        if triangles == 0 || vertices == 0 || triangles as usize > MAX_ACCELERATION_PRIMITIVES {
            return Err(Error::InvalidInput {
                what: format!("bottom-level acceleration structure '{name}'"),
                why: format!(
                    "sized for {triangles} triangles of {vertices} vertices: give 1 to \
                     {MAX_ACCELERATION_PRIMITIVES} triangles and at least one vertex"
                ),
            });
        }
        let geometry = triangle_geometry(
            &TriangleAddresses {
                vertices: 0,
                stride: 12,
                max_vertex: vertices - 1,
                indices: 0,
            },
            opaque,
        );
        create_sized(
            ctx,
            &loader,
            &Shape {
                name,
                level: AccelerationLevel::Bottom,
                geometry,
                capacity: triangles,
                flags: flags.raw(),
                max_vertices: vertices,
                compaction_query: flags.allow_compaction,
            },
        )
    }

    /// A top level sized for up to `instances` instances, created but not
    /// built: a graph pass builds it each frame it changes
    /// ([`RenderGraph::build_top_level`](crate::graph::RenderGraph::build_top_level)),
    /// in place. Errors: no acceleration structures, 0 or more than
    /// [`MAX_ACCELERATION_PRIMITIVES`] instances.
    pub fn for_instances(
        ctx: &Context,
        name: &str,
        instances: u32,
        flags: AccelerationFlags,
    ) -> Result<Arc<Self>> {
        let loader = loader(ctx)?;
        if instances == 0 || instances as usize > MAX_ACCELERATION_PRIMITIVES {
            return Err(Error::InvalidInput {
                what: format!("top-level acceleration structure '{name}'"),
                why: format!(
                    "sized for {instances} instances: give 1 to {MAX_ACCELERATION_PRIMITIVES}"
                ),
            });
        }
        create_sized(
            ctx,
            &loader,
            &Shape {
                name,
                level: AccelerationLevel::Top,
                geometry: instances_at(0),
                capacity: instances,
                flags: AccelerationFlags {
                    allow_compaction: false,
                    ..flags
                }
                .raw(),
                max_vertices: 0,
                compaction_query: false,
            },
        )
    }

    /// The bytes a recorded build's scratch takes (its start aligned
    /// within them): what a pass's [`Access::AccelerationScratch`](crate::graph::Access::AccelerationScratch)
    /// buffer holds.
    pub fn build_scratch_size(&self) -> u64 {
        self.build_scratch.max(self.update_scratch) + self.scratch_alignment
    }

    /// The aligned scratch address in `scratch` from byte `offset` for a
    /// build (`update`: a refit) of this structure, checked against its
    /// size.
    fn scratch_in(&self, (scratch, offset): (&Buffer, u64), update: bool) -> Result<u64> {
        let need = if update {
            self.update_scratch
        } else {
            self.build_scratch
        };
        let align = self.scratch_alignment.max(1);
        let address = (scratch.device_address() + offset).div_ceil(align) * align;
        if address + need > scratch.device_address() + scratch.size() {
            return Err(refuse(
                self,
                format!(
                    "its scratch '{}' holds {} bytes; the build needs {} (build_scratch_size)",
                    scratch.name(),
                    scratch.size(),
                    self.build_scratch_size()
                ),
            ));
        }
        Ok(address)
    }

    /// Whether a refit (`update`) is allowed now: built with updates, and
    /// built before with `count` primitives.
    fn check_update(&self, update: bool, count: u32) -> Result<()> {
        if !update {
            return Ok(());
        }
        let contents = self.contents();
        let allowed = self
            .flags
            .contains(vk::BuildAccelerationStructureFlagsKHR::ALLOW_UPDATE);
        if !allowed || !contents.built || contents.count != count {
            return Err(refuse(
                self,
                format!(
                    "a refit needs a structure built before, with updates allowed and as many \
                     primitives ({count}; it holds {}, built: {}, updates allowed: {allowed})",
                    contents.count, contents.built
                ),
            ));
        }
        Ok(())
    }

    /// Records the build of this bottom level (made by
    /// [`for_triangles`](Self::for_triangles)) from `input`, or its refit
    /// to moved vertices (`update`: the same counts, updates allowed), in
    /// a pass that declares its
    /// [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild),
    /// the input buffers'
    /// [`Access::AccelerationBuildInput`](crate::graph::Access::AccelerationBuildInput)
    /// and `scratch`'s
    /// [`Access::AccelerationScratch`](crate::graph::Access::AccelerationScratch).
    /// A compactable one also writes its compacted size. Errors: a top
    /// level, more triangles or vertices than it was sized for, ranges
    /// outside their buffers, a scratch too small.
    pub fn record_build(
        &self,
        rec: &mut Recorder<'_>,
        input: &TriangleInput<'_>,
        scratch: &Buffer,
        update: bool,
    ) -> Result<()> {
        self.record_build_at(rec, input, (scratch, 0), update)
    }

    /// [`record_build`](Self::record_build) with its scratch from byte
    /// `offset` of `scratch` (builds of one pass share one).
    pub(crate) fn record_build_at(
        &self,
        rec: &mut Recorder<'_>,
        input: &TriangleInput<'_>,
        scratch: (&Buffer, u64),
        update: bool,
    ) -> Result<()> {
        self.check_triangles(input)?;
        self.check_update(update, input.triangle_count)?;
        let address = self.scratch_in(scratch, update)?;
        let geometry = triangle_geometry(
            &TriangleAddresses {
                vertices: input.vertices.device_address() + input.vertex_offset,
                stride: input.stride,
                max_vertex: input.vertex_count - 1,
                indices: input.indices.device_address() + input.index_offset,
            },
            self.opaque,
        );
        self.record(rec, geometry, (input.triangle_count, address, update));
        *self.contents() = Contents {
            built: true,
            count: input.triangle_count,
            ..Contents::default()
        };
        Ok(())
    }

    /// What is wrong with building this structure from `input`, if
    /// anything.
    fn check_triangles(&self, input: &TriangleInput<'_>) -> Result<()> {
        let why = if self.level != AccelerationLevel::Bottom {
            Some("it is a top level: build it from instances (record_build_instances)".into())
        } else if input.triangle_count == 0 || input.triangle_count > self.capacity {
            Some(format!(
                "{} triangles; it was sized for 1 to {}",
                input.triangle_count, self.capacity
            ))
        } else if input.vertex_count == 0 || input.vertex_count > self.max_vertices {
            Some(format!(
                "{} vertices; it was sized for 1 to {}",
                input.vertex_count, self.max_vertices
            ))
        } else if input.stride < 12 || !input.stride.is_multiple_of(4) {
            Some(format!(
                "a stride of {} bytes: positions take 12, strides are multiples of 4",
                input.stride
            ))
        } else {
            let vertex_end = input.vertex_offset
                + u64::from(input.vertex_count - 1) * u64::from(input.stride)
                + 12;
            let index_end = input.index_offset + u64::from(input.triangle_count) * 12;
            if !input.vertex_offset.is_multiple_of(4) || !input.index_offset.is_multiple_of(4) {
                Some("its vertex and index offsets must be multiples of 4".into())
            } else if vertex_end > input.vertices.size() {
                Some(format!(
                    "its vertices end at byte {vertex_end}, past '{}' ({} bytes)",
                    input.vertices.name(),
                    input.vertices.size()
                ))
            } else if index_end > input.indices.size() {
                Some(format!(
                    "its indices end at byte {index_end}, past '{}' ({} bytes)",
                    input.indices.name(),
                    input.indices.size()
                ))
            } else {
                None
            }
        };
        why.map_or(Ok(()), |why| Err(refuse(self, why)))
    }

    /// The bytes a build of this top level from `instances` reads (upload
    /// them with the frame), checked: 1 to its capacity, finite
    /// transforms, bottom levels.
    pub fn build_input(&self, instances: &[AccelerationInstance]) -> Result<Vec<u8>> {
        self.check_instances(instances)?;
        Ok(instance_bytes(instances))
    }

    /// What is wrong with building this structure from `instances`, if
    /// anything.
    fn check_instances(&self, instances: &[AccelerationInstance]) -> Result<()> {
        let why = if self.level != AccelerationLevel::Top {
            Some("it is a bottom level: build it from triangles (record_build)".into())
        } else if instances.len() > self.capacity as usize {
            Some(format!(
                "{} instances; it was sized for up to {}",
                instances.len(),
                self.capacity
            ))
        } else {
            instances_problem(instances)
        };
        why.map_or(Ok(()), |why| Err(refuse(self, why)))
    }

    /// Records the build of this top level (made by
    /// [`for_instances`](Self::for_instances)) from `instances`, whose
    /// bytes ([`build_input`](Self::build_input)) `input` holds, in a pass
    /// that declares its
    /// [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild),
    /// the input's
    /// [`Access::AccelerationBuildInput`](crate::graph::Access::AccelerationBuildInput),
    /// the scratch's [`Access::AccelerationScratch`](crate::graph::Access::AccelerationScratch)
    /// and [`Access::AccelerationBuildRead`](crate::graph::Access::AccelerationBuildRead)
    /// of each bottom level built in the same frame. It keeps the bottom
    /// levels alive, and a later refit moves these instances.
    pub fn record_build_instances(
        &self,
        rec: &mut Recorder<'_>,
        instances: &[AccelerationInstance],
        input: &Buffer,
        scratch: &Buffer,
    ) -> Result<()> {
        let bytes = Arc::new(self.build_input(instances)?);
        self.record_instances(rec, instances, (input, bytes), scratch)
    }

    /// [`record_build_instances`](Self::record_build_instances) of
    /// instances already checked, their bytes given (what `input` holds).
    pub(crate) fn record_instances(
        &self,
        rec: &mut Recorder<'_>,
        instances: &[AccelerationInstance],
        (input, bytes): (&Buffer, Arc<Vec<u8>>),
        scratch: &Buffer,
    ) -> Result<()> {
        self.check_instances(instances)?;
        if input.size() < bytes.len() as u64 {
            return Err(refuse(
                self,
                format!(
                    "its instances buffer '{}' holds {} bytes; {} instances need {}",
                    input.name(),
                    input.size(),
                    instances.len(),
                    bytes.len()
                ),
            ));
        }
        let unbuilt = instances.iter().find(|i| !i.blas.is_built());
        if let Some(i) = unbuilt {
            return Err(refuse(
                self,
                format!(
                    "it instances bottom level '{}', which is not built: build it in this \
                     frame's graph, before",
                    i.blas.name()
                ),
            ));
        }
        let address = self.scratch_in((scratch, 0), false)?;
        let count = instances.len() as u32;
        self.record(
            rec,
            instances_at(input.device_address()),
            (count, address, false),
        );
        *self.contents() = Contents {
            built: true,
            count,
            instances: instances.iter().map(|i| i.blas.clone()).collect(),
            template: bytes,
        };
        Ok(())
    }

    /// Records one build (or refit) of `geometry` with `count` primitives
    /// and the scratch at `scratch`, then, for a compactable structure,
    /// the query of its compacted size.
    fn record(
        &self,
        rec: &mut Recorder<'_>,
        geometry: vk::AccelerationStructureGeometryKHR<'_>,
        (count, scratch, update): (u32, u64, bool),
    ) {
        let geometries = [geometry];
        let mut info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(type_of(self.level))
            .flags(self.flags)
            .mode(if update {
                vk::BuildAccelerationStructureModeKHR::UPDATE
            } else {
                vk::BuildAccelerationStructureModeKHR::BUILD
            })
            .dst_acceleration_structure(self.raw)
            .geometries(&geometries)
            .scratch_data(vk::DeviceOrHostAddressKHR {
                device_address: scratch,
            });
        if update {
            info = info.src_acceleration_structure(self.raw);
        }
        let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
        // SAFETY: the structure was sized for `count` primitives of this
        // geometry (checked by the callers), the inputs and scratch are
        // buffers the pass declares, and the graph orders this pass after
        // every earlier use of them and of the structure.
        unsafe {
            self.loader.cmd_build_acceleration_structures(
                rec.raw(),
                std::slice::from_ref(&info),
                &[&range[..]],
            )
        };
        let Some(query) = &self.compaction else {
            return;
        };
        rec.memory_barrier(
            vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR,
            vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR,
            vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR,
            vk::AccessFlags2::ACCELERATION_STRUCTURE_READ_KHR,
        );
        let device = self.shared.device();
        // SAFETY: the pool is this structure's, of one compacted-size
        // query, reset before it is written; the build is ordered before
        // the write by the barrier above.
        unsafe {
            device.cmd_reset_query_pool(rec.raw(), query.pool, 0, 1);
            self.loader.cmd_write_acceleration_structures_properties(
                rec.raw(),
                &[self.raw],
                vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR,
                query.pool,
                0,
            )
        };
        // The frame being recorded is the next one submitted.
        query
            .written_at
            .store(self.shared.born() + 1, Ordering::Release);
    }
}

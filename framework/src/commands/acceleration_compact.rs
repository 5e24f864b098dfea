//! Compacting a bottom level built in a graph pass (issue 31). It takes
//! two frames, as it does on every API: the build writes the compacted
//! size into a query (`acceleration_record`), and once that frame has
//! finished ([`AccelerationStructure::compacted_size`]) a smaller structure
//! is made ([`AccelerationStructure::compaction_target`]) and a later frame
//! copies into it ([`AccelerationStructure::record_compact`]).

use std::sync::Arc;

use ash::vk;

use crate::commands::acceleration_build::{
    create_with_sizes, loader, triangle_geometry, Shape, TriangleAddresses,
};
use crate::commands::acceleration_record::refuse;
use crate::commands::Recorder;
use crate::context::Context;
use crate::error::Result;
use crate::memory::{AccelerationLevel, AccelerationStructure, Contents};

impl AccelerationStructure {
    /// The compacted size of a compactable bottom level a graph frame
    /// built, once that frame has finished (`None` before, or for a
    /// structure that is not compactable).
    pub fn compacted_size(&self) -> Option<u64> {
        let query = self.compaction.as_ref()?;
        let at = query.written_at();
        if at == 0 || self.shared.completed() < at {
            return None;
        }
        let mut size = [0u64];
        // SAFETY: the frame that reset and wrote the query has finished.
        unsafe {
            self.shared.device().get_query_pool_results(
                query.pool,
                0,
                &mut size,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .ok()?;
        Some(size[0])
    }

    /// Once its compacted size is known ([`compacted_size`](Self::compacted_size)):
    /// a bottom level of that size, not built, for a graph pass to copy
    /// this one into ([`RenderGraph::compact_bottom_level`](crate::graph::RenderGraph::compact_bottom_level)).
    /// `None` before.
    pub fn compaction_target(&self, ctx: &Context) -> Result<Option<Arc<AccelerationStructure>>> {
        let Some(size) = self.compacted_size() else {
            return Ok(None);
        };
        let loader = loader(ctx)?;
        let name = format!("{} (compacted)", self.name());
        self.compaction_copy(ctx, &loader, &name, size).map(Some)
    }

    /// A bottom level of `size` bytes like this one (its flags, counts and
    /// opacity), not built: a compacted copy's destination.
    pub(crate) fn compaction_copy(
        &self,
        ctx: &Context,
        loader: &ash::khr::acceleration_structure::Device,
        name: &str,
        size: u64,
    ) -> Result<Arc<AccelerationStructure>> {
        let sizes =
            vk::AccelerationStructureBuildSizesInfoKHR::default().acceleration_structure_size(size);
        let geometry = triangle_geometry(
            &TriangleAddresses {
                vertices: 0,
                stride: 12,
                max_vertex: self.max_vertices.saturating_sub(1),
                indices: 0,
            },
            self.opaque,
        );
        create_with_sizes(
            ctx,
            loader,
            &Shape {
                name,
                level: AccelerationLevel::Bottom,
                geometry,
                capacity: self.primitive_count(),
                flags: self.flags & !vk::BuildAccelerationStructureFlagsKHR::ALLOW_COMPACTION,
                max_vertices: self.max_vertices,
                compaction_query: false,
            },
            &sizes,
        )
    }

    /// Records the compacting copy of this built bottom level into `into`
    /// ([`compaction_target`](Self::compaction_target)'s), in a pass that
    /// declares this one's
    /// [`Access::AccelerationBuildRead`](crate::graph::Access::AccelerationBuildRead)
    /// and `into`'s [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild).
    pub fn record_compact(
        &self,
        rec: &mut Recorder<'_>,
        into: &AccelerationStructure,
    ) -> Result<()> {
        let size = self.compacted_size();
        let fits = size.is_some_and(|s| s <= into.storage_size());
        if self.level != AccelerationLevel::Bottom || !self.is_built() || !fits {
            return Err(refuse(
                into,
                format!(
                    "compacting '{}' into it needs a built, compactable bottom level whose \
                     compacted size is known, and a destination made by its compaction_target",
                    self.name()
                ),
            ));
        }
        let copy = vk::CopyAccelerationStructureInfoKHR::default()
            .src(self.raw)
            .dst(into.raw)
            .mode(vk::CopyAccelerationStructureModeKHR::COMPACT);
        // SAFETY: the source was built with ALLOW_COMPACTION (it has a
        // compaction query) and its compacted size fits the destination;
        // the graph orders the pass after the source's build.
        unsafe {
            self.loader
                .cmd_copy_acceleration_structure(rec.raw(), &copy)
        };
        *into.contents() = Contents {
            built: true,
            count: self.primitive_count(),
            ..Contents::default()
        };
        Ok(())
    }
}

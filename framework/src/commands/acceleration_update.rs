//! Changing built acceleration structures (issue 31): refitting a top
//! level to moved instances (a refit keeps the tree and moves its boxes:
//! cheaper than a build, for animation), and compacting a bottom level into
//! the bytes it needs. Both run now, in one-shot submissions; a refit
//! first waits for the frames that may trace the structure (a refit every
//! frame belongs in a graph pass, the next step).

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

use crate::commands::acceleration_build::{
    after_build, instance_buffer, instance_bytes, instances_at, loader, scratch, submit_build,
    AccelerationInstance,
};
use crate::context::Context;
use crate::error::{Error, Result, VkContext};
use crate::memory::{AccelerationLevel, AccelerationStructure, Buffer};

impl AccelerationStructure {
    /// Refits this top level to `instances`: as many as it was built with,
    /// each placing the same bottom level as before (only transforms,
    /// custom indices and masks change). Waits for the frames that may be
    /// tracing it first, then refits on the device (waited for).
    pub fn refit(&self, ctx: &Context, instances: &[AccelerationInstance]) -> Result<()> {
        let loader = loader(ctx)?;
        self.check_refit(instances)?;
        // No frame may trace it while it changes.
        self.shared.wait_frames_since(self.born);
        let input = instance_buffer(ctx, self.name(), instances)?;
        let geometries = [instances_at(input.device_address())];
        let (_scratch, address) = scratch(ctx, self.update_scratch)?;
        let info = self.update_info(&geometries, address);
        // Built with ALLOW_UPDATE and as many instances; no frame traces
        // it (waited for above).
        submit_build(ctx, &loader, &info, instances.len() as u32)?;
        self.contents().template = Arc::new(instance_bytes(instances));
        Ok(())
    }

    /// The build info of a refit of this top level in place, reading
    /// `geometries` and using the scratch at `scratch`.
    fn update_info<'g>(
        &self,
        geometries: &'g [vk::AccelerationStructureGeometryKHR<'g>],
        scratch: u64,
    ) -> vk::AccelerationStructureBuildGeometryInfoKHR<'g> {
        vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(vk::AccelerationStructureTypeKHR::TOP_LEVEL)
            .flags(self.flags)
            .mode(vk::BuildAccelerationStructureModeKHR::UPDATE)
            .src_acceleration_structure(self.raw)
            .dst_acceleration_structure(self.raw)
            .geometries(geometries)
            .scratch_data(vk::DeviceOrHostAddressKHR {
                device_address: scratch,
            })
    }

    /// Whether `instances` can refit this top level: as many as it was
    /// built with, the same bottom levels, finite transforms.
    fn check_refit(&self, instances: &[AccelerationInstance]) -> Result<()> {
        let fail = |why: String| Error::InvalidInput {
            what: format!("refitting acceleration structure '{}'", self.name()),
            why,
        };
        if self.level() != AccelerationLevel::Top || self.refit_scratch.is_none() {
            return Err(fail(
                "it is a bottom level, or a top level built without updates: refit top levels \
                 built to allow them (rebuild a bottom level)"
                    .into(),
            ));
        }
        let contents = self.contents();
        if !contents.built {
            return Err(fail("it is not built yet: build it first".into()));
        }
        if instances.len() != contents.count as usize {
            return Err(fail(format!(
                "{} instances, but it was built with {}: a refit keeps the count (build a new \
                 top level)",
                instances.len(),
                contents.count
            )));
        }
        for (k, (new, old)) in instances.iter().zip(&contents.instances).enumerate() {
            if !Arc::ptr_eq(&new.blas, old) {
                return Err(fail(format!(
                    "instance {k} places another bottom level than it did: a refit keeps them"
                )));
            }
            if !new.transform.is_finite() || new.custom_index >= 1 << 24 || new.hit_group >= 1 << 24
            {
                return Err(fail(format!(
                    "instance {k}'s transform is not finite or its custom index or hit group \
                     is past 24 bits"
                )));
            }
        }
        Ok(())
    }

    /// The instances this top level was built with (their bottom levels,
    /// custom indices, masks and hit groups), each placed by its transform
    /// in `transforms` instead (one an instance, affine: the last row is
    /// ignored; every element finite), checked: what a refit reads when
    /// only the instances move.
    /// Write them straight into the frame's upload
    /// ([`Moved::write_into`] in [`RenderGraph::upload_with`](crate::graph::RenderGraph::upload_with)),
    /// or take their bytes ([`AccelerationStructure::moved_input`]).
    pub fn moved(&self, transforms: &[Mat4]) -> Result<Moved<'_>> {
        let fail = |why: String| Error::InvalidInput {
            what: format!(
                "moving the instances of acceleration structure '{}'",
                self.name()
            ),
            why,
        };
        let count = self.primitive_count();
        if self.level() != AccelerationLevel::Top || transforms.len() != count as usize {
            return Err(fail(format!(
                "{} transforms for a {:?} level of {count}: give one a top level's instance",
                transforms.len(),
                self.level(),
            )));
        }
        if let Some(k) = transforms.iter().position(|m| !m.is_finite()) {
            return Err(fail(format!("transform {k} is not finite")));
        }
        let rows = transforms
            .iter()
            .map(|m| {
                // Row-major 3×4: the transform's first three rows.
                let t = m.transpose();
                let (x, y, z) = (t.x_axis, t.y_axis, t.z_axis);
                [x.x, x.y, x.z, x.w, y.x, y.y, y.z, y.w, z.x, z.y, z.z, z.w]
            })
            .collect();
        Ok(Moved {
            template: self.contents().template.clone(),
            structure: std::marker::PhantomData,
            rows,
        })
    }

    /// [`AccelerationStructure::moved`]'s bytes: byte for byte the
    /// [`refit_input`](AccelerationStructure::refit_input) of the built
    /// instances with these transforms.
    pub fn moved_input(&self, transforms: &[Mat4]) -> Result<Vec<u8>> {
        let moved = self.moved(transforms)?;
        let mut bytes = vec![0; moved.len() as usize];
        moved.write_into(&mut bytes);
        Ok(bytes)
    }

    /// The bytes a refit recorded in a graph pass reads: `instances`,
    /// checked as [`AccelerationStructure::refit`] checks them, as
    /// `VkAccelerationStructureInstanceKHR`s (upload them with the frame:
    /// [`RenderGraph::upload`](crate::graph::RenderGraph::upload)).
    pub fn refit_input(&self, instances: &[AccelerationInstance]) -> Result<Vec<u8>> {
        self.check_refit(instances)?;
        Ok(instance_bytes(instances))
    }

    /// Records a refit of this top level from `instances` (a buffer holding
    /// [`AccelerationStructure::refit_input`]'s bytes) in a graph pass that
    /// declares the structure's
    /// [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild)
    /// and the input's
    /// [`Access::AccelerationBuildInput`](crate::graph::Access::AccelerationBuildInput).
    /// The refit's scratch is the structure's own, ordered after every
    /// earlier command (a frame in flight may be refitting it).
    pub fn record_refit(
        &self,
        rec: &mut crate::commands::Recorder<'_>,
        instances: &Buffer,
    ) -> Result<()> {
        let fail = |why: String| Error::InvalidInput {
            what: format!(
                "a recorded refit of acceleration structure '{}'",
                self.name()
            ),
            why,
        };
        let Some((_, scratch)) = &self.refit_scratch else {
            return Err(fail("it is a bottom level: refit top levels".into()));
        };
        self.record_update(rec, instances, *scratch)
    }

    /// Records the update build from `instances` with the scratch at
    /// `scratch` (checked by the callers), after every earlier command.
    fn record_update(
        &self,
        rec: &mut crate::commands::Recorder<'_>,
        instances: &Buffer,
        scratch: u64,
    ) -> Result<()> {
        let (count, built) = {
            let c = self.contents();
            (c.count, c.built)
        };
        let need = u64::from(count) * 64;
        if !built || instances.size() < need {
            return Err(Error::InvalidInput {
                what: format!(
                    "a recorded refit of acceleration structure '{}'",
                    self.name()
                ),
                why: format!(
                    "it must be built, and its instances buffer '{}' holds {} bytes; {} \
                     instances need {need}",
                    instances.name(),
                    instances.size(),
                    count
                ),
            });
        }
        let geometries = [instances_at(instances.device_address())];
        let info = self.update_info(&geometries, scratch);
        let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
        // The structure (and its own scratch) may be in use by an earlier
        // frame's trace or refit.
        rec.memory_barrier(
            vk::PipelineStageFlags2::ALL_COMMANDS,
            vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR,
            vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR,
            vk::AccessFlags2::ACCELERATION_STRUCTURE_READ_KHR
                | vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR,
        );
        // SAFETY: built with ALLOW_UPDATE and this many instances; the
        // graph orders this frame's traces after the pass, the barrier
        // above orders it after earlier frames' use of the scratch, and the
        // input buffer holds the instances.
        unsafe {
            self.loader.cmd_build_acceleration_structures(
                rec.raw(),
                std::slice::from_ref(&info),
                &[&range[..]],
            )
        };
        Ok(())
    }

    /// The bytes a refit's scratch takes: a graph buffer of this size
    /// declared [`Access::AccelerationScratch`](crate::graph::Access::AccelerationScratch)
    /// serves [`AccelerationStructure::record_refit_with`] (its start
    /// aligned within it).
    pub fn refit_scratch_size(&self) -> u64 {
        self.update_scratch + self.scratch_alignment
    }

    /// [`AccelerationStructure::record_refit`] with the scratch a graph
    /// pass declares ([`Access::AccelerationScratch`](crate::graph::Access::AccelerationScratch),
    /// [`refit_scratch_size`](AccelerationStructure::refit_scratch_size)
    /// bytes): a transient the graph aliases with others, instead of the
    /// structure's own. The pass must also declare the structure's
    /// [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild)
    /// and the input's
    /// [`Access::AccelerationBuildInput`](crate::graph::Access::AccelerationBuildInput).
    pub fn record_refit_with(
        &self,
        rec: &mut crate::commands::Recorder<'_>,
        instances: &Buffer,
        scratch: &Buffer,
    ) -> Result<()> {
        let align = self.scratch_alignment.max(1);
        let address = scratch.device_address().div_ceil(align) * align;
        let end = address + self.update_scratch;
        if self.refit_scratch.is_none() || end > scratch.device_address() + scratch.size() {
            return Err(Error::InvalidInput {
                what: format!(
                    "a recorded refit of acceleration structure '{}'",
                    self.name()
                ),
                why: format!(
                    "its scratch '{}' holds {} bytes; a refit needs {} (refit_scratch_size), \
                     and only top levels refit",
                    scratch.name(),
                    scratch.size(),
                    self.refit_scratch_size()
                ),
            });
        }
        self.record_update(rec, instances, address)
    }

    /// A compacted copy of this bottom level: the same triangles in the
    /// bytes the device says they need (often half). The original can be
    /// dropped once the copy replaces it in the top levels built after.
    pub fn compacted(&self, ctx: &Context) -> Result<Arc<AccelerationStructure>> {
        let loader = loader(ctx)?;
        if self.level() != AccelerationLevel::Bottom {
            return Err(Error::InvalidInput {
                what: format!("compacting acceleration structure '{}'", self.name()),
                why: "it is a top level: compact bottom levels".into(),
            });
        }
        let device = ctx.shared.device();
        let pool_info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR)
            .query_count(1);
        // SAFETY: a plain query pool on a device with acceleration structures.
        let pool = unsafe { device.create_query_pool(&pool_info, None) }
            .vk("vkCreateQueryPool (compacted size)")?;
        let queried = ctx.submit(|rec| {
            // SAFETY: the pool is fresh; the structure is built (its build's
            // barrier precedes this submission).
            unsafe {
                device.cmd_reset_query_pool(rec.raw(), pool, 0, 1);
                loader.cmd_write_acceleration_structures_properties(
                    rec.raw(),
                    &[self.raw],
                    vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR,
                    pool,
                    0,
                )
            };
            Ok(())
        });
        let mut size = [0u64];
        let read = queried.and_then(|()| {
            // SAFETY: the query was written by the submission waited for.
            unsafe {
                device.get_query_pool_results(pool, 0, &mut size, vk::QueryResultFlags::TYPE_64)
            }
            .vk("vkGetQueryPoolResults (compacted size)")
        });
        // SAFETY: the submission that used the pool was waited for.
        unsafe { device.destroy_query_pool(pool, None) };
        read?;
        let name = format!("{} (compacted)", self.name());
        let compact = self.compaction_copy(ctx, &loader, &name, size[0])?;
        let raw = compact.raw;
        let copy = vk::CopyAccelerationStructureInfoKHR::default()
            .src(self.raw)
            .dst(raw)
            .mode(vk::CopyAccelerationStructureModeKHR::COMPACT);
        ctx.submit(|rec| {
            // SAFETY: the source was built with ALLOW_COMPACTION; the
            // destination has the compacted size.
            unsafe { loader.cmd_copy_acceleration_structure(rec.raw(), &copy) };
            after_build(rec);
            Ok(())
        })?;
        compact.contents().built = true;
        Ok(compact)
    }

    /// The bytes its storage takes (compare a [`compacted`](Self::compacted) copy).
    pub fn storage_size(&self) -> u64 {
        self._storage.size()
    }
}

/// A top level's instances as built, moved to checked transforms
/// ([`AccelerationStructure::moved`]).
#[derive(Debug)]
pub struct Moved<'a> {
    /// The instances as built (their bytes).
    template: Arc<Vec<u8>>,
    structure: std::marker::PhantomData<&'a AccelerationStructure>,
    /// Each instance's transform, row-major 3×4.
    rows: Vec<[f32; 12]>,
}

impl Moved<'_> {
    /// Bytes the instances take (64 an instance).
    pub fn len(&self) -> u64 {
        self.template.len() as u64
    }

    /// Whether there are no instances (never, for a built top level).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Writes the instances as `VkAccelerationStructureInstanceKHR`s into
    /// `out` (as many bytes as [`Moved::len`]; a shorter `out` takes the
    /// instances that fit).
    pub fn write_into(&self, out: &mut [u8]) {
        let template = &self.template;
        let n = out.len().min(template.len());
        out[..n].copy_from_slice(&template[..n]);
        for (instance, row) in out[..n].chunks_exact_mut(64).zip(&self.rows) {
            for (to, f) in instance[..48].chunks_exact_mut(4).zip(row) {
                to.copy_from_slice(&f.to_ne_bytes());
            }
        }
    }
}

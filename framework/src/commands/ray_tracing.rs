//! A bound ray-tracing pipeline's scope: bind sets, push constants, trace.

use ash::vk;

use super::compute::{bind_set, push};
use super::Recorder;
use crate::descriptors::BindableSet;
use crate::error::Result;
use crate::pipeline::RayTracingPipeline;

/// A bound ray-tracing pipeline: bind sets, push constants, trace rays
/// through its shader binding table.
pub struct Tracing<'r, 'a> {
    pub(super) rec: &'r mut Recorder<'a>,
    pub(super) pipeline: &'r RayTracingPipeline,
}

impl Tracing<'_, '_> {
    /// Binds `set` at its set number. Fails when it was written for another
    /// layout.
    pub fn bind_descriptor_set(&mut self, set: &impl BindableSet) -> Result<()> {
        bind_set(
            self.rec,
            vk::PipelineBindPoint::RAY_TRACING_KHR,
            self.pipeline,
            set,
        )
    }

    /// Sets push constants `data` at `offset`.
    pub fn push_constants(&mut self, offset: u32, data: &[u8]) -> Result<()> {
        push(self.rec, self.pipeline, offset, data)
    }

    /// Launches `width`×`height`×`depth` rays of the ray-generation shader,
    /// its misses and hits found through the pipeline's table. Fails when
    /// the size is past the device's limits.
    pub fn trace_rays(&mut self, width: u32, height: u32, depth: u32) -> Result<()> {
        self.pipeline
            .check_trace([width, height, depth], &self.rec.shared.info)?;
        let [raygen, miss, hit, callable] = self.pipeline.binding_table().regions();
        // SAFETY: a ray-tracing pipeline is bound; the regions lie in its
        // table's live buffer, aligned as the device asks; the size is
        // within the device's limits.
        unsafe {
            self.pipeline.loader().cmd_trace_rays(
                self.rec.raw(),
                &raygen,
                &miss,
                &hit,
                &callable,
                width,
                height,
                depth,
            )
        };
        Ok(())
    }
}

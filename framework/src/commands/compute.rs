//! A bound compute pipeline's scope, and the set binding and push-constant
//! checks it shares with a bound ray-tracing pipeline.

use ash::vk;

use super::Recorder;
use crate::descriptors::BindableSet;
use crate::error::{Error, Result};
use crate::pipeline::{ComputePipeline, LayoutSource};

/// A bound compute pipeline: bind sets, push constants, dispatch.
pub struct Compute<'r, 'a> {
    pub(super) rec: &'r mut Recorder<'a>,
    pub(super) pipeline: &'r ComputePipeline,
}

impl Compute<'_, '_> {
    /// Binds `set` at its set number. Fails when it was written for another
    /// layout.
    pub fn bind_descriptor_set(&mut self, set: &impl BindableSet) -> Result<()> {
        bind_set(self.rec, vk::PipelineBindPoint::COMPUTE, self.pipeline, set)
    }

    /// Sets push constants `data` at `offset`.
    pub fn push_constants(&mut self, offset: u32, data: &[u8]) -> Result<()> {
        push(self.rec, self.pipeline, offset, data)
    }

    /// Dispatches `x`×`y`×`z` workgroups.
    pub fn dispatch(&mut self, x: u32, y: u32, z: u32) {
        // SAFETY: a compute pipeline is bound.
        unsafe { self.rec.device().cmd_dispatch(self.rec.raw(), x, y, z) };
    }
}

/// Binds `set` for `layout`'s pipeline at `point`, after checking it was
/// written for that layout's set of its number.
pub(super) fn bind_set(
    rec: &mut Recorder<'_>,
    point: vk::PipelineBindPoint,
    layout: &dyn LayoutSource,
    set: &impl BindableSet,
) -> Result<()> {
    let expected = layout.resources().sets.get(set.index() as usize);
    if expected.map(Vec::as_slice) != Some(set.bindings()) {
        return Err(Error::InvalidInput {
            what: format!("descriptor set {}", set.index()),
            why: "it was written for a pipeline whose set has other bindings".to_string(),
        });
    }
    // SAFETY: the set matches the bound layout and borrows its resources.
    unsafe {
        rec.device().cmd_bind_descriptor_sets(
            rec.raw(),
            point,
            layout.raw_layout(),
            set.index(),
            &[set.raw()],
            &[],
        )
    };
    Ok(())
}

/// Pushes `data` at `offset` for `layout`, after checking the bytes lie in
/// its push-constant range.
pub(super) fn push(
    rec: &mut Recorder<'_>,
    layout: &dyn LayoutSource,
    offset: u32,
    data: &[u8],
) -> Result<()> {
    let range = layout.resources().push_constants;
    let end = offset as u64 + data.len() as u64;
    let ok = range.is_some_and(|(lo, size, _)| {
        offset >= lo
            && end <= (lo + size) as u64
            && offset.is_multiple_of(4)
            && data.len().is_multiple_of(4)
    });
    let Some((_, _, stages)) = range.filter(|_| ok) else {
        return Err(Error::InvalidInput {
            what: format!("push constants at {offset}..{end}"),
            why: format!(
                "pipeline '{}' has the push-constant range {range:?}",
                layout.pipeline_name()
            ),
        });
    };
    // SAFETY: the range lies within the layout's push-constant range.
    unsafe {
        rec.device()
            .cmd_push_constants(rec.raw(), layout.raw_layout(), stages, offset, data)
    };
    Ok(())
}

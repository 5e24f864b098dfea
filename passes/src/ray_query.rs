//! What the ray-query passes ([`crate::ambient_occlusion`],
//! [`crate::shadows`]) share: a compute pipeline of a WGSL ray-query
//! shader, made only where the device has ray queries.

use lanterna::{ComputePipeline, Context, Error, Feature, Result, ShaderModule};

/// The compute pipeline of ray-query shader `words` (named `name`), with
/// its module; [`Error::MissingFeatures`] without ray queries, before any
/// shader is made.
pub(crate) fn ray_query_pipeline(
    ctx: &Context,
    name: &str,
    words: &[u32],
) -> Result<(ShaderModule, ComputePipeline)> {
    if !ctx.features().contains(Feature::RayQuery) {
        return Err(Error::MissingFeatures {
            device: ctx.device_info().name.clone(),
            missing: Feature::RayQuery.into(),
        });
    }
    let module = ShaderModule::new(ctx, name, words)?;
    let pipeline = ComputePipeline::new(ctx, name, &module)?;
    Ok((module, pipeline))
}

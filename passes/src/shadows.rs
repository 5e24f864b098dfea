//! Ray-traced hard shadows (issue 31): a compute pass that reads a
//! G-buffer's world positions and normals and, for each pixel and each of
//! the scene's lights (the [`SceneUniform`](crate::lighting::SceneUniform)'s,
//! up to eight: directional, point and spot), casts one ray toward the
//! light through a top-level acceleration structure. The lighting pass
//! counts a light only where it is seen
//! ([`DeferredLighting::declare_traced`](crate::lighting::DeferredLighting::declare_traced)).
//!
//! A device without ray queries gets [`lanterna::Error::MissingFeatures`]
//! from [`RayTracedShadows::new`].

use lanterna::graph::{BufferHandle, Dispatch, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{vk, AccelerationStructure, Buffer, ComputePipeline, Context, Result, ShaderModule};

/// The visibility image's format: per pixel, the bits of the lights it
/// sees (bit i: light i), as a float.
pub const VISIBILITY_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// The shadow pass's pipeline; see the module documentation.
#[derive(Debug)]
pub struct RayTracedShadows {
    pipeline: ComputePipeline,
    _module: ShaderModule,
}

/// What a lighting pass traces its shadows with.
#[derive(Debug, Clone, Copy)]
pub struct Shadowed<'a> {
    /// The shadow pass.
    pub pass: &'a RayTracedShadows,
    /// The scene's top level, and its handle in this frame's graph
    /// ([`RenderGraph::import_acceleration_structure`]).
    pub tlas: (&'a AccelerationStructure, BufferHandle),
}

impl RayTracedShadows {
    /// The pass's pipeline; [`lanterna::Error::MissingFeatures`] without ray queries.
    pub fn new(ctx: &Context) -> Result<Self> {
        let (module, pipeline) = crate::ray_query::ray_query_pipeline(
            ctx,
            "ray_traced_shadows.comp.wgsl",
            lanterna_shaders::RAY_TRACED_SHADOWS_COMP_WGSL,
        )?;
        Ok(RayTracedShadows {
            pipeline,
            _module: module,
        })
    }

    /// Declares the pass: which of `scene`'s lights each surface of
    /// `position` and `normal` (a G-buffer's world positions, w = 1 on a
    /// surface, and normals) sees in `tlas`, traced as `tlas_handle`.
    /// Returns the visibility image ([`VISIBILITY_FORMAT`]).
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        (position, normal): (ImageHandle, ImageHandle),
        (tlas, tlas_handle): (&'a AccelerationStructure, BufferHandle),
        scene: &'a Buffer,
    ) -> ImageHandle {
        let (w, h) = g.image_extent(position);
        let out = g.image("visibility", ImageInfo::new_2d(VISIBILITY_FORMAT, w, h));
        let mut push = Vec::with_capacity(8);
        for word in [w, h] {
            push.extend_from_slice(&word.to_le_bytes());
        }
        g.add_compute_pass("ray-traced shadows").dispatch(
            Dispatch::new(&self.pipeline)
                .trace("tlas", tlas, tlas_handle)
                .texture("gPosition", position)
                .texture("gNormal", normal)
                .external_buffer("scene", scene)
                .storage_image("visibility", out)
                .push_constants(&push)
                .groups_for(w, h),
        );
        out
    }
}

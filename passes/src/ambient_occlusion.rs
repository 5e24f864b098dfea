//! Ray-traced ambient occlusion (issue 31): a compute pass that reads a
//! G-buffer's world positions and normals and, for each pixel, traces
//! cosine-weighted rays about the normal through a top-level acceleration
//! structure; the fraction that escapes within a radius is what the
//! ambient term keeps. [`DeferredLighting::declare_occluded`](crate::lighting::DeferredLighting::declare_occluded)
//! multiplies the ambient term of every ambient model by it.
//!
//! A device without ray queries gets [`lanterna::Error::MissingFeatures`]
//! from [`AmbientOcclusion::new`]; a caller that wants today's picture
//! there draws without occlusion (the scene renderers will say so in one
//! line).

use lanterna::graph::{BufferHandle, Dispatch, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{
    vk, AccelerationStructure, ComputePipeline, Context, Error, Feature, Result, ShaderModule,
};

/// The occlusion image's format (one float a pixel, 1 = unoccluded).
pub const OCCLUSION_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// How occlusion is traced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcclusionSettings {
    /// Rays a pixel: `strata × strata`, one through each stratum's centre
    /// of the cosine-weighted hemisphere (8: 64 rays).
    pub strata: u32,
    /// How far an occluder counts (world units; `f32::INFINITY`: any
    /// distance, the closed form's).
    pub radius: f32,
    /// Turns the pattern about the normal (radians): frames that
    /// accumulate occlusion turn it each frame.
    pub rotation: f32,
}

impl Default for OcclusionSettings {
    fn default() -> Self {
        OcclusionSettings {
            strata: 8,
            radius: 1.0,
            rotation: 0.0,
        }
    }
}

/// The most strata a side (4,096 rays a pixel).
pub const MAX_STRATA: u32 = 64;

/// The occlusion pass's pipeline; see the module documentation.
#[derive(Debug)]
pub struct AmbientOcclusion {
    pipeline: ComputePipeline,
    _module: ShaderModule,
}

impl AmbientOcclusion {
    /// The pass's pipeline; [`Error::MissingFeatures`] without ray queries.
    pub fn new(ctx: &Context) -> Result<Self> {
        if !ctx.features().contains(Feature::RayQuery) {
            return Err(Error::MissingFeatures {
                device: ctx.device_info().name.clone(),
                missing: Feature::RayQuery.into(),
            });
        }
        let module = ShaderModule::new(
            ctx,
            "ray_traced_occlusion.comp.wgsl",
            lanterna_shaders::RAY_TRACED_OCCLUSION_COMP_WGSL,
        )?;
        let pipeline = ComputePipeline::new(ctx, "ray-traced occlusion", &module)?;
        Ok(AmbientOcclusion {
            pipeline,
            _module: module,
        })
    }

    /// Declares the pass: the occlusion of the surfaces `position` and
    /// `normal` (a G-buffer's world positions, w = 1 where there is a
    /// surface, and normals) see in `tlas`, traced as `tlas_handle`
    /// ([`RenderGraph::import_acceleration_structure`]). Returns the
    /// occlusion image ([`OCCLUSION_FORMAT`], the G-buffer's size).
    /// Settings out of range (no strata, more than [`MAX_STRATA`], a radius
    /// that is not positive, NaN) are an error naming them.
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        (position, normal): (ImageHandle, ImageHandle),
        (tlas, tlas_handle): (&'a AccelerationStructure, BufferHandle),
        settings: OcclusionSettings,
    ) -> Result<ImageHandle> {
        let ok = (1..=MAX_STRATA).contains(&settings.strata)
            && settings.radius > 0.0
            && settings.rotation.is_finite();
        if !ok {
            return Err(Error::InvalidInput {
                what: "ambient occlusion settings".into(),
                why: format!(
                    "{settings:?}: give 1 to {MAX_STRATA} strata, a positive radius and a \
                     finite rotation"
                ),
            });
        }
        let (w, h) = g.image_extent(position);
        let out = g.image("occlusion", ImageInfo::new_2d(OCCLUSION_FORMAT, w, h));
        let radius = if settings.radius.is_finite() {
            settings.radius
        } else {
            f32::MAX
        };
        // The shader's Settings: size (vec2<u32>), strata, radius,
        // rotation (20 bytes of push constants).
        let mut push = Vec::with_capacity(20);
        for word in [w, h, settings.strata] {
            push.extend_from_slice(&word.to_le_bytes());
        }
        push.extend_from_slice(&radius.to_le_bytes());
        push.extend_from_slice(&settings.rotation.to_le_bytes());
        g.add_compute_pass("ray-traced occlusion").dispatch(
            Dispatch::new(&self.pipeline)
                .trace("scene", tlas, tlas_handle)
                .texture("gPosition", position)
                .texture("gNormal", normal)
                .storage_image("occlusion", out)
                .push_constants(&push)
                .groups_for(w, h),
        );
        Ok(out)
    }
}

//! Ray-traced ambient occlusion (issue 31): a compute pass that reads a
//! G-buffer's world positions and normals and, for each pixel, traces
//! cosine-weighted rays about the normal through a top-level acceleration
//! structure; the fraction that escapes within a radius is what the
//! ambient term keeps. [`DeferredLighting::declare_traced`](crate::lighting::DeferredLighting::declare_traced)
//! multiplies the ambient term of every ambient model by it.
//!
//! A device without ray queries gets [`lanterna::Error::MissingFeatures`]
//! from [`AmbientOcclusion::new`]; a caller that wants today's picture
//! there draws without occlusion.

use lanterna::graph::{BufferHandle, Dispatch, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{vk, AccelerationStructure, ComputePipeline, Context, Error, Result, ShaderModule};

use crate::temporal::Accumulation;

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
    /// Shifts every sample in the unit square of the hemisphere's
    /// parameters (wrapped; each in `[0, 1)`): frames that accumulate
    /// shift it each frame ([`OcclusionSettings::for_frame`]).
    pub offset: [f32; 2],
}

impl OcclusionSettings {
    /// These settings with the offset of frame `frame` of an accumulation
    /// (the Halton sequence in bases 2 and 3), so that the frames' samples
    /// fill each stratum.
    pub fn for_frame(self, frame: u32) -> Self {
        OcclusionSettings {
            offset: [
                crate::temporal::halton(frame + 1, 2),
                crate::temporal::halton(frame + 1, 3),
            ],
            ..self
        }
    }
}

impl Default for OcclusionSettings {
    fn default() -> Self {
        OcclusionSettings {
            strata: 8,
            radius: 1.0,
            offset: [0.0, 0.0],
        }
    }
}

/// What a lighting pass traces its occlusion with
/// ([`DeferredLighting::declare_traced`](crate::lighting::DeferredLighting::declare_traced)).
#[derive(Debug, Clone, Copy)]
pub struct Occluded<'a> {
    /// The occlusion pass.
    pub pass: &'a AmbientOcclusion,
    /// The scene's top level, and its handle in this frame's graph
    /// ([`RenderGraph::import_acceleration_structure`]).
    pub tlas: (&'a AccelerationStructure, BufferHandle),
    /// Rays and radius.
    pub settings: OcclusionSettings,
    /// Averages the frames since the last reset: the accumulation pass
    /// and this frame's number since then (0 restarts it: give 0 when the
    /// camera or the scene moved). Each frame shifts its rays
    /// ([`OcclusionSettings::for_frame`]), so the average converges.
    pub accumulate: Option<(&'a Accumulation, u32)>,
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
        let (module, pipeline) = crate::ray_query::ray_query_pipeline(
            ctx,
            "ray_traced_occlusion.comp.wgsl",
            lanterna_shaders::RAY_TRACED_OCCLUSION_COMP_WGSL,
        )?;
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
            && settings
                .offset
                .iter()
                .all(|o| o.is_finite() && (0.0..1.0).contains(o));
        if !ok {
            return Err(Error::InvalidInput {
                what: "ambient occlusion settings".into(),
                why: format!(
                    "{settings:?}: give 1 to {MAX_STRATA} strata, a positive radius and an \
                     offset in [0, 1)²"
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
        // The shader's Settings: size (vec2<u32>), strata, radius, offset
        // (vec2<f32>, at 16): 24 bytes of push constants.
        let mut push = Vec::with_capacity(24);
        for word in [w, h, settings.strata] {
            push.extend_from_slice(&word.to_le_bytes());
        }
        for f in [radius, settings.offset[0], settings.offset[1]] {
            push.extend_from_slice(&f.to_le_bytes());
        }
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

    /// The occlusion `occluded` asks for of the G-buffer surfaces
    /// `position` and `normal`: this frame's ([`AmbientOcclusion::declare`]),
    /// or the running average of the frames since the last reset (its
    /// history's current image, [`crate::temporal::HISTORY_FORMAT`], the
    /// occlusion in r).
    pub fn declare_for<'a>(
        g: &mut RenderGraph<'a>,
        gbuffer: (ImageHandle, ImageHandle),
        occluded: Occluded<'a>,
    ) -> Result<ImageHandle> {
        let Some((accumulation, frame)) = occluded.accumulate else {
            return occluded
                .pass
                .declare(g, gbuffer, occluded.tlas, occluded.settings);
        };
        let settings = occluded.settings.for_frame(frame);
        let this_frame = occluded.pass.declare(g, gbuffer, occluded.tlas, settings)?;
        Ok(accumulation
            .declare(g, "occlusion history", this_frame, frame)
            .current)
    }
}

//! Ray-traced shadows (issue 31): a compute pass that reads a G-buffer's
//! world positions and normals and, for each pixel and each of the scene's
//! lights (the [`SceneUniform`](crate::lighting::SceneUniform)'s, up to
//! eight: directional, point and spot), casts rays toward the light
//! through a top-level acceleration structure. A light of radius 0 casts
//! one ray: a hard shadow. A light with a radius ([`ShadowSettings::radii`])
//! casts strata² rays toward points of the disc it shows, each pixel at
//! its own place in each stratum (interleaved gradient noise): a soft
//! shadow, averaged over frames when the caller accumulates it
//! ([`Shadowed::accumulate`]). The lighting pass counts each light as much
//! as reaches the pixel
//! ([`DeferredLighting::declare_traced`](crate::lighting::DeferredLighting::declare_traced)).
//!
//! A device without ray queries gets [`lanterna::Error::MissingFeatures`]
//! from [`RayTracedShadows::new`].

use lanterna::graph::{BufferHandle, Dispatch, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{
    vk, AccelerationStructure, Buffer, ComputePipeline, Context, Error, Result, ShaderModule,
};

use crate::lighting::MAX_LIGHTS;
use crate::temporal::Accumulation;

/// The visibility images' format: per pixel, what of each of four lights
/// reaches it (1: all, 0: in its shadow).
pub const VISIBILITY_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// The most strata a side of a soft shadow's rays (256 rays a light).
pub const MAX_SHADOW_STRATA: u32 = 16;

/// How shadows are traced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowSettings {
    /// Each light's radius, by its place among the scene's lights (0, the
    /// default: a point, one ray, a hard shadow): a point or spot light is
    /// a ball of this radius (world units), a directional light a disc of
    /// this angular radius (radians, at most 1.5).
    pub radii: [f32; MAX_LIGHTS],
    /// A light with a radius casts `strata × strata` rays a pixel.
    pub strata: u32,
    /// Shifts every ray in the unit square of the disc's parameters
    /// (wrapped; each in `[0, 1)`): frames that accumulate shift it each
    /// frame ([`ShadowSettings::for_frame`]).
    pub offset: [f32; 2],
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            radii: [0.0; MAX_LIGHTS],
            strata: 4,
            offset: [0.0, 0.0],
        }
    }
}

impl ShadowSettings {
    /// Whether a light has a radius (its shadow is soft).
    pub fn is_soft(&self) -> bool {
        self.radii.iter().any(|&r| r > 0.0)
    }

    /// These settings with the offset of frame `frame` of an accumulation
    /// (the Halton sequence in bases 2 and 3).
    pub fn for_frame(self, frame: u32) -> Self {
        ShadowSettings {
            offset: [
                crate::temporal::halton(frame + 1, 2),
                crate::temporal::halton(frame + 1, 3),
            ],
            ..self
        }
    }

    /// The settings' problem, if any.
    fn problem(&self) -> Option<String> {
        let radii_ok = self
            .radii
            .iter()
            .all(|r| r.is_finite() && (0.0..=1.0e6).contains(r));
        let offset_ok = self
            .offset
            .iter()
            .all(|o| o.is_finite() && (0.0..1.0).contains(o));
        let strata_ok = (1..=MAX_SHADOW_STRATA).contains(&self.strata);
        (!(radii_ok && offset_ok && strata_ok)).then(|| {
            format!(
                "{self:?}: give radii from 0 to 1e6 (radians up to 1.5 for a directional \
                 light), 1 to {MAX_SHADOW_STRATA} strata and an offset in [0, 1)²"
            )
        })
    }
}

/// What of each light reaches each pixel: lights 0–3 in `low`'s r, g, b,
/// a, lights 4–7 in `high`'s ([`VISIBILITY_FORMAT`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Visibility {
    /// Lights 0 to 3.
    pub low: ImageHandle,
    /// Lights 4 to 7.
    pub high: ImageHandle,
}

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
    /// The lights' radii and the rays of the soft ones.
    pub settings: ShadowSettings,
    /// Averages the frames since the last reset (soft shadows converge):
    /// the accumulation pass and this frame's number since then (0
    /// restarts it: give 0 when the camera or the scene moved).
    pub accumulate: Option<(&'a Accumulation, u32)>,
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

    /// Declares the pass: what of each of `scene`'s lights reaches each
    /// surface of `position` and `normal` (a G-buffer's world positions,
    /// w = 1 on a surface, and normals) through `tlas`, traced as
    /// `tlas_handle`. Settings out of range (a negative, NaN or huge
    /// radius, no strata or more than [`MAX_SHADOW_STRATA`], an offset
    /// outside `[0, 1)`) are an error naming them.
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        (position, normal): (ImageHandle, ImageHandle),
        (tlas, tlas_handle): (&'a AccelerationStructure, BufferHandle),
        scene: &'a Buffer,
        settings: ShadowSettings,
    ) -> Result<Visibility> {
        if let Some(why) = settings.problem() {
            return Err(Error::InvalidInput {
                what: "shadow settings".into(),
                why,
            });
        }
        let (w, h) = g.image_extent(position);
        let low = g.image("visibility", ImageInfo::new_2d(VISIBILITY_FORMAT, w, h));
        let high = g.image("visibility 4-7", ImageInfo::new_2d(VISIBILITY_FORMAT, w, h));
        // The shader's Settings: size, strata, a pad, offset, a pad, the
        // radii of lights 0-3 and 4-7: 64 bytes of push constants.
        let mut push = Vec::with_capacity(64);
        for word in [w, h, settings.strata, 0] {
            push.extend_from_slice(&word.to_le_bytes());
        }
        for f in [settings.offset[0], settings.offset[1], 0.0, 0.0] {
            push.extend_from_slice(&f.to_le_bytes());
        }
        for r in settings.radii {
            push.extend_from_slice(&r.to_le_bytes());
        }
        g.add_compute_pass("ray-traced shadows").dispatch(
            Dispatch::new(&self.pipeline)
                .trace("tlas", tlas, tlas_handle)
                .texture("gPosition", position)
                .texture("gNormal", normal)
                .external_buffer("scene", scene)
                .storage_image("visibility", low)
                .storage_image("visibility2", high)
                .push_constants(&push)
                .groups_for(w, h),
        );
        Ok(Visibility { low, high })
    }

    /// The visibility `shadowed` asks for of the G-buffer surfaces
    /// `gbuffer` under `scene`'s lights: this frame's
    /// ([`RayTracedShadows::declare`]), or the running average of the
    /// frames since the last reset (its histories' current images,
    /// [`crate::temporal::HISTORY_FORMAT`]).
    pub fn declare_for<'a>(
        g: &mut RenderGraph<'a>,
        gbuffer: (ImageHandle, ImageHandle),
        shadowed: Shadowed<'a>,
        scene: &'a Buffer,
    ) -> Result<Visibility> {
        let pass = shadowed.pass;
        let Some((accumulation, frame)) = shadowed.accumulate else {
            return pass.declare(g, gbuffer, shadowed.tlas, scene, shadowed.settings);
        };
        let settings = shadowed.settings.for_frame(frame);
        let this_frame = pass.declare(g, gbuffer, shadowed.tlas, scene, settings)?;
        Ok(Visibility {
            low: accumulation
                .declare(g, "visibility history", this_frame.low, frame)
                .current,
            high: accumulation
                .declare(g, "visibility 4-7 history", this_frame.high, frame)
                .current,
        })
    }
}

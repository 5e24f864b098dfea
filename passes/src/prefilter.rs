//! The environment as the metallic–roughness pass's specular light and as a
//! background: the environment resampled into a sky cubemap, and that
//! filtered into the prefiltered environment `S(r, ρ)` of docs/lighting.md — one mip
//! level a roughness step, GGX importance sampled, each sample read from
//! the sky's mip level that matches its solid angle (filtered importance
//! sampling) — by compute passes on the graph, one dispatch a level
//! ([`Prefilter::declare`]); and the same levels filtered with
//! KHR_materials_sheen's Charlie distribution, the light a sheen reflects
//! ([`Prefilter::declare_sheen`]), as the Khronos glTF Sample Renderer
//! filters it.

use lanterna::graph::{Dispatch, GraphRunner, ImageHandle, Output, RenderGraph};
use lanterna::{
    vk, ComputePipeline, Context, Image, ImageDesc, ResourceState, Result, Sampler, SamplerDesc,
    ShaderModule,
};

use crate::ibl::Environment;

/// The prefiltered environment's levels: level k has roughness k / 5.
pub const LEVELS: u32 = 6;
/// Its level-0 face size.
pub const FACE: u32 = 256;
/// The sky cubemap's face size (the background and the filter's source),
/// with a full mip chain for filtered importance sampling.
pub const SKY_FACE: u32 = 512;
/// The sky cubemap's mip levels (512 down to 1).
pub const SKY_LEVELS: u32 = 10;
/// GGX samples per texel of the levels above 0 ([`samples_at`]).
pub const SAMPLES: u32 = 128;

/// Charlie samples per texel of the sheen environment's levels. The
/// Khronos renderer takes 64; over a sky with a small bright sun those
/// come out blotched (a few samples of the wide lobe fall on the sun), and
/// 512 are smooth.
pub const SHEEN_SAMPLES: u32 = 512;
/// The sheen environment's level-0 face size: half the prefiltered
/// environment's. Its lobes are wide (each sample reads a coarse level of
/// the sky) and its level 0 is black, so the finer texels would hold
/// nothing more; its levels match the prefiltered environment's
/// roughness for roughness.
pub const SHEEN_FACE: u32 = FACE / 2;

/// The GGX samples per texel of `level`: [`SAMPLES`], and for the two
/// roughest levels (roughness 0.8 and 1, whose lobes reach across a
/// horizon) four and eight times as many: with 128 they came out blotched
/// over a hard horizon (5 % off the integral; 2.3 % now, issue 34). Those
/// levels have 1/256 and 1/1024 of the first level's texels, so the cost is
/// a few percent. The finer levels keep 128: more samples there read
/// sharper mips (filtered importance sampling), and a small bright sun
/// speckles.
pub fn samples_at(level: u32) -> u32 {
    match LEVELS.saturating_sub(level) {
        1 => SAMPLES * 8,
        2 => SAMPLES * 4,
        _ => SAMPLES,
    }
}

/// The roughness level `level` holds.
pub fn level_roughness(level: u32) -> f32 {
    level as f32 / (LEVELS - 1) as f32
}

/// The sky cubemap and the prefiltered environment of one environment,
/// both `R32G32B32A32_SFLOAT` cubes in `SHADER_READ_ONLY_OPTIMAL`.
#[derive(Debug)]
pub struct EnvironmentMaps {
    /// The environment resampled into a [`SKY_FACE`] cube.
    pub sky: Image,
    /// `S(r, ρ)`: [`LEVELS`] levels from [`FACE`].
    pub prefiltered: Image,
    /// The sky filtered with the Charlie distribution: the image-based
    /// light of a sheen of roughness `k / (LEVELS − 1)` at level `k`, as
    /// [`prefiltered`](Self::prefiltered) is of GGX: [`LEVELS`] levels from
    /// [`SHEEN_FACE`]. `None` when made without it
    /// ([`Prefilter::maps_with`]).
    pub sheen: Option<Image>,
}

/// The resampling and prefiltering pipelines.
#[derive(Debug)]
pub struct Prefilter {
    to_cube: ComputePipeline,
    filter: ComputePipeline,
    linear: Sampler,
}

impl Prefilter {
    /// Builds the two compute pipelines.
    pub fn new(ctx: &Context) -> Result<Self> {
        let m = |name: &str, words: &[u32]| ShaderModule::new(ctx, name, words);
        Ok(Prefilter {
            to_cube: ComputePipeline::new(
                ctx,
                "environment to sky cube",
                &m(
                    "equirect_to_cube.comp",
                    lanterna_shaders::EQUIRECT_TO_CUBE_COMP,
                )?,
            )?,
            filter: ComputePipeline::new(
                ctx,
                "prefilter",
                &m("prefilter.comp", lanterna_shaders::PREFILTER_COMP)?,
            )?,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?,
        })
    }

    /// Declares the resampling of `environment` (a sampled equirectangular
    /// image) into `sky` (a storage and sampled cube) and the filtering of
    /// `sky` into every level of `prefiltered` (a storage cube of
    /// [`LEVELS`] levels): one compute pass for the sky, one a level, the
    /// barriers the graph's. Returns `prefiltered`.
    pub fn declare<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        environment: ImageHandle,
        sky: ImageHandle,
        prefiltered: ImageHandle,
    ) -> ImageHandle {
        let (env_width, _) = graph.image_extent(environment);
        let (sky_face, _) = graph.image_extent(sky);
        let sky_levels = graph_levels(graph, sky);
        for level in 0..sky_levels {
            // The environment's level whose texels match this cube level's
            // (an equirectangular image is 4 faces wide).
            let size = (sky_face >> level).max(1);
            let lod = (env_width as f32 / (4.0 * size as f32)).log2().max(0.0);
            crate::ibl::declare_to_cube_level(
                graph,
                &format!("sky cube level {level}"),
                (&self.to_cube, &self.linear),
                environment,
                (sky, level),
                lod,
            );
        }
        self.declare_levels(graph, sky, prefiltered, Distribution::Ggx);
        prefiltered
    }

    /// Declares the filtering of `sky` (the cube [`Prefilter::declare`]
    /// resampled) into every level of `sheen` (a storage cube of
    /// [`LEVELS`] levels) with the Charlie distribution, one compute pass
    /// a level. Returns `sheen`.
    pub fn declare_sheen<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        sky: ImageHandle,
        sheen: ImageHandle,
    ) -> ImageHandle {
        self.declare_levels(graph, sky, sheen, Distribution::Charlie);
        sheen
    }

    /// One compute pass a level of `target`, filtering `sky` with
    /// `distribution`.
    fn declare_levels<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        sky: ImageHandle,
        target: ImageHandle,
        distribution: Distribution,
    ) {
        let (face, _) = graph.image_extent(target);
        let (sky_face, _) = graph.image_extent(sky);
        let sky_levels = graph_levels(graph, sky);
        let (what, code) = match distribution {
            Distribution::Ggx => ("prefilter", 0u32),
            Distribution::Charlie => ("sheen filter", 1),
        };
        for level in 0..LEVELS {
            let size = (face >> level).max(1);
            let samples = match distribution {
                Distribution::Ggx => samples_at(level),
                Distribution::Charlie => SHEEN_SAMPLES,
            };
            let mut push = Vec::new();
            push.extend(size.to_le_bytes());
            push.extend(samples.to_le_bytes());
            push.extend(level_roughness(level).to_le_bytes());
            push.extend(sky_face.to_le_bytes());
            push.extend(sky_levels.to_le_bytes());
            push.extend(code.to_le_bytes());
            graph
                .add_compute_pass(&format!("{what} level {level}"))
                .dispatch(
                    Dispatch::new(&self.filter)
                        .texture("environment", sky)
                        .sampler("linear", &self.linear)
                        .storage_image_level("prefiltered", target, level)
                        .push_constants(&push)
                        .groups_for_3d(size, size, 6),
                );
        }
    }

    /// Uploads `env` and runs [`Prefilter::declare`] and
    /// [`Prefilter::declare_sheen`] as a graph (waited for): the sky cube,
    /// the prefiltered environment and the sheen environment.
    pub fn maps(&self, ctx: &Context, env: &Environment) -> Result<EnvironmentMaps> {
        self.maps_with(ctx, env, true)
    }

    /// [`Prefilter::maps`], with the sheen environment only if `sheen` (a
    /// scene whose materials have no sheen skips its filtering).
    pub fn maps_with(
        &self,
        ctx: &Context,
        env: &Environment,
        sheen: bool,
    ) -> Result<EnvironmentMaps> {
        // Mipmapped, so that the sky cube's small levels read filtered
        // texels (a device that cannot blit 32-bit floats linearly gets
        // level 0 alone).
        let bytes = env.rgba32f_bytes();
        let fmt = vk::Format::R32G32B32A32_SFLOAT;
        let image = ctx
            .upload_texture("environment", fmt, (env.width, env.height), &bytes, true)
            .or_else(|_| ctx.upload_texels("environment", fmt, env.width, env.height, &bytes))?;
        let usage = vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let fmt = vk::Format::R32G32B32A32_SFLOAT;
        let mut sky_desc = ImageDesc::new_cube("sky", fmt, SKY_FACE, usage);
        sky_desc.mip_levels = SKY_LEVELS;
        let sky = Image::new(ctx, &sky_desc)?;
        let mut desc = ImageDesc::new_cube("prefiltered environment", fmt, FACE, usage);
        desc.mip_levels = LEVELS;
        let prefiltered = Image::new(ctx, &desc)?;
        let mut desc = ImageDesc::new_cube("sheen environment", fmt, SHEEN_FACE, usage);
        desc.mip_levels = LEVELS;
        let sheen = sheen.then(|| Image::new(ctx, &desc)).transpose()?;
        {
            let mut runner = GraphRunner::new(ctx)?;
            let mut g = RenderGraph::new();
            let environment = g.import_image("environment", &image, ResourceState::SHADER_READ);
            let s = g.import_image("sky", &sky, ResourceState::UNDEFINED);
            let p = g.import_image("prefiltered", &prefiltered, ResourceState::UNDEFINED);
            self.declare(&mut g, environment, s, p);
            if let Some(sheen) = &sheen {
                let c = g.import_image("sheen", sheen, ResourceState::UNDEFINED);
                self.declare_sheen(&mut g, s, c);
                g.output(c, Output::Export(Some(ResourceState::SHADER_READ)));
            }
            g.output(s, Output::Export(Some(ResourceState::SHADER_READ)));
            g.output(p, Output::Export(Some(ResourceState::SHADER_READ)));
            runner.run(g)?;
            runner.wait_idle()?;
        }
        Ok(EnvironmentMaps {
            sky,
            prefiltered,
            sheen,
        })
    }
}

/// The microfacet distribution a filter samples its half vectors from.
#[derive(Debug, Clone, Copy)]
enum Distribution {
    /// The metallic–roughness BRDF's (GGX).
    Ggx,
    /// KHR_materials_sheen's (Charlie).
    Charlie,
}

/// The mip levels of a declared image.
fn graph_levels(graph: &RenderGraph, image: ImageHandle) -> u32 {
    graph.image_info(image).map_or(1, |i| i.mip_levels.max(1))
}

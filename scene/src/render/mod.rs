//! Rendering a checked scene on the render graph: one forward pass with the
//! Phong materials' draws, the glTF and `model = "pbr"` primitives on the
//! metallic–roughness pass ([`gltf_objects`]), and the environment's sky
//! behind them.

use std::path::Path;
use std::time::{Duration, Instant};

use std::cell::Cell;
use std::sync::Arc;

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{GraphRunner, ImageHandle, ImageInfo, Output, RenderGraph};
use lanterna::{vk, Buffer, Context, Image, Result, Sampler, SamplerDesc};
use lanterna_passes::ibl::{Environment, Ibl};
use lanterna_passes::lighting::{Ambient, ForwardLighting, SceneUniform, Shading};
use lanterna_passes::prefilter::{EnvironmentMaps, Prefilter, LEVELS};
use lanterna_passes::skybox::Skybox;
use lanterna_passes::tonemap::{self, ToneMapping, TonemapPass};

use crate::Scene;

mod forward;
mod gltf_objects;
mod prepare;
mod traced;

use gltf_objects::GltfObjects;
use prepare::Prepared;
pub use traced::RayTracedLighting;

/// What a render measured besides the image.
#[derive(Debug, Clone, Default)]
pub struct RenderStats {
    /// Wall time of each frame after the first, when several were asked for.
    pub frames: Vec<Duration>,
    /// Each pass's GPU time in the last frame, when profiled.
    pub pass_times: Vec<lanterna::graph::PassTime>,
    /// The last frame's plan's overlap bound from those times: what a
    /// second queue could save at best.
    pub overlap: Option<lanterna::graph::Overlap>,
}

pub use prepare::MAX_VARIANTS;

/// An environment filtered once on a context: its irradiance cubemap, its
/// prefiltered specular maps and its sky, for any number of scenes
/// ([`AmbientModel::Filtered`](crate::AmbientModel::Filtered)) — a viewer or a gallery that draws many
/// models under one sky filters it once, not once a model.
pub struct FilteredEnvironment {
    irradiance: Arc<Image>,
    maps: Arc<EnvironmentMaps>,
}

impl std::fmt::Debug for FilteredEnvironment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FilteredEnvironment")
            .finish_non_exhaustive()
    }
}

impl FilteredEnvironment {
    /// Filters `env` on `ctx` (waited for). Slow steps print progress on
    /// stderr.
    pub fn new(ctx: &Context, env: &Environment) -> Result<Arc<Self>> {
        eprintln!("lanterna: filtering the environment into an irradiance cubemap");
        let irradiance = Arc::new(Ibl::new(ctx)?.irradiance_cubemap(ctx, env, 16)?);
        eprintln!("lanterna: prefiltering the environment for specular light and the sky");
        let maps = Arc::new(Prefilter::new(ctx)?.maps(ctx, env)?);
        Ok(Arc::new(FilteredEnvironment { irradiance, maps }))
    }
}

/// Frames in flight of the scene renders (headless and windowed).
pub const FRAMES_IN_FLIGHT: usize = 2;

/// A scene's GPU resources, ready to be declared into frames: meshes,
/// materials, textures, the environment's filtered ambient, and one scene
/// uniform buffer per frame in flight (so a moving camera never writes the
/// bytes a running frame reads).
pub struct SceneRenderer {
    forward: ForwardLighting,
    gltf: Option<GltfObjects>,
    /// The eye of the last camera set (blended primitives sort by it).
    eye: Cell<Vec3>,
    /// The last camera's world to clip (the background's rays).
    view_proj: Cell<Mat4>,
    /// The environment's sky and prefiltered maps, when the scene has an
    /// environment and something uses them (PBR materials, the background).
    maps: Option<Arc<EnvironmentMaps>>,
    /// Draws the sky behind the scene.
    skybox: Option<Skybox>,
    uniforms: Vec<Buffer>,
    sampler: Sampler,
    prepared: Vec<Prepared>,
    irradiance: Option<Arc<Image>>,
    lights: Vec<lanterna_passes::lighting::Light>,
    ambient: Ambient,
    /// The tone-mapping pass, when the scene maps its radiance (none at
    /// exposure 1 draws straight into the output).
    tonemap: Option<(TonemapPass, ToneMapping)>,
    /// Samples a pixel: the scene's MSAA, as far as the device supports it.
    msaa: u32,
    /// The ray-traced passes and the scene's top level, when the scene
    /// traces its light and the device can.
    traced: Option<traced::Traced>,
    /// The camera of the last frame declared and how many frames in a row
    /// had it: traced light averages those frames (restarting when the
    /// camera moves, or every frame of an animated scene).
    still: Cell<(Mat4, u32)>,
}

impl SceneRenderer {
    /// Uploads `scene` for a runner with `slots` frames in flight, drawn
    /// with the variants specialized for it (up to [`MAX_VARIANTS`]). Slow
    /// steps (environment filtering) print progress on stderr.
    pub fn new(ctx: &Context, scene: &Scene, slots: usize) -> Result<Self> {
        Self::with_shading(ctx, scene, slots, Shading::Specialized)
    }

    /// [`SceneRenderer::new`] with the generic or the specialized shaders.
    pub fn with_shading(
        ctx: &Context,
        scene: &Scene,
        slots: usize,
        shading: Shading,
    ) -> Result<Self> {
        let forward = ForwardLighting::new(ctx)?;
        let (ambient, irradiance) = prepare::ambient_of(ctx, &scene.ambient)?;
        let sampler = Sampler::new(ctx, SamplerDesc::LINEAR_REPEAT)?;
        let msaa = supported_msaa(ctx, scene.msaa);
        let (mut prepared, gltf) = prepare::objects(ctx, &forward, scene, (slots, msaa))?;
        if shading == Shading::Specialized {
            prepare::specialize(ctx, &forward, (&scene.lights, &ambient), &mut prepared)?;
        }
        let sheen = gltf.as_ref().is_some_and(GltfObjects::has_sheen);
        let (maps, skybox) = prepare::environment_maps(ctx, scene, (gltf.is_some(), sheen))?;
        let casters = traced::phong_casters(ctx, scene)?;
        let traced = traced::Traced::new(ctx, &scene.ray_tracing, (gltf.as_ref(), &casters))?;
        let levels = if maps.is_some() { LEVELS } else { 0 };
        let uniform = SceneUniform::new(scene.view_proj, scene.eye, &scene.lights, &ambient)?
            .with_prefiltered(levels);
        let uniforms = (0..slots.max(1))
            .map(|_| forward.scene_buffer(ctx, &uniform))
            .collect::<Result<Vec<_>>>()?;
        Ok(SceneRenderer {
            forward,
            gltf,
            view_proj: Cell::new(scene.view_proj),
            maps,
            skybox,
            eye: Cell::new(scene.eye),
            uniforms,
            sampler,
            prepared,
            irradiance,
            lights: scene.lights.clone(),
            ambient,
            msaa,
            traced,
            still: Cell::new((scene.view_proj, 0)),
            tonemap: if scene.tone_mapping.is_identity() {
                None
            } else {
                Some((TonemapPass::new(ctx)?, scene.tone_mapping))
            },
        })
    }

    /// Writes a new camera into the uniform buffer of frame slot `slot`,
    /// whose last frame must have finished (see `GraphRunner::acquire`).
    pub fn set_camera(&self, slot: usize, view_proj: Mat4, eye: Vec3) -> Result<()> {
        let levels = if self.maps.is_some() { LEVELS } else { 0 };
        let uniform = SceneUniform::new(view_proj, eye, &self.lights, &self.ambient)?
            .with_prefiltered(levels);
        self.eye.set(eye);
        self.view_proj.set(view_proj);
        let buffer = &self.uniforms[slot % self.uniforms.len()];
        buffer.update(0, bytemuck::bytes_of(&uniform))
    }

    /// Whether the scene holds animated glTF models ([`SceneRenderer::set_time`]
    /// moves them).
    pub fn is_animated(&self) -> bool {
        self.gltf.as_ref().is_some_and(|g| g.is_animated())
    }

    /// Poses the animated glTF models at `time` seconds in frame slot
    /// `slot`, whose last frame must have finished (see
    /// `GraphRunner::acquire`): a window plays the animations so.
    pub fn set_time(&self, slot: usize, time: f32) -> Result<()> {
        match &self.gltf {
            Some(g) => g.set_time(slot, time),
            None => Ok(()),
        }
    }

    /// Declares the frame of slot `slot` into `g`: a forward pass that
    /// clears `color` (any 8-bit colour image, a swapchain image included)
    /// and a depth buffer of the same size, and draws the scene-file meshes,
    /// the opaque and masked glTF primitives, then the blended ones back to
    /// front (farthest centre first). With a tone map the forward pass
    /// draws into a linear HDR image and a tone-mapping pass writes `color`.
    ///
    /// Returns the depth buffer (`D32_SFLOAT`, with the scene's sample
    /// count): a later pass of the application may load it to depth-test
    /// its own draws against the scene. To draw into a pass of your own
    /// instead, use [`SceneRenderer::declare_into`].
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        slot: usize,
        color: ImageHandle,
    ) -> ImageHandle {
        let (w, h) = g.image_extent(color);
        match &self.tonemap {
            None => self.declare_forward(g, slot, color),
            Some((pass, mapping)) => {
                // The lighting's radiance, unclamped, then mapped into the
                // output.
                let hdr = g.image("hdr", ImageInfo::new_2d(tonemap::HDR_FORMAT, w, h));
                let depth = self.declare_forward(g, slot, hdr);
                pass.declare(g, hdr, color, *mapping);
                depth
            }
        }
    }
}

/// The most samples a pixel up to `wanted` (1, 2, 4, 8) that the device
/// renders colour (8-bit and half-float) and depth with.
fn supported_msaa(ctx: &Context, wanted: u32) -> u32 {
    let limits = &ctx.device_info().limits;
    let both = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    [8u32, 4, 2]
        .into_iter()
        .find(|&n| n <= wanted && both.contains(lanterna::vk::SampleCountFlags::from_raw(n)))
        .unwrap_or(1)
}

/// Renders `scene` headless and reads it back.
pub fn render(ctx: &Context, scene: &Scene) -> Result<image::RgbaImage> {
    Ok(render_frames(ctx, scene, 1, None)?.0)
}

/// Renders `scene` headless with the generic or the specialized shaders.
pub fn render_shaded(ctx: &Context, scene: &Scene, shading: Shading) -> Result<image::RgbaImage> {
    Ok(render_frames_with(ctx, scene, 1, None, shading, false)?.0)
}

/// Renders `scene` `frames` times (the graph rebuilt each frame), timing
/// every frame after the first, writes the frame's graph to `dot` when
/// given, and reads the last frame back. Slow steps print progress on
/// stderr.
pub fn render_frames(
    ctx: &Context,
    scene: &Scene,
    frames: usize,
    dot: Option<&Path>,
) -> Result<(image::RgbaImage, RenderStats)> {
    render_frames_with(ctx, scene, frames, dot, Shading::Specialized, false)
}

/// [`render_frames`] with the generic or the specialized shaders; with
/// `profile`, each pass's GPU time of the last frame goes in the stats.
pub fn render_frames_with(
    ctx: &Context,
    scene: &Scene,
    frames: usize,
    dot: Option<&Path>,
    shading: Shading,
    profile: bool,
) -> Result<(image::RgbaImage, RenderStats)> {
    let progress = |what: &str| eprintln!("lanterna: {what}");
    // The renderer outlives the runner, whose frames borrow it.
    let renderer = SceneRenderer::with_shading(ctx, scene, FRAMES_IN_FLIGHT, shading)?;
    let mut runner = GraphRunner::with_frames(ctx, FRAMES_IN_FLIGHT)?;
    if profile && !runner.set_profiling(true) {
        progress("this device has no timestamps: no per-pass GPU times");
    }
    let (w, h) = scene.size;
    let frame = |readback: bool, slot: usize| {
        let mut g = RenderGraph::new();
        let format = if scene.srgb {
            vk::Format::R8G8B8A8_SRGB
        } else {
            vk::Format::R8G8B8A8_UNORM
        };
        let color = g.image("color", ImageInfo::new_2d(format, w, h));
        renderer.declare(&mut g, slot, color);
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        (g, color)
    };
    let mut stats = RenderStats::default();
    for k in 1..frames.max(1) {
        let t = Instant::now();
        let (g, _) = frame(false, runner.next_slot());
        runner.run(g)?;
        runner.wait_idle()?;
        if k > 1 {
            stats.frames.push(t.elapsed());
        }
        if k % 10 == 0 {
            progress(&format!("frame {k} of {frames}"));
        }
    }
    let (mut g, color) = frame(true, runner.next_slot());
    if let Some(path) = dot {
        let plan = runner.plan(&mut g)?;
        std::fs::write(path, g.to_dot(&plan)).map_err(|e| lanterna::Error::InvalidInput {
            what: path.display().to_string(),
            why: e.to_string(),
        })?;
    }
    let plan = runner.plan(&mut g)?;
    let t = Instant::now();
    let image = runner.run(g)?.rgba8(color)?;
    if frames > 1 {
        stats.frames.push(t.elapsed());
    }
    stats.pass_times = runner.pass_times().map(<[_]>::to_vec).unwrap_or_default();
    if stats.pass_times.len() == plan.order.len() {
        // Times are per position of the plan's order.
        let mut ms = vec![0.0; plan.order.iter().max().map_or(0, |m| m + 1)];
        for (t, &p) in stats.pass_times.iter().zip(&plan.order) {
            ms[p] = t.gpu.as_secs_f64() * 1e3;
        }
        stats.overlap = Some(plan.overlap(&|p| ms[p]));
    }
    Ok((image, stats))
}

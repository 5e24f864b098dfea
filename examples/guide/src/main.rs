//! The code of `docs/guide.md`, step by step: every ```rust block of the
//! guide is a piece of this file (the guide's test checks it), and
//! `ci/test` runs it. `guide [OUT_DIR]` writes one PNG a step.

// --- step 1: a context and a graph
use std::sync::Arc;

use lanterna::glam::{Quat, Vec3};
use lanterna::graph::{DepthLoad, Dispatch, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, ComputePipeline, Context, Result, ShaderModule, Stage};
use lanterna_passes::lighting::{Ambient, Instance, Light, PbrLighting, SceneUniform};
use lanterna_scene::{gltf_model, GpuModel, ModelFrame};

const SIZE: u32 = 128;

fn colour_target() -> ImageInfo {
    ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE)
}

/// Step 1: one pass that clears an image, read back.
fn clear(ctx: &Context) -> Result<lanterna::image::RgbaImage> {
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let target = g.image("target", colour_target());
    g.add_pass("clear")
        .write_color(target, LoadOp::Clear([0.1, 0.2, 0.4, 1.0]));
    g.output(target, Output::Readback);
    let frame = runner.run(g)?;
    frame.rgba8(target)
}
// --- end

// --- step 2: a glTF model in a pass of your own
/// What the application keeps: the one runner, and beside it (not inside
/// it) what its graphs borrow. A graph borrows `world` while `run` borrows
/// `runner` mutably: two fields, so both borrows live at once (a method of
/// the whole `App` that declared the graph would borrow all of it).
struct App {
    runner: GraphRunner,
    world: World,
}

/// The resources a frame's graph borrows.
struct World {
    model: GpuModel,
    scene: lanterna::Buffer,
    eye: Vec3,
}

impl App {
    fn new(ctx: &Context) -> Result<Self> {
        // Any glTF file; a GltfError converts into lanterna::Error.
        let path = std::env::temp_dir().join("lanterna-guide-demo.gltf");
        gltf_model::write_demo_model(&path).map_err(|e| lanterna::Error::InvalidInput {
            what: path.display().to_string(),
            why: e.to_string(),
        })?;
        let loaded = gltf_model::load(&path)?;
        let pbr = Arc::new(PbrLighting::new(ctx)?);
        let place = Instance::new(Vec3::ZERO, Quat::IDENTITY, 1.0);
        let model = GpuModel::new(ctx, &pbr, &loaded, &[place])?;
        let eye = Vec3::new(0.0, 1.0, 6.0);
        use lanterna::glam::camera::rh::{proj::vulkan, view};
        let view_proj =
            vulkan::perspective(0.8, 1.0, 0.1, 50.0) * view::look_at_mat4(eye, Vec3::ZERO, Vec3::Y);
        let sun = Light::Directional {
            toward: Vec3::new(0.4, 0.8, 0.5).normalize(),
            color: Vec3::splat(3.0),
        };
        let sky = Ambient::Constant(Vec3::splat(0.2));
        let scene = pbr.scene_buffer(ctx, &SceneUniform::new(view_proj, eye, &[sun], &sky)?)?;
        Ok(App {
            runner: GraphRunner::new(ctx)?,
            world: World { model, scene, eye },
        })
    }

    fn render_model(&mut self) -> Result<lanterna::image::RgbaImage> {
        let mut g = RenderGraph::new();
        let lit = self.world.lit(&mut g);
        g.output(lit, Output::Readback);
        let frame = self.runner.run(g)?;
        frame.rgba8(lit)
    }
}

impl World {
    /// Declares the model's draws into the application's own pass, with
    /// its own depth buffer: returns the lit image's handle.
    fn lit<'a>(&'a self, g: &mut RenderGraph<'a>) -> lanterna::graph::ImageHandle {
        let lit = g.image("lit", colour_target());
        let depth = g.image(
            "depth",
            ImageInfo::new_2d(vk::Format::D32_SFLOAT, SIZE, SIZE),
        );
        let pass = g
            .add_pass("model")
            .write_color(lit, LoadOp::Clear([0.02, 0.02, 0.03, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0));
        self.model
            .declare(pass, &ModelFrame::new(&self.scene, self.eye));
        lit
    }
}
// --- end

// --- step 3: a compute pass
const VIGNETTE: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform readonly image2D lit;
layout(rgba8, binding = 1) uniform writeonly image2D framed;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    vec2 uv = (vec2(p) + 0.5) / vec2(imageSize(lit)) - 0.5;
    float keep = clamp(1.2 - 2.0 * length(uv), 0.0, 1.0);
    imageStore(framed, p, vec4(imageLoad(lit, p).rgb * keep, 1.0));
}";

impl App {
    /// The lit image darkened toward its corners by a compute shader.
    fn render_framed(&mut self, vignette: &ComputePipeline) -> Result<lanterna::image::RgbaImage> {
        let mut g = RenderGraph::new();
        let lit = self.world.lit(&mut g);
        let framed = g.image("framed", colour_target());
        g.add_compute_pass("vignette").dispatch(
            Dispatch::new(vignette)
                .storage_image_read("lit", lit)
                .storage_image("framed", framed)
                .groups_for(SIZE, SIZE),
        );
        g.output(framed, Output::Readback);
        let frame = self.runner.run(g)?;
        frame.rgba8(framed)
    }
}
// --- end

// --- step 4: a history image, on the async queue
const BLEND: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform readonly image2D lit;
layout(rgba16f, binding = 1) uniform readonly image2D previous;
layout(rgba16f, binding = 2) uniform writeonly image2D current;
layout(rgba16f, binding = 3) uniform writeonly image2D shown;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    vec4 mixed = mix(imageLoad(previous, p), imageLoad(lit, p), 0.25);
    imageStore(current, p, mixed);
    imageStore(shown, p, mixed);
}";

impl World {
    /// This frame's graph: the lit image blended into the history image
    /// `average` (a quarter of it a frame) on the async compute queue, and
    /// the blend's copy of it (a history image stays with the runner: the
    /// frame reads back the copy), whose handle it returns.
    fn average<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        blend: &'a ComputePipeline,
    ) -> lanterna::graph::ImageHandle {
        let lit = self.lit(g);
        let info = ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, SIZE, SIZE);
        let average = g.history_image(
            "average",
            info,
            lanterna::graph::HistoryInit::Clear([0.0; 4]),
        );
        let shown = g.image("shown", info);
        g.add_compute_pass("blend").on_async_queue().dispatch(
            Dispatch::new(blend)
                .storage_image_read("lit", lit)
                .storage_image_read("previous", average.previous)
                .storage_image("current", average.current)
                .storage_image("shown", shown)
                .groups_for(SIZE, SIZE),
        );
        g.output(shown, Output::Readback);
        shown
    }
}

impl App {
    /// `frames` frames of [`World::average`]: the centre texel after the
    /// last.
    fn render_average(&mut self, blend: &ComputePipeline, frames: u32) -> Result<[f32; 4]> {
        self.runner.set_async_queue(true);
        let mut centre = [0.0; 4];
        for _ in 0..frames {
            let mut g = RenderGraph::new();
            let shown = self.world.average(&mut g, blend);
            let frame = self.runner.run(g)?;
            // Half floats, four a texel: the centre texel's.
            let bytes = frame.image_bytes(shown).unwrap_or_default();
            let at = (((SIZE / 2) * SIZE + SIZE / 2) * 8) as usize;
            for (c, v) in centre.iter_mut().enumerate() {
                let h = bytes.get(at + 2 * c..at + 2 * c + 2).unwrap_or(&[0, 0]);
                *v = lanterna::half::f16::from_le_bytes([h[0], h[1]]).to_f32();
            }
        }
        self.runner.set_async_queue(false);
        Ok(centre)
    }
}

/// The same frame's plan compiled for a device with a compute family of
/// its own (family 1): the history image changes hands, released by the
/// main queue and acquired by the async one.
fn ownership_transfers(app: &App, blend: &ComputePipeline) -> Result<usize> {
    use lanterna::graph::{compile_with, memory, CompileOptions, Queues};
    let mut g = RenderGraph::new();
    app.world.average(&mut g, blend);
    let desc = g.desc().clone();
    let options = CompileOptions {
        queues: Queues {
            main_family: 0,
            async_family: Some(1),
        },
        ..Default::default()
    };
    let plan = compile_with(&desc, &|r| memory::estimate(&desc.resources[r]), options)?;
    plan.verify(&desc)?;
    Ok(plan.releases.iter().map(Vec::len).sum())
}
// --- end

fn main() -> std::process::ExitCode {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/guide".into()),
    );
    match run(&out) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("guide: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(out: &std::path::Path) -> std::result::Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(out).map_err(|e| lanterna::Error::InvalidInput {
        what: out.display().to_string(),
        why: e.to_string(),
    })?;
    let save = |name: &str, image: &lanterna::image::RgbaImage| {
        let path = out.join(name);
        image
            .save(&path)
            .map_err(|e| lanterna::Error::InvalidInput {
                what: path.display().to_string(),
                why: e.to_string(),
            })
    };
    let ctx = Context::new()?;
    let log = ctx.validation_log();
    let cleared = clear(&ctx)?;
    assert_eq!(
        cleared.get_pixel(0, 0).0,
        [26, 51, 102, 255],
        "step 1's clear colour"
    );
    save("1-clear.png", &cleared)?;
    let mut app = App::new(&ctx)?;
    let model = app.render_model()?;
    let lit = model
        .pixels()
        .filter(|p| p.0[0] > 40 || p.0[2] > 40)
        .count();
    assert!(lit > 500, "step 2 draws the model: {lit} lit pixels");
    save("2-model.png", &model)?;
    let shader = ShaderModule::from_glsl(&ctx, VIGNETTE, Stage::Compute, "vignette.comp")?;
    let vignette = ComputePipeline::new(&ctx, "vignette", &shader)?;
    let framed = app.render_framed(&vignette)?;
    assert_eq!(
        framed.get_pixel(0, 0).0[..3],
        [0, 0, 0],
        "step 3 darkens the corners"
    );
    save("3-framed.png", &framed)?;
    let shader = ShaderModule::from_glsl(&ctx, BLEND, Stage::Compute, "blend.comp")?;
    let blend = ComputePipeline::new(&ctx, "blend", &shader)?;
    let centre = app.render_average(&blend, 8)?;
    // After 8 frames a quarter each, the average holds 1 − 0.75⁸ of the image.
    let expected =
        f32::from(model.get_pixel(SIZE / 2, SIZE / 2).0[0]) / 255.0 * (1.0 - 0.75f32.powi(8));
    assert!(
        (centre[0] - expected).abs() < 0.01,
        "step 4's average {centre:?}, expected red {expected}"
    );
    let transfers = ownership_transfers(&app, &blend)?;
    assert!(
        transfers > 0,
        "a family of its own takes ownership transfers"
    );
    drop(app);
    drop(ctx);
    log.check_clean()?;
    println!("guide: 4 steps, {transfers} ownership transfers on a two-family plan, 0 validation messages; wrote {}", out.display());
    Ok(())
}

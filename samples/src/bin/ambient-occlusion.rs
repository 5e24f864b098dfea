//! Lesson: ambient occlusion. The seed's ambient lesson says the ambient
//! term is the light that arrives from everywhere; but a point in a crease
//! or under a ball does not see everywhere. Here five balls rest on a
//! floor, lit by a constant ambient light and a weak directional one,
//! drawn by the deferred lighting pass twice: on the left as the lesson
//! has it, on the right with ray-traced ambient occlusion (rays from each
//! pixel through an acceleration structure of the same triangles; the
//! ambient term keeps what escapes), four rays a pixel a frame averaged
//! over 32 frames.
//!
//! Headless it prints how much darker the floor under the balls is with
//! occlusion. `cargo run -p lanterna-samples --bin ambient-occlusion --
//! --out out/ambient-occlusion.png` (or `-- --window`: the orbit camera;
//! the average restarts whenever the camera moves).

use std::sync::Mutex;

use clap::Parser;
use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{GraphRunner, ImageHandle, Output, RenderGraph};
use lanterna::{Buffer, Context};
use lanterna_app::window::{blit_to_window, WindowScene};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::ambient_occlusion::{AmbientOcclusion, Occluded, OcclusionSettings};
use lanterna_passes::lighting::{
    Ambient, DeferredLighting, ForwardLighting, Instance, Light, Material, SceneUniform, Traced,
};
use lanterna_passes::shapes::{plane, uv_sphere};
use lanterna_passes::temporal::Accumulation;
use lanterna_passes::traced_meshes::TracedMeshes;

/// The sample's options.
#[derive(Parser)]
#[command(about = "The ambient lesson with ray-traced ambient occlusion, side by side")]
struct Args {
    #[command(flatten)]
    sample: SampleArgs,
    /// Frames averaged in the headless picture.
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=1024))]
    frames: u32,
}

/// The balls: where they rest and their radii.
const BALLS: [(f32, f32, f32); 5] = [
    (0.0, 0.0, 0.9),
    (-2.2, 0.6, 0.6),
    (2.0, -0.4, 0.7),
    (0.6, 2.0, 0.45),
    (-1.0, -2.0, 0.5),
];

/// The starting camera.
fn start_camera() -> lanterna_scene::Camera {
    lanterna_scene::Camera {
        eye: Vec3::new(0.0, 5.5, 7.5),
        target: Vec3::new(0.0, 0.3, 0.0),
        up: Vec3::Y,
        fov_degrees: 45.0,
        near: 0.1,
        far: 100.0,
    }
}

/// The lesson's lights: a constant ambient light and a weak sun.
fn lights() -> (Vec<Light>, Ambient) {
    (
        vec![Light::Directional {
            toward: Vec3::new(0.4, 1.0, 0.3).normalize(),
            color: Vec3::splat(0.35),
        }],
        Ambient::Constant(Vec3::splat(0.75)),
    )
}

/// The floor and the balls, drawn and traced, and what lights them.
struct Lesson {
    deferred: DeferredLighting,
    occlusion: AmbientOcclusion,
    accumulation: Accumulation,
    traced: TracedMeshes,
    floor: Buffer,
    ball: Buffer,
    /// One scene uniform a frame slot.
    scenes: Vec<Buffer>,
    /// The last camera and the frames averaged since it moved.
    still: Mutex<(Mat4, u32)>,
}

impl Lesson {
    fn new(ctx: &Context, aspect: f32) -> lanterna::Result<Self> {
        let forward = ForwardLighting::new(ctx)?;
        let (fv, fi) = plane(12.0, 0.0);
        let (bv, bi) = uv_sphere(1.0, 48, 32);
        let balls: Vec<Instance> = BALLS
            .iter()
            .map(|&(x, z, r)| Instance {
                offset: Vec3::new(x, r, z),
                scale: r,
                rotation: lanterna::glam::Quat::IDENTITY,
            })
            .collect();
        let traced = TracedMeshes::new(
            ctx,
            &[
                ("floor", &fv, &fi, &[Instance::at(Vec3::ZERO)]),
                ("balls", &bv, &bi, &balls),
            ],
        )?;
        let (lights, ambient) = lights();
        let view_proj = start_camera().view_proj(aspect);
        let uniform = SceneUniform::new(view_proj, start_camera().eye, &lights, &ambient)?;
        let scenes = (0..2)
            .map(|_| forward.scene_buffer(ctx, &uniform))
            .collect::<lanterna::Result<_>>()?;
        let mut deferred = DeferredLighting::new(ctx)?;
        deferred.set_cull(lanterna::vk::CullModeFlags::NONE);
        Ok(Lesson {
            floor: forward.material_buffer(ctx, &Material::diffuse(Vec3::new(0.8, 0.78, 0.72)))?,
            ball: forward.material_buffer(ctx, &Material::diffuse(Vec3::new(0.75, 0.35, 0.3)))?,
            deferred,
            occlusion: AmbientOcclusion::new(ctx)?,
            accumulation: Accumulation::new(ctx)?,
            traced,
            scenes,
            still: Mutex::new((view_proj, 0)),
        })
    }

    /// The frame of slot `slot` into `g`: with occlusion (frame `frame`
    /// of the average) or without. Returns the lit image.
    fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        slot: usize,
        size: (u32, u32),
        occluded: Option<u32>,
    ) -> lanterna::Result<ImageHandle> {
        let scene = &self.scenes[slot % self.scenes.len()];
        let meshes = self.traced.meshes();
        let objects = [(&meshes[0], &self.floor), (&meshes[1], &self.ball)];
        let Some(frame) = occluded else {
            return Ok(self.deferred.declare(g, size, scene, &objects, None));
        };
        let handle = g.import_acceleration_structure("scene", self.traced.tlas());
        let traced = Traced {
            occlusion: Some(Occluded {
                pass: &self.occlusion,
                tlas: (self.traced.tlas(), handle),
                settings: OcclusionSettings {
                    strata: 2,
                    radius: 2.0,
                    offset: [0.0, 0.0],
                },
                accumulate: Some((&self.accumulation, frame)),
            }),
            shadows: None,
        };
        Ok(self
            .deferred
            .declare_traced(g, size, (scene, None), &objects, traced)?
            .lit)
    }
}

impl WindowScene for Lesson {
    fn set_camera(
        &self,
        slot: usize,
        camera: &lanterna_scene::Camera,
        aspect: f32,
    ) -> lanterna::Result<()> {
        let view_proj = camera.view_proj(aspect);
        if let Ok(mut still) = self.still.lock() {
            // The average restarts when the camera moves.
            *still = if still.0 == view_proj {
                (view_proj, still.1 + 1)
            } else {
                (view_proj, 0)
            };
        }
        let (lights, ambient) = lights();
        let uniform = SceneUniform::new(view_proj, camera.eye, &lights, &ambient)?;
        self.scenes[slot % self.scenes.len()].update(0, bytemuck::bytes_of(&uniform))
    }

    fn camera(&self) -> Option<lanterna_scene::Camera> {
        Some(start_camera())
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle) {
        let size = g.image_extent(target);
        let frame = self.still.lock().map_or(0, |s| s.1);
        match self.declare(g, slot, size, Some(frame)) {
            Ok(lit) => blit_to_window(g, lit, target),
            Err(e) => eprintln!("ambient-occlusion: {e}"),
        }
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ambient-occlusion: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The mean of the red channel over the floor just around the big ball's
/// foot (a band of the picture below its centre).
fn foot_brightness(image: &image::RgbaImage) -> f32 {
    let (w, h) = image.dimensions();
    let (x0, x1, y0, y1) = (w * 2 / 5, w * 3 / 5, h * 13 / 20, h * 14 / 20);
    let mut sum = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            sum += f32::from(image.get_pixel(x, y).0[0]);
        }
    }
    sum / ((x1 - x0) * (y1 - y0)) as f32
}

fn run() -> Result<(), AppError> {
    let args = Args::parse();
    let ctx = start(&args.sample)?;
    let (w, h) = (args.sample.width, args.sample.height);
    let half = (w / 2).max(1);
    let mut lesson = Lesson::new(&ctx, half as f32 / h as f32)?;
    let mut runner = GraphRunner::new(&ctx)?;
    let plain = {
        let mut g = RenderGraph::new();
        let lit = lesson.declare(&mut g, 0, (half, h), None)?;
        g.output(lit, Output::Readback);
        runner.run(g)?.rgba8(lit)?
    };
    let mut occluded = None;
    for frame in 0..args.frames {
        let mut g = RenderGraph::new();
        let lit = lesson.declare(&mut g, 0, (half, h), Some(frame))?;
        let last = frame + 1 == args.frames;
        g.output(
            lit,
            if last {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        let out = runner.run(g)?;
        if last {
            occluded = Some(out.rgba8(lit)?);
        }
    }
    let occluded = occluded.expect("one frame at least");
    let mut image = image::RgbaImage::new(half * 2, h);
    image::imageops::replace(&mut image, &plain, 0, 0);
    image::imageops::replace(&mut image, &occluded, i64::from(half), 0);
    let (before, after) = (foot_brightness(&plain), foot_brightness(&occluded));
    println!(
        "ambient-occlusion: the floor at the big ball's foot is {:.0} % as bright with occlusion \
         ({after:.0} against {before:.0}, {} frames of 4 rays a pixel)",
        100.0 * after / before.max(1.0),
        args.frames
    );
    if after >= before {
        return Err(lanterna::Error::InvalidInput {
            what: "the occlusion pass".into(),
            why: format!("the floor under the ball is not darker ({after} against {before})"),
        }
        .into());
    }
    drop(runner);
    finish_sample(
        &ctx,
        &image,
        Some(&mut lesson),
        &args.sample,
        "ambient-occlusion",
    )
}

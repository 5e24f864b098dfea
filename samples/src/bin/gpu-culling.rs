//! Lesson: GPU-driven drawing. 100,000 cubes on a plane, each a row of a
//! retained draw set that stays on the device; each frame a compute pass
//! tests every cube's bounding sphere against the camera's view and
//! writes the survivors' draw commands and their count, and one
//! `vkCmdDrawIndexedIndirectCount` draws them. The CPU's work a frame is
//! the same for 100 cubes or 100,000: no draw is recorded one by one,
//! nothing is uploaded after the first frame. The cube is a slice of a
//! mesh pool; the graph orders the three passes (the set's first upload,
//! the culling, the draw) and places the indirect barrier.
//!
//! Headless it prints how many cubes survived against a CPU count of the
//! same test. `cargo run -p lanterna-samples --bin gpu-culling -- --out
//! out/gpu-culling.png` (or `-- --window` to fly the orbit camera over it).

use std::sync::Mutex;

use clap::Parser;
use lanterna::glam::{Mat4, Quat, Vec3, Vec4};
use lanterna::graph::{
    Access, DepthLoad, GraphRunner, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph, ShaderUse,
};
use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
use lanterna::{
    vk, Buffer, BufferDesc, Context, MemoryLocation, MeshPool, MeshSlice, ShaderModule, Topology,
    COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_app::window::{blit_to_window, WindowScene};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::culling::{frustum_planes, sphere_visible, CullObject, FrustumCulling};
use lanterna_passes::draw_set::DrawSet;
use lanterna_passes::many_draws::Object;
use lanterna_passes::shapes::{cube, LitVertex};

/// The sample's options.
#[derive(Parser)]
#[command(
    about = "100,000 cubes culled against the view on the GPU and drawn by one indirect call"
)]
struct Args {
    #[command(flatten)]
    sample: SampleArgs,
    /// Cubes on the plane (a square grid).
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    cubes: u32,
}

/// Where the camera starts: above the grid's near edge, looking across it.
const EYE: Vec3 = Vec3::new(0.0, 14.0, 60.0);
const TARGET: Vec3 = Vec3::new(0.0, 0.0, 20.0);

/// Cube `i` of `n`: its row (pose and colour) and its bounding sphere.
fn cube_at(i: u32, n: u32, slice: &MeshSlice) -> (Object, CullObject) {
    let side = (n as f32).sqrt().ceil();
    let (x, z) = (
        (i as f32 % side) - side / 2.0,
        (i as f32 / side).floor() - side / 2.0,
    );
    let centre = Vec3::new(x * 1.5, 0.0, z * 1.5);
    let model = Mat4::from_scale_rotation_translation(
        Vec3::splat(0.8),
        Quat::from_rotation_y(i as f32 * 0.37),
        centre,
    );
    let h = i as f32 * 0.618_034;
    let hue = |o: f32| 0.5 + 0.5 * (std::f32::consts::TAU * (h + o)).cos();
    let row = Object {
        model: model.to_cols_array(),
        color: Vec4::new(hue(0.0), hue(0.33), hue(0.67), 1.0).to_array(),
    };
    let radius = 0.8 * 0.5 * 3f32.sqrt();
    let slice = (slice.index_count, slice.first_index, slice.vertex_offset);
    (row, CullObject::new(centre.to_array(), radius, slice, 0))
}

/// The cubes on the device, the culling pass and the draw's pipeline.
struct Field {
    ctx: Context,
    pool: MeshPool,
    cube: MeshSlice,
    culling: FrustumCulling,
    pipeline: GraphicsPipeline,
    _shaders: [ShaderModule; 2],
    /// One camera buffer a frame slot, and the view-projection each holds.
    cameras: Vec<Buffer>,
    view_proj: Mutex<Vec<Mat4>>,
}

impl Field {
    /// The field and its set of `n` cubes (pushed, uploaded with the first
    /// frame).
    fn new(ctx: &Context, n: u32, aspect: f32) -> Result<(Self, DrawSet), AppError> {
        let mut pool = MeshPool::new::<LitVertex>(ctx, "shapes", Topology::TRIANGLE_LIST)?;
        let (v, i) = cube(1.0);
        let slice = pool.add(ctx, &v, &i)?;
        let mut set = DrawSet::new(ctx, "cubes", std::mem::size_of::<Object>(), n)?;
        for k in 0..n {
            let (row, bounds) = cube_at(k, n, &slice);
            set.push(bytemuck::bytes_of(&row), bounds)?;
        }
        let vs = ShaderModule::new(
            ctx,
            "many_draws_rows.vert",
            lanterna_shaders::MANY_DRAWS_ROWS_VERT,
        )?;
        let fs = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("cubes", &vs, &fs)
                .vertex::<LitVertex>()
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        let view_proj = start_camera().view_proj(aspect);
        let mut cameras = Vec::new();
        for _ in 0..3 {
            let mut b = Buffer::new(
                ctx,
                &BufferDesc {
                    name: "camera",
                    size: 64,
                    usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                    location: MemoryLocation::CpuToGpu,
                },
            )?;
            b.write(0, bytemuck::bytes_of(&view_proj.to_cols_array()))?;
            cameras.push(b);
        }
        Ok((
            Field {
                ctx: ctx.clone(),
                pool,
                cube: slice,
                culling: FrustumCulling::new(ctx)?,
                pipeline,
                _shaders: [vs, fs],
                view_proj: Mutex::new(vec![view_proj; cameras.len()]),
                cameras,
            },
            set,
        ))
    }

    /// The passes of a frame at `size` for frame slot `slot`: the set (its
    /// pending updates with `prepare`), the culling, the draw. Returns the
    /// colour image and the culling pass's count.
    fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        set: lanterna_passes::draw_set::DrawSetHandles,
        slot: usize,
        size: (u32, u32),
    ) -> (ImageHandle, lanterna::graph::BufferHandle) {
        let slot = slot % self.cameras.len();
        let view_proj = self
            .view_proj
            .lock()
            .map(|v| v[slot])
            .unwrap_or(Mat4::IDENTITY);
        let culled = self.culling.add(g, set.objects, set.len, view_proj);
        let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, size.0, size.1));
        let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, size.0, size.1));
        let (pipeline, camera, pool, ctx) =
            (&self.pipeline, &self.cameras[slot], &self.pool, &self.ctx);
        let pass = g
            .add_pass("cubes")
            .write_color(color, LoadOp::Clear([0.55, 0.7, 0.9, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0))
            .access(set.rows, Access::StorageRead(ShaderUse::Vertex), None);
        culled.read_by(pass).record(move |cx| {
            let descriptors = pipeline
                .descriptor_set(ctx, 0)
                .buffer("camera", camera)?
                .buffer("Rows", cx.buffer(set.rows)?)?
                .build()?;
            let descriptors = cx.retain(descriptors);
            let r = cx.rendering()?;
            r.bind_pipeline(pipeline)?;
            r.bind_descriptor_set(&descriptors)?;
            r.bind_mesh(pool.mesh())?;
            culled.draw(cx)
        });
        (color, culled.count)
    }
}

/// The starting camera (the window's orbit starts there too).
fn start_camera() -> lanterna_scene::Camera {
    lanterna_scene::Camera {
        eye: EYE,
        target: TARGET,
        up: Vec3::Y,
        fov_degrees: 50.0,
        near: 0.1,
        far: 400.0,
    }
}

/// In a window: the orbit camera's view culls and draws the set as it
/// stands on the device.
impl Field {
    fn set_camera(
        &self,
        slot: usize,
        camera: &lanterna_scene::Camera,
        aspect: f32,
    ) -> lanterna::Result<()> {
        let slot = slot % self.cameras.len();
        let view_proj = camera.view_proj(aspect);
        if let Ok(mut v) = self.view_proj.lock() {
            v[slot] = view_proj;
        }
        self.cameras[slot].update(0, bytemuck::bytes_of(&view_proj.to_cols_array()))
    }
}

/// The field and its set, as the window shows them.
struct Shown {
    field: Field,
    set: DrawSet,
}

impl WindowScene for Shown {
    fn set_camera(
        &self,
        slot: usize,
        camera: &lanterna_scene::Camera,
        aspect: f32,
    ) -> lanterna::Result<()> {
        self.field.set_camera(slot, camera, aspect)
    }

    fn camera(&self) -> Option<lanterna_scene::Camera> {
        Some(start_camera())
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle) {
        let size = g.image_extent(target);
        let set = self.set.import(g);
        let (color, _) = self.field.declare(g, set, slot, size);
        blit_to_window(g, color, target);
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gpu-culling: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = Args::parse();
    let ctx = start(&args.sample)?;
    let (w, h) = (args.sample.width, args.sample.height);
    let (field, mut set) = Field::new(&ctx, args.cubes, w as f32 / h as f32)?;
    let mut runner = GraphRunner::new(&ctx)?;
    // The first frame uploads the set; later ones would upload nothing.
    let (image, drawn) = {
        let mut g = RenderGraph::new();
        let handles = set.prepare(&mut g);
        let (color, count) = field.declare(&mut g, handles, 0, (w, h));
        g.output(color, Output::Readback);
        g.output(count, Output::Readback);
        let out = runner.run(g)?;
        let drawn = out
            .buffer_bytes(count)
            .and_then(|b| b.get(..4))
            .map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        (out.rgba8(color)?, drawn)
    };
    // The same test on the CPU.
    let planes = frustum_planes(start_camera().view_proj(w as f32 / h as f32));
    let slice = field.cube;
    let expected = (0..args.cubes)
        .filter(|&k| sphere_visible(&planes, &cube_at(k, args.cubes, &slice).1))
        .count();
    println!(
        "gpu-culling: {drawn} of {} cubes survived the GPU's frustum test (the CPU's: {expected}), \
         drawn by one indirect-count draw",
        args.cubes
    );
    if drawn as usize != expected {
        return Err(lanterna::Error::InvalidInput {
            what: "the frustum culling pass".into(),
            why: format!("the GPU kept {drawn} cubes, the CPU reference {expected}"),
        }
        .into());
    }
    drop(runner);
    let mut shown = Shown { field, set };
    finish_sample(&ctx, &image, Some(&mut shown), &args.sample, "gpu-culling")
}

//! Lesson: deferred shading on a render graph, and why it exists. A
//! geometry pass writes each visible surface's position, normal and
//! material to a G-buffer once; a shading pass then lights every pixel with
//! every light — here 48 coloured point lights over a floor and sixteen
//! spheres, six times what the forward pass's uniform block holds, at a
//! cost of lights × pixels however much geometry overlaps. The graph
//! orders the two passes, places every barrier, and lets transients whose
//! lifetimes do not overlap share memory.
//!
//! `cargo run -p lanterna-samples --bin deferred -- --out out/deferred.png`
//! also writes out/deferred.dot (and out/deferred.svg when Graphviz's `dot`
//! is installed).

use clap::Parser;
use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{GraphRunner, ImageHandle, Output, RenderGraph};
use lanterna::{Buffer, Context, Indices, Mesh, Topology};
use lanterna_app::window::{blit_to_window, WindowScene};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::lighting::{
    Ambient, DeferredLighting, ForwardLighting, Instance, Material, PointLight, SceneUniform,
    Specular,
};
use lanterna_passes::shapes::{plane, uv_sphere};

/// The lights: 48 around the spheres, in a ring of hues.
fn lights() -> Vec<PointLight> {
    (0..48)
        .map(|k| {
            let t = k as f32 / 48.0;
            let a = t * std::f32::consts::TAU * 3.0;
            let r = 0.6 + 2.6 * t;
            let hue = t * 6.0;
            let channel = |o: f32| (1.0 - ((hue + o) % 6.0 - 3.0).abs().min(2.0) / 2.0).max(0.0);
            PointLight {
                position: Vec3::new(r * a.cos(), 0.25 + 0.5 * (k % 3) as f32, r * a.sin()),
                color: Vec3::new(channel(0.0), channel(2.0), channel(4.0)) * 0.35 + 0.05,
                range: 1.8,
            }
        })
        .collect()
}

/// Meshes, materials, lights and the camera, made once.
struct Scene {
    deferred: DeferredLighting,
    forward: ForwardLighting,
    floor: Mesh,
    spheres: Mesh,
    floor_material: Buffer,
    sphere_material: Buffer,
    lights: Buffer,
    uniforms: Vec<Buffer>,
}

const EYE: Vec3 = Vec3::new(0.0, 4.2, 5.6);

fn view_proj(eye: Vec3, aspect: f32) -> Mat4 {
    use lanterna::glam::camera::rh::{proj::vulkan, view};
    vulkan::perspective(45f32.to_radians(), aspect, 0.1, 50.0)
        * view::look_at_mat4(eye, Vec3::new(0.0, 0.0, 0.3), Vec3::Y)
}

impl Scene {
    fn new(ctx: &Context, aspect: f32) -> Result<Self, AppError> {
        let deferred = DeferredLighting::new(ctx)?;
        let forward = ForwardLighting::new(ctx)?;
        let (fv, fi) = plane(8.0, 0.0);
        let floor = Mesh::new(
            ctx,
            "floor",
            &fv,
            Some(&Indices::U32(fi)),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(ctx, "floor", &[Instance::at(Vec3::ZERO)])?;
        let (sv, si) = uv_sphere(0.35, 48, 24);
        let grid: Vec<Instance> = (0..16)
            .map(|k| {
                let (x, z) = ((k % 4) as f32 - 1.5, (k / 4) as f32 - 1.5);
                Instance::at(Vec3::new(x * 1.1, 0.35, z * 1.1))
            })
            .collect();
        let spheres = Mesh::new(
            ctx,
            "spheres",
            &sv,
            Some(&Indices::U32(si)),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(ctx, "spheres", &grid)?;
        let material = |diffuse: Vec3, specular: f32| Material {
            diffuse,
            specular: Vec3::splat(specular),
            exponent: 48.0,
            ambient: diffuse,
            emission: Vec3::ZERO,
            model: Specular::BlinnPhong,
        };
        let floor_material = forward.material_buffer(ctx, &material(Vec3::splat(0.7), 0.1))?;
        let sphere_material = forward.material_buffer(ctx, &material(Vec3::splat(0.85), 0.5))?;
        let lights = deferred.point_lights(ctx, &lights())?;
        let uniform = SceneUniform::new(
            view_proj(EYE, aspect),
            EYE,
            &[],
            &Ambient::Constant(Vec3::splat(0.02)),
        )?;
        let uniforms = (0..2)
            .map(|_| forward.scene_buffer(ctx, &uniform))
            .collect::<lanterna::Result<Vec<_>>>()?;
        Ok(Scene {
            deferred,
            forward,
            floor,
            spheres,
            floor_material,
            sphere_material,
            lights,
            uniforms,
        })
    }

    /// Declares the geometry and shading passes; returns the lit image.
    fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        slot: usize,
        size: (u32, u32),
    ) -> ImageHandle {
        self.deferred.declare_many(
            g,
            size,
            &self.uniforms[slot % self.uniforms.len()],
            &[
                (&self.floor, &self.floor_material),
                (&self.spheres, &self.sphere_material),
            ],
            &self.lights,
        )
    }
}

/// In a window: the same two passes at the window's size, the orbit
/// camera in the scene uniform, the result blitted onto the swapchain.
impl WindowScene for Scene {
    fn set_camera(
        &self,
        slot: usize,
        camera: &lanterna_scene::Camera,
        aspect: f32,
    ) -> lanterna::Result<()> {
        let u = SceneUniform::new(
            camera.view_proj(aspect),
            camera.eye,
            &[],
            &Ambient::Constant(Vec3::splat(0.02)),
        )?;
        self.uniforms[slot % self.uniforms.len()].update(0, bytemuck::bytes_of(&u))
    }

    fn camera(&self) -> Option<lanterna_scene::Camera> {
        Some(lanterna_scene::Camera {
            eye: EYE,
            target: Vec3::new(0.0, 0.0, 0.3),
            up: Vec3::Y,
            fov_degrees: 45.0,
            near: 0.1,
            far: 50.0,
        })
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle) {
        let size = g.image_extent(target);
        let lit = Scene::declare(self, g, slot, size);
        blit_to_window(g, lit, target);
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("deferred: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = SampleArgs::parse();
    let ctx = start(&args)?;
    let mut scene = Scene::new(&ctx, args.width as f32 / args.height as f32)?;
    let _ = &scene.forward;
    let mut runner = GraphRunner::new(&ctx)?;
    let mut graph = RenderGraph::new();
    let lit = scene.declare(&mut graph, 0, (args.width, args.height));
    graph.output(lit, Output::Readback);

    // Compiling is plain data: look at the plan before running it.
    let plan = runner.plan(&mut graph)?;
    let m = &plan.memory;
    println!(
        "{} point lights; G-buffer and targets: {} KiB aliased, {} KiB without aliasing ({:.0} % saved)",
        lights().len(),
        m.aliased_bytes / 1024,
        m.unaliased_bytes / 1024,
        100.0 * (1.0 - m.aliased_bytes as f64 / m.unaliased_bytes.max(1) as f64)
    );
    let dot_path = args.out_or("deferred.png").with_extension("dot");
    lanterna_app::write_dot(&graph.to_dot(&plan), &dot_path)?;

    let frame = runner.run(graph)?;
    let image = frame.rgba8(lit)?;
    drop(runner);
    finish_sample(&ctx, &image, Some(&mut scene), &args, "deferred")
}

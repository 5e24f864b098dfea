//! `heightfield`: a small application built on Lanterna the way a
//! downstream crate would build on it, using only the public API.
//!
//! - Its shaders live in `shaders/` and are compiled by its `build.rs`
//!   (`lanterna_glsl::build::Shaders`), `#include`s and all; the palette's
//!   checker size is a specialization constant the build keeps and the
//!   application sets ([`CHECKER_CELL`]).
//! - One [`GraphRunner`] for the application's life, kept in
//!   [`Heightfield`]: graphs borrow resources for one frame only.
//! - Its own vertex type, [`Ground`] (`#[derive(Vertex)]`, uv as half
//!   floats), drawn as one triangle strip per row with primitive restart.
//! - A glTF model (the Khronos "Box Vertex Colors", `assets/`) uploaded
//!   once as a [`GpuModel`] and drawn into the application's own lit pass,
//!   depth-tested against the terrain ([`model_place`]).
//! - One render graph a frame: a compute pass ([`Dispatch`]) fills a
//!   palette image, a pass of its own lights the terrain (the forward
//!   pass's draw) and the model (the metallic–roughness pass's draws) with
//!   one depth buffer, and a graphics pass tints the lit image by the
//!   palette; both images are read back.
//!
//! ```no_run
//! let ctx = lanterna::Context::new()?;
//! let mut app = heightfield::Heightfield::new(&ctx, 96, 96)?;
//! let frame = app.render()?;
//! frame.graded.save("heightfield.png").ok();
//! # Ok::<(), lanterna::Error>(())
//! ```

use std::sync::Arc;

use lanterna::glam::{Mat4, Quat, Vec3};
use lanterna::graph::{
    DepthLoad, Dispatch, Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph,
};
use lanterna::half::f16;
use lanterna::pipeline::Specialization;
use lanterna::vertex::Vertex;
use lanterna::{
    vk, Buffer, ComputePipeline, Context, Indices, Mesh, Result, ShaderModule, Topology,
};
use lanterna_passes::lighting::equations::shade;
use lanterna_passes::lighting::{
    Ambient, ForwardLighting, Instance, Light, Material, PbrLighting, SceneUniform,
};
use lanterna_scene::{gltf_model, GpuModel, ModelFrame};

/// The model drawn on the terrain: the Khronos sample "Box Vertex Colors"
/// (CC0), a unit cube from 0 to 1 with vertex colours.
pub const MODEL_GLB: &[u8] = include_bytes!("../assets/BoxVertexColors.glb");

/// Where the model stands: a 0.4-wide box, its corner at (0.15, −0.05,
/// 0.15), turned 30° about +y.
pub fn model_place() -> Instance {
    Instance::new(
        Vec3::new(0.15, -0.05, 0.15),
        Quat::from_rotation_y(30f32.to_radians()),
        0.4,
    )
}

/// The model's footprint in world x and z (min, max): the box's corners
/// placed by [`model_place`].
pub fn model_footprint() -> ([f32; 2], [f32; 2]) {
    let m = model_place().matrix();
    let mut lo = [f32::MAX; 2];
    let mut hi = [f32::MIN; 2];
    for i in 0..8u32 {
        let c = Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
        let p = m.transform_point3(c);
        for (k, v) in [p.x, p.z].into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    (lo, hi)
}

/// The SPIR-V of `shaders/`, compiled by build.rs.
mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

/// The application's vertex: position and normal as floats, uv as half
/// floats (fed to the forward pass's `vec2 inUV`).
#[derive(Clone, Copy, Debug, Vertex)]
#[repr(C)]
pub struct Ground {
    /// World position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Texture coordinate, 16-bit floats.
    pub uv: [f16; 2],
}

/// Grid vertices along each side.
pub const GRID: u32 = 64;

/// The terrain: `0.15 sin(3x) cos(2z)` over `[-1, 1]²`.
pub fn height(x: f32, z: f32) -> f32 {
    0.15 * (3.0 * x).sin() * (2.0 * z).cos()
}

/// The terrain's unit normal at `(x, z)`.
pub fn normal(x: f32, z: f32) -> Vec3 {
    let dx = 0.45 * (3.0 * x).cos() * (2.0 * z).cos();
    let dz = -0.3 * (3.0 * x).sin() * (2.0 * z).sin();
    Vec3::new(-dx, 1.0, -dz).normalize()
}

/// The palette's checker cell, in texels: the value the application gives
/// `palette.comp`'s specialization constant `CELL` (whose default is 8).
pub const CHECKER_CELL: u32 = 12;

/// The palette's checker at texel `(x, y)`, as `shaders/include/checker.glsl`
/// with [`CHECKER_CELL`].
pub fn checker(x: u32, y: u32) -> [f32; 3] {
    let r = if (x / CHECKER_CELL).is_multiple_of(2) {
        0.5
    } else {
        1.0
    };
    let g = if (y / CHECKER_CELL).is_multiple_of(2) {
        1.0
    } else {
        0.5
    };
    [r, g, 1.0]
}

/// The camera: straight down from y = 5, orthographic over the terrain.
pub fn view_proj() -> Mat4 {
    use lanterna::glam::camera::rh::{proj::vulkan, view};
    vulkan::orthographic(-1.0, 1.0, -1.0, 1.0, 0.1, 20.0)
        * view::look_at_mat4(eye(), Vec3::ZERO, Vec3::NEG_Z)
}

/// Where the eye is.
pub fn eye() -> Vec3 {
    Vec3::new(0.0, 5.0, 0.0)
}

/// The sun.
pub fn light() -> Light {
    Light::Directional {
        toward: Vec3::new(0.5, 0.7, 0.3).normalize(),
        color: Vec3::new(1.0, 0.95, 0.85),
    }
}

/// Sky and ground light.
pub fn ambient() -> Ambient {
    Ambient::Hemispheric {
        up: Vec3::new(0.15, 0.2, 0.3),
        down: Vec3::new(0.05, 0.04, 0.03),
        direction: Vec3::Y,
    }
}

/// The terrain's material: diffuse only.
pub fn material() -> Material {
    Material::diffuse(Vec3::new(0.45, 0.6, 0.3))
}

/// The grid (`GRID`² vertices) and its strips, one a row, cut by the
/// restart index.
pub fn terrain() -> (Vec<Ground>, Indices) {
    let n = GRID;
    let at = |i: u32| i as f32 / (n - 1) as f32 * 2.0 - 1.0;
    let mut vertices = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (at(i), at(j));
            vertices.push(Ground {
                position: [x, height(x, z), z],
                normal: normal(x, z).to_array(),
                uv: [
                    f16::from_f32(i as f32 / (n - 1) as f32),
                    f16::from_f32(j as f32 / (n - 1) as f32),
                ],
            });
        }
    }
    let mut indices = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n {
            indices.push(j * n + i);
            indices.push((j + 1) * n + i);
        }
        indices.push(u32::MAX);
    }
    (vertices, Indices::U32(indices))
}

/// What a frame gives back.
pub struct Frame {
    /// The forward pass's lit terrain.
    pub lit: lanterna::image::RgbaImage,
    /// The lit terrain tinted by the palette.
    pub graded: lanterna::image::RgbaImage,
}

/// Everything the application keeps on the device, and the one runner
/// that renders every frame.
pub struct Heightfield {
    runner: GraphRunner,
    width: u32,
    height: u32,
    palette: ComputePipeline,
    grade_vs: ShaderModule,
    grade_fs: ShaderModule,
    fullscreen: Mesh,
    forward: ForwardLighting,
    terrain: Mesh,
    scene: Buffer,
    material: Buffer,
    model: GpuModel,
}

impl Heightfield {
    /// Builds the pipelines from the shaders compiled at build time and
    /// uploads the terrain, for `width`×`height` frames.
    pub fn new(ctx: &Context, width: u32, height: u32) -> Result<Self> {
        // The build kept palette.comp's specialization constant: parsed
        // again here, it is set when the pipeline is built.
        let palette = ShaderModule::from_glsl_source(ctx, &shaders::PALETTE_COMP)?;
        let cell = Specialization::new().set("CELL", CHECKER_CELL as i32);
        let forward = ForwardLighting::new(ctx)?;
        let (vertices, indices) = terrain();
        let terrain = Mesh::new(
            ctx,
            "terrain",
            &vertices,
            Some(&indices),
            Topology::TRIANGLE_STRIP_RESTART,
        )?
        .with_instances(ctx, "terrain instance", &[Instance::at(Vec3::ZERO)])?;
        let scene = forward.scene_buffer(
            ctx,
            &SceneUniform::new(view_proj(), eye(), &[light()], &ambient())?,
        )?;
        let material = forward.material_buffer(ctx, &material())?;
        // The model, uploaded once: meshes, material buffers (and textures
        // and samplers, had it any) for the metallic–roughness pass.
        // A GltfError converts into lanterna::Error, so `?` takes it.
        let loaded =
            gltf_model::load_bytes(std::path::Path::new("BoxVertexColors.glb"), MODEL_GLB)?;
        let pbr = Arc::new(PbrLighting::new(ctx)?);
        let model = GpuModel::new(ctx, &pbr, &loaded, &[model_place()])?;
        Ok(Heightfield {
            runner: GraphRunner::new(ctx)?,
            width,
            height,
            palette: ComputePipeline::specialized(ctx, "palette", &palette, &cell)?,
            grade_vs: ShaderModule::new(ctx, "grade.vert", shaders::GRADE_VERT)?,
            grade_fs: ShaderModule::new(ctx, "grade.frag", shaders::GRADE_FRAG)?,
            fullscreen: Mesh::procedural(3, Topology::TRIANGLE_LIST),
            forward,
            terrain,
            scene,
            material,
            model,
        })
    }

    /// Runs one frame's graph on the application's runner and reads both
    /// images back.
    pub fn render(&mut self) -> Result<Frame> {
        let (w, h) = (self.width, self.height);
        let rgba8 = |_name: &str| ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h);
        let mut g = RenderGraph::new();
        let palette = g.image("palette", rgba8("palette"));
        g.add_compute_pass("palette").dispatch(
            Dispatch::new(&self.palette)
                .storage_image("palette", palette)
                .groups_for(w, h),
        );
        let lit = g.image("lit", rgba8("lit"));
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
        // One pass of the application's, one depth buffer: the model first,
        // so that the depth test (not the order) hides what is behind it.
        let pass = g
            .add_pass("lit")
            .write_color(lit, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0));
        let pass = self
            .model
            .declare(pass, &ModelFrame::new(&self.scene, eye()));
        pass.draw(
            self.forward
                .draw(&self.terrain, &self.scene, &self.material),
        );
        let graded = g.image("graded", rgba8("graded"));
        g.add_pass("grade")
            .write_color(graded, LoadOp::DontCare)
            .draw(
                Draw::new(&self.grade_vs, &self.grade_fs, &self.fullscreen)
                    .texture("lit", lit)
                    .texture("palette", palette),
            );
        g.output(lit, Output::Readback);
        g.output(graded, Output::Readback);
        let frame = self.runner.run(g)?;
        Ok(Frame {
            lit: frame.rgba8(lit)?,
            graded: frame.rgba8(graded)?,
        })
    }
}

/// The world (x, z) under the centre of pixel `(px, py)` of a
/// `width`×`rows` frame (the camera looks straight down).
pub fn pixel_ground(px: u32, py: u32, width: u32, rows: u32) -> (f32, f32) {
    let ndc_x = (px as f32 + 0.5) / width as f32 * 2.0 - 1.0;
    let ndc_y = (py as f32 + 0.5) / rows as f32 * 2.0 - 1.0;
    let p = view_proj().inverse() * lanterna::glam::Vec4::new(ndc_x, ndc_y, 0.5, 1.0);
    (p.x / p.w, p.z / p.w)
}

/// The CPU's lit color at pixel `(px, py)` of a `width`×`rows` frame:
/// the surface point under the pixel's center (orthographic, straight
/// down), shaded by docs/lighting.md's equation with the terrain's analytic normal.
pub fn expected_lit(px: u32, py: u32, width: u32, rows: u32) -> Vec3 {
    let ndc_x = (px as f32 + 0.5) / width as f32 * 2.0 - 1.0;
    let ndc_y = (py as f32 + 0.5) / rows as f32 * 2.0 - 1.0;
    let p = view_proj().inverse() * lanterna::glam::Vec4::new(ndc_x, ndc_y, 0.5, 1.0);
    let (x, z) = (p.x / p.w, p.z / p.w);
    let surface = Vec3::new(x, height(x, z), z);
    shade(
        surface,
        normal(x, z),
        eye(),
        &[light()],
        &material(),
        &ambient(),
    )
}

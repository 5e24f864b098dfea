//! "many-draws", the draw-heavy benchmark scene (issue 18): N cubes, each
//! its own indexed draw with 80 bytes of its own data (`mat4 model; vec4
//! color`) computed afresh every frame, one camera uniform, Lambert shading
//! on a 256² target so that a draw's CPU cost dominates. The draws are
//! spread over one or more passes that render into the same images.
//!
//! Three ways to feed the per-draw data, each a [`Feed`]: declared
//! [`Draw`]s with push constants, the pass's record closure pushing them
//! itself, and declared draws with a 256-byte uniform block in the frame's
//! uniform arena. `lanterna-baseline` draws the same scene in raw ash.

use bytemuck::{Pod, Zeroable};
use lanterna::glam::{Mat4, Quat, Vec3, Vec4};
use lanterna::graph::{DepthLoad, Draw, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
use lanterna::{
    vk, Buffer, BufferDesc, Context, Indices, MemoryLocation, Mesh, Result, ShaderModule,
};
use lanterna::{Topology, COLOR_FORMAT, DEPTH_FORMAT};

use crate::shapes::{cube, LitVertex};

/// The target's side, in pixels.
pub const SIZE: u32 = 256;

/// One draw's data as push constants: 80 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Object {
    /// Object to world, column-major.
    pub model: [f32; 16],
    /// Its colour (alpha unused).
    pub color: [f32; 4],
}

/// One draw's data as a 256-byte uniform block (`many_draws_uniform.vert`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ObjectBlock {
    /// The push-constant fields.
    pub object: Object,
    /// What a real renderer would carry besides (zero here).
    pub extra: [[f32; 4]; 11],
}

/// How the per-draw data reaches the shaders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feed {
    /// N declared [`Draw`]s, each with [`Draw::push_constants`]; the
    /// camera bound once for the pass ([`lanterna::graph::PassBuilder::bind`]).
    Declared,
    /// The pass's record closure: `Rendering::push_constants` and
    /// `draw_mesh`, the pipeline and camera set bound once.
    Closure,
    /// N declared draws, each with [`Draw::uniform_data`] (256 bytes).
    Uniform,
    /// N declared [`Draw`]s as a new user writes them: each names the
    /// camera itself ([`Draw::buffer`]) and pushes its data.
    Named,
}

impl Feed {
    /// The name `lanterna bench many-draws --feed` takes.
    pub fn name(self) -> &'static str {
        match self {
            Feed::Declared => "declared",
            Feed::Closure => "closure",
            Feed::Uniform => "uniform",
            Feed::Named => "named",
        }
    }
}

/// The camera: an orthographic view of the unit square (y up), depth
/// 0..1 over z in [-2, 2].
pub fn view_proj() -> Mat4 {
    // Vulkan clip space: y down, depth = (2 - z) / 4 (nearer, smaller).
    Mat4::from_cols(
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -1.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -0.25, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 1.0),
    )
}

/// Draw `i` of `n` in frame `frame`: a cube on a square grid filling the
/// view, turned by the frame number, in a colour of its own.
pub fn object(i: usize, n: usize, frame: u64) -> Object {
    let side = (n as f32).sqrt().ceil().max(1.0);
    let cell = 2.0 / side;
    let (x, y) = ((i as f32 % side), (i as f32 / side).floor());
    let centre = Vec3::new(-1.0 + cell * (x + 0.5), -1.0 + cell * (y + 0.5), 0.0);
    let angle = frame as f32 * 0.05 + i as f32 * 0.37;
    let model = Mat4::from_scale_rotation_translation(
        Vec3::splat(cell * 0.55),
        Quat::from_euler(lanterna::glam::EulerRot::YXZ, angle, 0.6, 0.0),
        centre,
    );
    let h = i as f32 * 0.618_034;
    let hue = |o: f32| 0.5 + 0.5 * (std::f32::consts::TAU * (h + o)).cos();
    Object {
        model: model.to_cols_array(),
        color: Vec4::new(hue(0.0), hue(0.33), hue(0.67), 1.0).to_array(),
    }
}

/// The first and one-past-last draw of pass `pass` of `passes` over `n`.
pub fn pass_range(pass: usize, passes: usize, n: usize) -> (usize, usize) {
    (pass * n / passes, (pass + 1) * n / passes)
}

/// The scene's device objects, made once.
#[derive(Debug)]
pub struct ManyDraws {
    ctx: Context,
    vertex: ShaderModule,
    vertex_uniform: ShaderModule,
    fragment: ShaderModule,
    mesh: Mesh,
    camera: Buffer,
    /// The record closure's pipeline (the same one the declared draws get).
    pipeline: GraphicsPipeline,
}

impl ManyDraws {
    /// Uploads the cube and the camera; builds the closure's pipeline.
    pub fn new(ctx: &Context) -> Result<Self> {
        let vertex = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let vertex_uniform = ShaderModule::new(
            ctx,
            "many_draws_uniform.vert",
            lanterna_shaders::MANY_DRAWS_UNIFORM_VERT,
        )?;
        let fragment =
            ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let (v, i) = cube(1.0);
        let mesh = Mesh::new(
            ctx,
            "cube",
            &v,
            Some(&Indices::U32(i)),
            Topology::TRIANGLE_LIST,
        )?;
        let mut camera = Buffer::new(
            ctx,
            &BufferDesc {
                name: "camera",
                size: 64,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        camera.write(0, bytemuck::bytes_of(&view_proj().to_cols_array()))?;
        let pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("many-draws", &vertex, &fragment)
                .vertex::<LitVertex>()
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        Ok(ManyDraws {
            ctx: ctx.clone(),
            vertex,
            vertex_uniform,
            fragment,
            mesh,
            camera,
            pipeline,
        })
    }

    /// One frame of `n` draws over `passes` passes (at least 1), fed as
    /// `feed` says, the objects posed for frame number `frame`. With
    /// `readback` the colour image is read back.
    pub fn frame(
        &self,
        n: usize,
        passes: usize,
        frame: u64,
        feed: Feed,
        readback: bool,
    ) -> (RenderGraph<'_>, ImageHandle) {
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, SIZE, SIZE));
        let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, SIZE, SIZE));
        let passes = passes.max(1);
        for p in 0..passes {
            let (first, last) = pass_range(p, passes, n);
            let (load, depth_load) = if p == 0 {
                (
                    LoadOp::Clear([0.05, 0.05, 0.08, 1.0]),
                    DepthLoad::Clear(1.0),
                )
            } else {
                (LoadOp::Load, DepthLoad::Load)
            };
            let mut pass = g
                .add_pass(&format!("cubes {p}"))
                .write_color(color, load)
                .depth(depth, depth_load);
            match feed {
                Feed::Declared => {
                    pass = pass.bind("camera", &self.camera);
                    for i in first..last {
                        let o = object(i, n, frame);
                        pass = pass.draw(
                            Draw::new(&self.vertex, &self.fragment, &self.mesh)
                                .push_constants(bytemuck::bytes_of(&o)),
                        );
                    }
                }
                Feed::Named => {
                    for i in first..last {
                        let o = object(i, n, frame);
                        pass = pass.draw(
                            Draw::new(&self.vertex, &self.fragment, &self.mesh)
                                .buffer("camera", &self.camera)
                                .push_constants(bytemuck::bytes_of(&o)),
                        );
                    }
                }
                Feed::Uniform => {
                    pass = pass.bind("camera", &self.camera);
                    for i in first..last {
                        let block = ObjectBlock {
                            object: object(i, n, frame),
                            extra: [[0.0; 4]; 11],
                        };
                        pass = pass.draw(
                            Draw::new(&self.vertex_uniform, &self.fragment, &self.mesh)
                                .uniform_data("object", bytemuck::bytes_of(&block)),
                        );
                    }
                }
                Feed::Closure => {
                    let (pipeline, camera, mesh) = (&self.pipeline, &self.camera, &self.mesh);
                    let ctx = &self.ctx;
                    pass.record(move |cx| {
                        let set = pipeline
                            .descriptor_set(ctx, 0)
                            .buffer("camera", camera)?
                            .build()?;
                        let set = cx.retain(set);
                        let r = cx.rendering()?;
                        r.bind_pipeline(pipeline)?;
                        r.bind_descriptor_set(&set)?;
                        for i in first..last {
                            let o = object(i, n, frame);
                            r.push_constants(0, bytemuck::bytes_of(&o))?;
                            r.draw_mesh(mesh)?;
                        }
                        Ok(())
                    });
                    continue;
                }
            }
            let _ = pass;
        }
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        (g, color)
    }
}

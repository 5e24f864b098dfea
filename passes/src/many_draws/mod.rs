//! "many-draws", the draw-heavy benchmark scene (issue 18): N cubes, each
//! its own indexed draw with 80 bytes of its own data (`mat4 model; vec4
//! color`) computed afresh every frame, one camera uniform, Lambert shading
//! on a 256² target so that a draw's CPU cost dominates. The draws are
//! spread over one or more passes that render into the same images.
//!
//! Ways to feed the per-draw data, each a [`Feed`]: declared [`Draw`]s
//! with push constants, the pass's record closure pushing them itself,
//! declared draws with a 256-byte uniform block in the frame's uniform
//! arena; and GPU-driven (issue 30): every object's data a row of a
//! storage buffer the frame uploads, the cube a slice of a [`MeshPool`],
//! all drawn by one `vkCmdDrawIndexedIndirect`, or culled on the GPU
//! first ([`crate::culling`]) and drawn by one indirect-count draw. A
//! [`View`] picks the camera: all of the grid, or a quarter of it.
//! `lanterna-baseline` draws the same scene in raw ash.

use bytemuck::{Pod, Zeroable};
use lanterna::glam::{Mat4, Quat, Vec3, Vec4};
use lanterna::graph::{DepthLoad, Draw, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
use lanterna::{
    vk, Buffer, BufferDesc, Context, Indices, MemoryLocation, Mesh, MeshPool, MeshSlice, Result,
    ShaderModule,
};

use crate::culling::FrustumCulling;
use crate::draw_set::DrawSet;
use crate::occlusion::{OcclusionCulling, OcclusionState};

mod gpu_driven;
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
    /// N declared [`Draw`]s, each with its row ([`Draw::row`]) instead of
    /// push constants: the graph batches them into one
    /// `vkCmdDrawIndexedIndirect` a pass (the camera bound once).
    Rows,
    /// GPU-driven: the objects' rows uploaded ([`RenderGraph::upload`]),
    /// with N indirect commands written on the CPU, drawn by one
    /// `vkCmdDrawIndexedIndirect` (the passes argument is ignored).
    Indirect,
    /// [`Feed::Indirect`] culled first: a compute pass tests each object's
    /// bounding sphere against the view and writes the survivors'
    /// commands and count, drawn by one `vkCmdDrawIndexedIndirectCount`.
    IndirectFrustum,
    /// [`Feed::IndirectFrustum`] from a retained [`DrawSet`]: the objects,
    /// posed once (as frame 0), stay on the device; a frame uploads
    /// nothing ([`ManyDraws::frame_mut`] draws it).
    Retained,
    /// Two-phase occlusion culling ([`crate::occlusion`]): what was
    /// visible last frame drawn first, a depth pyramid built from it, the
    /// rest tested against it and what is newly visible drawn
    /// ([`ManyDraws::frame_mut`] draws it).
    IndirectOccluded,
}

/// What the camera sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// The whole grid.
    #[default]
    All,
    /// The grid's middle quarter (half its width and height): about three
    /// quarters of the objects lie outside the view.
    Quarter,
    /// All of the grid behind a wall (one more object, drawn last) that
    /// hides 90 % of it: the occlusion scene.
    Walled,
}

impl Feed {
    /// The name `lanterna bench many-draws --feed` takes.
    pub fn name(self) -> &'static str {
        match self {
            Feed::Declared => "declared",
            Feed::Closure => "closure",
            Feed::Uniform => "uniform",
            Feed::Named => "named",
            Feed::Rows => "rows",
            Feed::Indirect => "indirect",
            Feed::IndirectFrustum => "indirect-frustum",
            Feed::Retained => "retained",
            Feed::IndirectOccluded => "indirect-occluded",
        }
    }

    /// Every feed, in the order `--feed` lists them.
    pub const ALL: [Feed; 9] = [
        Feed::Declared,
        Feed::Closure,
        Feed::Uniform,
        Feed::Named,
        Feed::Rows,
        Feed::Indirect,
        Feed::IndirectFrustum,
        Feed::Retained,
        Feed::IndirectOccluded,
    ];
}

impl View {
    /// The name `lanterna bench many-draws --view` takes.
    pub fn name(self) -> &'static str {
        match self {
            View::All => "all",
            View::Quarter => "quarter",
            View::Walled => "walled",
        }
    }

    /// Every view.
    pub const ALL: [View; 3] = [View::All, View::Quarter, View::Walled];

    /// The camera's view-projection.
    pub fn view_proj(self) -> Mat4 {
        match self {
            View::All | View::Walled => view_proj(),
            View::Quarter => view_proj() * Mat4::from_scale(Vec3::new(2.0, 2.0, 1.0)),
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

/// The centre of cube `i` of `n` and its cell's side: a square grid
/// filling [-1, 1]².
fn grid_cell(i: usize, n: usize) -> (Vec3, f32) {
    let side = (n as f32).sqrt().ceil().max(1.0);
    let cell = 2.0 / side;
    let (x, y) = ((i as f32 % side), (i as f32 / side).floor());
    let centre = Vec3::new(-1.0 + cell * (x + 0.5), -1.0 + cell * (y + 0.5), 0.0);
    (centre, cell)
}

/// The bounding sphere of cube `i` of `n` (whatever its turn): its centre
/// and the half-diagonal of the scaled unit cube.
pub fn bounds(i: usize, n: usize) -> ([f32; 3], f32) {
    let (centre, cell) = grid_cell(i, n);
    (centre.to_array(), cell * 0.55 * 0.5 * 3f32.sqrt())
}

/// Draw `i` of `n` in frame `frame`: a cube on a square grid filling the
/// view, turned by the frame number, in a colour of its own.
pub fn object(i: usize, n: usize, frame: u64) -> Object {
    let (centre, cell) = grid_cell(i, n);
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

/// Objects a frame of `n` cubes draws in `view`: the cubes, and the wall.
pub fn total(view: View, n: usize) -> usize {
    n + usize::from(view == View::Walled)
}

/// The wall of [`View::Walled`]: the unit cube made 2 × 1.8 × 0.1, in
/// front of the grid (z = 1.5), its top edge 0.2 below the view's.
fn wall() -> (Mat4, Vec3) {
    let centre = Vec3::new(0.0, -0.1, 1.5);
    let model = Mat4::from_translation(centre) * Mat4::from_scale(Vec3::new(2.0, 1.8, 0.1));
    (model, centre)
}

/// Object `i` of a frame of `n` cubes in `view`: cube `i`, or (`i == n`)
/// the wall.
pub fn object_in(view: View, i: usize, n: usize, frame: u64) -> Object {
    if view == View::Walled && i == n {
        return Object {
            model: wall().0.to_cols_array(),
            color: [0.6, 0.6, 0.62, 1.0],
        };
    }
    object(i, n, frame)
}

/// The bounding sphere of object `i` of `n` in `view`.
pub fn bounds_in(view: View, i: usize, n: usize) -> ([f32; 3], f32) {
    if view == View::Walled && i == n {
        let half = Vec3::new(1.0, 0.9, 0.05);
        return (wall().1.to_array(), half.length());
    }
    bounds(i, n)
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
    /// The indirect feeds': the cube as a slice of a mesh pool, the
    /// pipeline that reads rows, and the culling pass.
    pool: MeshPool,
    cube: MeshSlice,
    vertex_rows: ShaderModule,
    rows_pipeline: GraphicsPipeline,
    culling: FrustumCulling,
    occlusion: OcclusionCulling,
    view: View,
    /// The retained feed's set, made on its first frame.
    retained: Option<DrawSet>,
    /// What the occluded feed saw last frame.
    occlusion_state: Option<OcclusionState>,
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
            Some(&Indices::U32(i.clone())),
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
        let mut pool = MeshPool::new::<LitVertex>(ctx, "many-draws", Topology::TRIANGLE_LIST)?;
        let cube = pool.add(ctx, &v, &i)?;
        let vertex_rows = ShaderModule::new(
            ctx,
            "many_draws_rows.vert",
            lanterna_shaders::MANY_DRAWS_ROWS_VERT,
        )?;
        let rows_pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("many-draws rows", &vertex_rows, &fragment)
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
            pool,
            cube,
            vertex_rows,
            rows_pipeline,
            culling: FrustumCulling::new(ctx)?,
            occlusion: OcclusionCulling::new(ctx)?,
            view: View::All,
            retained: None,
            occlusion_state: None,
        })
    }

    /// Points the camera as `view` says (all of the grid by default).
    pub fn set_view(&mut self, view: View) -> Result<()> {
        let m = view.view_proj().to_cols_array();
        self.camera.write(0, bytemuck::bytes_of(&m))?;
        self.view = view;
        Ok(())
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
        let view = self.view;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, SIZE, SIZE));
        let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, SIZE, SIZE));
        // Through `&self` the retained feed's picture is the culled feed's
        // of frame 0 (`frame_mut` keeps the set on the device).
        let (feed, frame) = match feed {
            Feed::Retained => (Feed::IndirectFrustum, 0),
            Feed::IndirectOccluded => (Feed::IndirectFrustum, frame),
            other => (other, frame),
        };
        if matches!(feed, Feed::Indirect | Feed::IndirectFrustum) {
            self.indirect_pass(&mut g, (color, depth), n, frame, feed);
        }
        let passes = if matches!(feed, Feed::Indirect | Feed::IndirectFrustum) {
            0
        } else {
            passes.max(1)
        };
        for p in 0..passes {
            let (first, last) = pass_range(p, passes, total(self.view, n));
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
                        let o = object_in(view, i, n, frame);
                        pass = pass.draw(
                            Draw::new(&self.vertex, &self.fragment, &self.mesh)
                                .push_constants(bytemuck::bytes_of(&o)),
                        );
                    }
                }
                Feed::Rows => {
                    pass = pass.bind("camera", &self.camera);
                    for i in first..last {
                        let o = object_in(view, i, n, frame);
                        pass = pass.draw(
                            Draw::new(&self.vertex_rows, &self.fragment, &self.mesh)
                                .row("Rows", bytemuck::bytes_of(&o)),
                        );
                    }
                }
                Feed::Named => {
                    for i in first..last {
                        let o = object_in(view, i, n, frame);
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
                            object: object_in(view, i, n, frame),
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
                            let o = object_in(view, i, n, frame);
                            r.push_constants(0, bytemuck::bytes_of(&o))?;
                            r.draw_mesh(mesh)?;
                        }
                        Ok(())
                    });
                    continue;
                }
                Feed::Indirect
                | Feed::IndirectFrustum
                | Feed::Retained
                | Feed::IndirectOccluded => {
                    unreachable!("drawn above")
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

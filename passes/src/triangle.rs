//! The debug triangle: three vertices with a color each, interpolated.

use lanterna::vk;
use lanterna::{
    Buffer, Context, GraphicsPipeline, GraphicsPipelineDesc, Rendering, Result, ShaderModule,
    Topology, Vertex, COLOR_FORMAT, DEPTH_FORMAT,
};

/// A vertex with a 2D clip-space position and an RGB color.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable, Vertex)]
pub struct ColorVertex {
    /// Clip-space x and y (Vulkan: y points down); feeds `inPosition`.
    pub position: [f32; 2],
    /// Linear RGB, 0 to 1; feeds `inColor`.
    pub color: [f32; 3],
}

/// The triangle: red at the top, green bottom left, blue bottom right.
pub const TRIANGLE_VERTICES: [ColorVertex; 3] = [
    ColorVertex {
        position: [0.0, -0.8],
        color: [1.0, 0.0, 0.0],
    },
    ColorVertex {
        position: [-0.8, 0.8],
        color: [0.0, 1.0, 0.0],
    },
    ColorVertex {
        position: [0.8, 0.8],
        color: [0.0, 0.0, 1.0],
    },
];

/// Draws [`TRIANGLE_VERTICES`]: into an open rendering scope
/// ([`TrianglePass::draw`]), or as a pass of a graph
/// ([`TrianglePass::declare`]).
#[derive(Debug)]
pub struct TrianglePass {
    pipeline: GraphicsPipeline,
    vertices: Buffer,
    vs: ShaderModule,
    fs: ShaderModule,
    mesh: lanterna::Mesh,
}

impl TrianglePass {
    /// Builds the pipeline and uploads the vertices.
    pub fn new(ctx: &Context) -> Result<Self> {
        let vs = ShaderModule::new(ctx, "triangle.vert", lanterna_shaders::TRIANGLE_VERT)?;
        let fs = ShaderModule::new(ctx, "triangle.frag", lanterna_shaders::TRIANGLE_FRAG)?;
        // The vertex input state comes from the shader and `ColorVertex`.
        let desc = GraphicsPipelineDesc::new("triangle", &vs, &fs)
            .vertex::<ColorVertex>()
            .topology(Topology::TRIANGLE_LIST)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let pipeline = GraphicsPipeline::new(ctx, &desc)?;
        let vertices = ctx.upload_buffer(
            "triangle vertices",
            bytemuck::cast_slice(&TRIANGLE_VERTICES),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let mesh = lanterna::Mesh::new(
            ctx,
            "triangle",
            &TRIANGLE_VERTICES,
            None,
            Topology::TRIANGLE_LIST,
        )?;
        Ok(TrianglePass {
            pipeline,
            vertices,
            vs,
            fs,
            mesh,
        })
    }

    /// Declares the pass into `graph`: `target` cleared to `clear`, the
    /// triangle drawn over it (its pipeline built by reflection for the
    /// target's format). Returns `target`.
    pub fn declare<'a>(
        &'a self,
        graph: &mut lanterna::graph::RenderGraph<'a>,
        target: lanterna::graph::ImageHandle,
        clear: [f32; 4],
    ) -> lanterna::graph::ImageHandle {
        graph
            .add_pass("triangle")
            .write_color(target, lanterna::graph::LoadOp::Clear(clear))
            .draw(lanterna::graph::Draw::new(&self.vs, &self.fs, &self.mesh));
        target
    }

    /// Records the draw into an open rendering scope.
    pub fn draw(&self, rendering: &mut Rendering<'_, '_>) -> Result<()> {
        rendering.bind_pipeline(&self.pipeline)?;
        rendering.bind_vertex_buffer(0, &self.vertices);
        rendering.draw(3, 1)
    }
}

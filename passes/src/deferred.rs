//! A small deferred frame on the render graph: G-buffer → lighting →
//! tonemap → readback, with simple shading (the real lighting passes are
//! their own module). The `deferred` sample and the graph tests use it.

use lanterna::graph::{DepthLoad, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::vertex::Vertex;
use lanterna::{
    vk, Buffer, Context, GraphicsPipeline, GraphicsPipelineDesc, Result, Sampler, SamplerDesc,
    ShaderModule, Topology,
};

/// The G-buffer's vertex: position and color.
#[derive(Debug, Clone, Copy, Vertex)]
#[repr(C)]
pub struct SceneVertex {
    /// Clip-space position.
    pub position: [f32; 2],
    /// Linear color.
    pub color: [f32; 3],
}

/// The triangle the G-buffer pass draws.
pub const SCENE_TRIANGLE: [SceneVertex; 3] = [
    SceneVertex {
        position: [0.0, -0.8],
        color: [1.0, 0.0, 0.0],
    },
    SceneVertex {
        position: [-0.8, 0.8],
        color: [0.0, 1.0, 0.0],
    },
    SceneVertex {
        position: [0.8, 0.8],
        color: [0.0, 0.0, 1.0],
    },
];

/// Formats of the deferred frame.
pub const ALBEDO: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// Normal and HDR targets.
pub const HDR: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// Pipelines, sampler and mesh of the deferred frame: made once, used by
/// every frame.
#[derive(Debug)]
pub struct Deferred {
    gbuffer: GraphicsPipeline,
    lighting: GraphicsPipeline,
    tonemap: GraphicsPipeline,
    sampler: Sampler,
    vertices: Buffer,
}

impl Deferred {
    /// Builds the three pipelines (formats from the attachments they draw
    /// to) and uploads the triangle.
    pub fn new(ctx: &Context) -> Result<Self> {
        use lanterna_shaders as s;
        let gvs = ShaderModule::new(ctx, "gbuffer.vert", s::GBUFFER_VERT)?;
        let gfs = ShaderModule::new(ctx, "gbuffer.frag", s::GBUFFER_FRAG)?;
        let fvs = ShaderModule::new(ctx, "fullscreen.vert", s::FULLSCREEN_VERT)?;
        let lfs = ShaderModule::new(ctx, "deferred_lighting.frag", s::DEFERRED_LIGHTING_FRAG)?;
        let tfs = ShaderModule::new(ctx, "tonemap.frag", s::TONEMAP_FRAG)?;
        let gbuffer = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("gbuffer", &gvs, &gfs)
                .vertex::<SceneVertex>()
                .color(ALBEDO)
                .color(HDR)
                .depth(vk::Format::D32_SFLOAT),
        )?;
        let lighting = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("lighting", &fvs, &lfs)
                .topology(Topology::TRIANGLE_LIST)
                .color(HDR),
        )?;
        let tonemap = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("tonemap", &fvs, &tfs).color(ALBEDO),
        )?;
        Ok(Deferred {
            gbuffer,
            lighting,
            tonemap,
            sampler: Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?,
            vertices: ctx.upload_vertices("scene triangle", &SCENE_TRIANGLE)?,
        })
    }

    /// Declares one frame at `width`×`height`; returns the graph and its
    /// read-back output.
    pub fn frame<'a>(
        &'a self,
        ctx: &'a Context,
        width: u32,
        height: u32,
    ) -> (RenderGraph<'a>, ImageHandle) {
        let mut g = RenderGraph::new();
        let ldr = self.declare(ctx, &mut g, width, height);
        g.output(ldr, Output::Readback);
        (g, ldr)
    }

    /// Declares the frame's passes into `g`; returns the tonemapped
    /// `R8G8B8A8_UNORM` image, for the caller to read back, present or use.
    pub fn declare<'a>(
        &'a self,
        ctx: &'a Context,
        g: &mut RenderGraph<'a>,
        width: u32,
        height: u32,
    ) -> ImageHandle {
        let albedo = g.image("albedo", ImageInfo::new_2d(ALBEDO, width, height));
        let normal = g.image("normal", ImageInfo::new_2d(HDR, width, height));
        let depth = g.image(
            "depth",
            ImageInfo::new_2d(vk::Format::D32_SFLOAT, width, height),
        );
        let hdr = g.image("hdr", ImageInfo::new_2d(HDR, width, height));
        let ldr = g.image("ldr", ImageInfo::new_2d(ALBEDO, width, height));
        g.add_pass("gbuffer")
            .write_color(albedo, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .write_color(normal, LoadOp::Clear([0.5, 0.5, 1.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0))
            .record(move |cx| {
                let r = cx.rendering()?;
                r.bind_pipeline(&self.gbuffer)?;
                r.bind_vertex_buffer(0, &self.vertices);
                r.draw(3, 1)
            });
        g.add_pass("lighting")
            .read(albedo)
            .read(normal)
            .write_color(hdr, LoadOp::DontCare)
            .record(move |cx| {
                let set = self
                    .lighting
                    .descriptor_set(ctx, 0)
                    .image("albedo", cx.image(albedo)?)?
                    .image("normal", cx.image(normal)?)?
                    .sampler("nearest", &self.sampler)?
                    .build()?;
                let set = cx.retain(set);
                let r = cx.rendering()?;
                r.bind_pipeline(&self.lighting)?;
                r.bind_descriptor_set(&set)?;
                r.draw(3, 1)
            });
        g.add_pass("tonemap")
            .read(hdr)
            .write_color(ldr, LoadOp::DontCare)
            .record(move |cx| {
                let set = self
                    .tonemap
                    .descriptor_set(ctx, 0)
                    .image("hdr", cx.image(hdr)?)?
                    .sampler("nearest", &self.sampler)?
                    .build()?;
                let set = cx.retain(set);
                let r = cx.rendering()?;
                r.bind_pipeline(&self.tonemap)?;
                r.bind_descriptor_set(&set)?;
                r.draw(3, 1)
            });
        ldr
    }
}

/// The expected tonemapped color of a lit albedo `c`: Reinhard of `2c`.
pub fn expected_ldr(c: [f32; 3]) -> [f32; 3] {
    c.map(|v| 2.0 * v / (1.0 + 2.0 * v))
}

//! Graphs the GPU tests and the deferred sample share: a G-buffer →
//! lighting → tonemap → readback frame with simple shading.

use lanterna::graph::{DepthLoad, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::vertex::Vertex;
use lanterna::{
    vk, Buffer, Context, GraphicsPipeline, GraphicsPipelineDesc, Result, Sampler, SamplerDesc,
    ShaderModule, Topology,
};
use lanterna_shaders::{compile_glsl, ShaderStage};

/// A fullscreen triangle from `gl_VertexIndex` alone, with `uv` 0..1.
pub const FULLSCREEN_VS: &str = "#version 450
layout(location = 0) out vec2 uv;
void main() {
    uint i = gl_VertexIndex;
    vec2 p = vec2(float((i << 1u) & 2u), float(i & 2u));
    uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}";

const GBUFFER_VS: &str = "#version 450
layout(location = 0) in vec2 inPosition;
layout(location = 1) in vec3 inColor;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition, 0.5, 1.0); color = inColor; }";

const GBUFFER_FS: &str = "#version 450
layout(location = 0) in vec3 color;
layout(location = 0) out vec4 albedo;
layout(location = 1) out vec4 normal;
void main() { albedo = vec4(color, 1.0); normal = vec4(0.5, 0.5, 1.0, 1.0); }";

const LIGHTING_FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 hdr;
layout(set = 0, binding = 0) uniform texture2D albedo;
layout(set = 0, binding = 1) uniform texture2D normal;
layout(set = 0, binding = 2) uniform sampler nearest;
void main() {
    vec3 n = texture(sampler2D(normal, nearest), uv).xyz * 2.0 - 1.0;
    vec3 a = texture(sampler2D(albedo, nearest), uv).rgb;
    hdr = vec4(a * 2.0 * max(dot(n, vec3(0.0, 0.0, 1.0)), 0.0), 1.0);
}";

const TONEMAP_FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 ldr;
layout(set = 0, binding = 0) uniform texture2D hdr;
layout(set = 0, binding = 1) uniform sampler nearest;
void main() { vec3 c = texture(sampler2D(hdr, nearest), uv).rgb; ldr = vec4(c / (1.0 + c), 1.0); }";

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
pub struct Deferred {
    gbuffer: GraphicsPipeline,
    lighting: GraphicsPipeline,
    tonemap: GraphicsPipeline,
    sampler: Sampler,
    vertices: Buffer,
}

fn module(ctx: &Context, name: &str, stage: ShaderStage, source: &str) -> Result<ShaderModule> {
    let words = compile_glsl(source, stage, name).map_err(|e| lanterna::Error::InvalidInput {
        what: name.to_string(),
        why: e.to_string(),
    })?;
    ShaderModule::new(ctx, name, &words)
}

impl Deferred {
    /// Builds the three pipelines (formats from the attachments they draw
    /// to) and uploads the triangle.
    pub fn new(ctx: &Context) -> Result<Self> {
        let gvs = module(ctx, "gbuffer.vert", ShaderStage::Vertex, GBUFFER_VS)?;
        let gfs = module(ctx, "gbuffer.frag", ShaderStage::Fragment, GBUFFER_FS)?;
        let fvs = module(ctx, "fullscreen.vert", ShaderStage::Vertex, FULLSCREEN_VS)?;
        let lfs = module(ctx, "lighting.frag", ShaderStage::Fragment, LIGHTING_FS)?;
        let tfs = module(ctx, "tonemap.frag", ShaderStage::Fragment, TONEMAP_FS)?;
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
        g.output(ldr, Output::Readback);
        (g, ldr)
    }
}

/// The expected tonemapped color of a lit albedo `c`: Reinhard of `2c`.
pub fn expected_ldr(c: [f32; 3]) -> [f32; 3] {
    c.map(|v| 2.0 * v / (1.0 + 2.0 * v))
}

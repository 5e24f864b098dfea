//! Resources bound by name (or set and binding) through descriptor sets
//! checked against the reflected layout: a uniform block and a texture
//! drawn on lavapipe, and every binding error.

use lanterna::vertex::vertex_bytes;
use lanterna::{
    vk, Buffer, BufferDesc, Context, GraphicsPipeline, GraphicsPipelineDesc, MemoryLocation,
    RenderTarget, Sampler, SamplerDesc, ShaderModule, Topology, COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_shaders::{compile_glsl, ShaderStage};
use lanterna_tests::{assert_pixels, save_for_inspection, with_context, Tolerance};

const W: u32 = 64;
const H: u32 = 64;

const VS: &str = "#version 450
layout(location = 0) in vec2 inPosition;
layout(location = 0) out vec2 uv;
layout(set = 0, binding = 0) uniform Transform { vec2 scale; vec2 offset; vec4 tint; } transform;
void main() {
    gl_Position = vec4(inPosition * transform.scale + transform.offset, 0.0, 1.0);
    uv = inPosition * 0.5 + 0.5;
}";

const FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 outColor;
layout(set = 0, binding = 0) uniform Transform { vec2 scale; vec2 offset; vec4 tint; } transform;
layout(set = 0, binding = 1) uniform texture2D checker;
layout(set = 0, binding = 2) uniform sampler nearest;
void main() { outColor = texture(sampler2D(checker, nearest), uv) * transform.tint; }";

const TEXELS: [[u8; 4]; 4] = [
    [255, 0, 0, 255],
    [0, 255, 0, 255],
    [0, 0, 255, 255],
    [255, 255, 255, 255],
];

fn pipeline(ctx: &Context) -> lanterna::Result<GraphicsPipeline> {
    let vs = ShaderModule::new(
        ctx,
        "tex.vert",
        &compile_glsl(VS, ShaderStage::Vertex, "tex.vert").unwrap(),
    )?;
    let fs = ShaderModule::new(
        ctx,
        "tex.frag",
        &compile_glsl(FS, ShaderStage::Fragment, "tex.frag").unwrap(),
    )?;
    GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc::new("textured", &vs, &fs)
            .topology(Topology::TRIANGLE_STRIP)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT),
    )
}

fn uniforms(ctx: &Context) -> lanterna::Result<Buffer> {
    let mut ubo = Buffer::new(
        ctx,
        &BufferDesc {
            name: "transform",
            size: 32,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    let values = [0.5f32, 0.5, 0.0, 0.0, 1.0, 1.0, 1.0, 0.5];
    ubo.write(
        0,
        &values
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<_>>(),
    )?;
    Ok(ubo)
}

fn checker(ctx: &Context) -> lanterna::Result<lanterna::Image> {
    let img = image::RgbaImage::from_fn(2, 2, |x, y| image::Rgba(TEXELS[(y * 2 + x) as usize]));
    ctx.upload_rgba8("checker", &img)
}

#[test]
fn a_uniform_block_and_a_texture_bound_by_name() {
    let image = with_context(|ctx| {
        let pipeline = pipeline(ctx)?;
        let ubo = uniforms(ctx)?;
        let texture = checker(ctx)?;
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let set = pipeline
            .descriptor_set(ctx, 0)
            .buffer("transform", &ubo)?
            .image("checker", &texture)?
            .sampler((0, 2), &sampler)?
            .build()?;
        let quad: [[f32; 2]; 4] = [[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]];
        let vb = ctx.upload_buffer(
            "quad",
            &vertex_bytes(&quad),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let mut target = RenderTarget::new(ctx, W, H)?;
        target.render(ctx, [0.0, 0.0, 0.0, 1.0], |r| {
            r.bind_pipeline(&pipeline)?;
            r.bind_descriptor_set(&set)?;
            r.bind_vertex_buffer(0, &vb);
            r.draw(4, 1)
        })?;
        target.read_color(ctx)
    });
    save_for_inspection("textured-quad", &image);
    assert_pixels(
        &image,
        |x, y| {
            // The quad covers the middle half; uv runs 0..1 across it.
            let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
            let (lo, hi) = (W as f32 / 4.0, W as f32 * 3.0 / 4.0);
            let near = |v: f32, e: f32| (v - e).abs() < 1.5;
            if [lo, hi, W as f32 / 2.0]
                .iter()
                .any(|&e| near(px, e) || near(py, e))
            {
                return None;
            }
            if px < lo || px > hi || py < lo || py > hi {
                return Some([0, 0, 0, 255]);
            }
            let (u, v) = ((px - lo) / (hi - lo), (py - lo) / (hi - lo));
            let t = TEXELS[((v * 2.0) as usize) * 2 + (u * 2.0) as usize];
            Some([t[0], t[1], t[2], 128]) // tint alpha 0.5
        },
        Tolerance::channel(1),
    );
}

#[test]
fn binding_errors_name_the_slot() {
    with_context(|ctx| {
        let pipeline = pipeline(ctx)?;
        let ubo = uniforms(ctx)?;
        let texture = checker(ctx)?;
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;

        let err = pipeline
            .descriptor_set(ctx, 0)
            .buffer("missing", &ubo)
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("no shader of the pipeline declares 'missing'"),
            "{err}"
        );
        assert!(
            err.contains("transform (set 0 binding 0)")
                && err.contains("checker (set 0 binding 1)"),
            "{err}"
        );

        let err = pipeline
            .descriptor_set(ctx, 0)
            .buffer("checker", &ubo)
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("'checker' is a sampled_image in the shaders, but a buffer was given"),
            "{err}"
        );

        let err = pipeline
            .descriptor_set(ctx, 1)
            .buffer("transform", &ubo)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("'transform' is in set 0, not set 1"), "{err}");

        let err = pipeline
            .descriptor_set(ctx, 0)
            .buffer("transform", &ubo)?
            .build()
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("nothing was given for checker (binding 1, sampled_image), nearest (binding 2, sampler)"), "{err}");

        let small = Buffer::new(
            ctx,
            &BufferDesc {
                name: "small",
                size: 8,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        let err = pipeline
            .descriptor_set(ctx, 0)
            .buffer("transform", &small)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("holds 8 bytes, the block needs 32"), "{err}");

        let err = pipeline
            .descriptor_set(ctx, 0)
            .image("checker", &texture)?
            .image((0, 1), &texture)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("given twice"), "{err}");

        // A set written for one pipeline, bound with another layout.
        let set = pipeline
            .descriptor_set(ctx, 0)
            .buffer("transform", &ubo)?
            .image("checker", &texture)?
            .sampler((0, 2), &sampler)?
            .build()?;
        let plain_vs = ShaderModule::new(ctx, "p.vert", &compile_glsl("#version 450\nlayout(set = 0, binding = 0) uniform B { vec4 v; } b;\nvoid main() { gl_Position = b.v; }", ShaderStage::Vertex, "p.vert").unwrap())?;
        let plain_fs = ShaderModule::new(
            ctx,
            "p.frag",
            &compile_glsl(
                "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }",
                ShaderStage::Fragment,
                "p.frag",
            )
            .unwrap(),
        )?;
        let other = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("other", &plain_vs, &plain_fs)
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        let mut target = RenderTarget::new(ctx, 8, 8)?;
        let err = target
            .render(ctx, [0.0; 4], |r| {
                r.bind_pipeline(&other)?;
                r.bind_descriptor_set(&set)
            })
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("written for a pipeline whose set has other bindings"),
            "{err}"
        );
        Ok(())
    });
}

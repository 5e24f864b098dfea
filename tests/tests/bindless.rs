//! Bindless resources (issue 30) on shaders no one here wrote: Sascha
//! Willems' `descriptorindexing` sample (../shared/corpus), whose fragment
//! shader samples `textures[nonuniformEXT(inTexIndex)]`, a runtime-sized
//! array of combined image samplers beside a camera block in set 0.
//! Reflection sees the runtime array and the non-uniform index; the
//! pipeline gives the set the heap's update-after-bind layout; a
//! [`BindlessHeap`] holds four textures, bound once, and each quad shows
//! its own; a removed index is reused once its frames finished; and a
//! device without descriptor indexing gets the typed error.

use lanterna::glam::{Vec2, Vec3};
use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
use lanterna::{
    vk, BindlessHeap, Buffer, BufferDesc, Context, ContextDesc, Error, Feature, Indices,
    MemoryLocation, Mesh, Sampler, SamplerDesc, ShaderModule, Topology, Validation, Vertex,
};
use lanterna_tests::{save_for_inspection, try_with_context, try_with_desc};

const CORPUS: &str = "../../shared/corpus/spirv-sascha-willems/descriptorindexing";

fn corpus(file: &str) -> Vec<u32> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(CORPUS)
        .join(file);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    lanterna::reflect::words_from_bytes(&bytes, file).unwrap()
}

/// The corpus shader's vertex: position, uv, the texture's index.
#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct TexturedVertex {
    #[vertex(location = 0)]
    position: Vec3,
    #[vertex(location = 1)]
    uv: Vec2,
    #[vertex(location = 2)]
    texture: i32,
}

#[test]
fn reflection_sees_the_runtime_array_and_its_non_uniform_index() {
    let frag =
        lanterna::reflect::reflect_entry(&corpus("descriptorindexing.frag.spv"), "frag").unwrap();
    let textures = frag.descriptor("textures").expect("the textures array");
    assert_eq!(
        (textures.set, textures.binding, textures.count),
        (0, 1, 0),
        "{textures:?}"
    );
    assert!(textures.non_uniform, "nonuniformEXT(inTexIndex) not seen");
    // The same array indexed by a push constant (uniform): not flagged.
    let uniform = lanterna_tests::glslc::glslc(
        "#version 450
        #extension GL_EXT_nonuniform_qualifier : require
        layout(set = 0, binding = 1) uniform sampler2D textures[];
        layout(push_constant) uniform P { int i; } p;
        layout(location = 0) out vec4 c;
        void main() { c = texture(textures[p.i], vec2(0.5)); }",
        "frag",
    );
    let r = lanterna::reflect::reflect_entry(&uniform, "uniform.frag").unwrap();
    let d = r.descriptor("textures").unwrap();
    assert_eq!(d.count, 0);
    assert!(!d.non_uniform, "a uniform index flagged non-uniform");
}

/// Four quads, one a quadrant, each showing texture `i` of the heap.
fn quads(ctx: &Context) -> lanterna::Result<Mesh> {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for i in 0..4 {
        let (x, y) = (
            if i % 2 == 0 { -0.9 } else { 0.1 },
            if i < 2 { -0.9 } else { 0.1 },
        );
        let base = vertices.len() as u32;
        for (dx, dy) in [(0.0, 0.0), (0.8, 0.0), (0.8, 0.8), (0.0, 0.8)] {
            vertices.push(TexturedVertex {
                position: Vec3::new(x + dx, y + dy, 0.5),
                uv: Vec2::new(dx, dy),
                texture: i,
            });
        }
        indices.extend([0, 1, 2, 0, 2, 3].map(|k| base + k));
    }
    Mesh::new(
        ctx,
        "quads",
        &vertices,
        Some(&Indices::U32(indices)),
        Topology::TRIANGLE_LIST,
    )
}

const COLORS: [[u8; 4]; 5] = [
    [255, 0, 0, 255],
    [0, 255, 0, 255],
    [0, 0, 255, 255],
    [255, 255, 255, 255],
    [255, 0, 255, 255],
];

#[test]
fn a_heap_of_textures_bound_once_shows_each_quad_its_own() {
    let (first, second, reused) = try_with_context(Validation::Sync, |ctx| {
        let vs = ShaderModule::new(
            ctx,
            "descriptorindexing.vert.spv",
            &corpus("descriptorindexing.vert.spv"),
        )?;
        let fs = ShaderModule::new(
            ctx,
            "descriptorindexing.frag.spv",
            &corpus("descriptorindexing.frag.spv"),
        )?;
        let pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("descriptorindexing", &vs, &fs)
                .vertex::<TexturedVertex>()
                .color(vk::Format::R8G8B8A8_UNORM),
        )?;
        // The plain descriptor-set path refuses the heap's set, saying so.
        let one = ctx.upload_rgba8("x", &image::RgbaImage::new(1, 1))?;
        let refused = pipeline.descriptor_set(ctx, 0).image("textures", &one);
        let refused = refused.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(refused.contains("BindlessHeap"), "{refused}");
        let textures = lanterna_tests::textures::solid_textures(ctx, &COLORS)?;
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let mut matrices = Buffer::new(
            ctx,
            &BufferDesc {
                name: "matrices",
                size: 192,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        let identity = lanterna::glam::Mat4::IDENTITY.to_cols_array();
        for k in 0..3 {
            matrices.write(k * 64, bytemuck::cast_slice(&identity))?;
        }
        let mesh = quads(ctx)?;
        let mut heap = BindlessHeap::new(ctx, &pipeline, 0)?;
        heap.buffer("matrices", &matrices)?;
        let mut indices = Vec::new();
        for t in &textures[..4] {
            indices.push(heap.add_texture("textures", t, &sampler)?);
        }
        assert_eq!(
            indices.iter().map(|i| i.get()).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
        let mut runner = GraphRunner::new(ctx)?;
        let draw = |runner: &mut GraphRunner,
                    heap: &BindlessHeap<'_>|
         -> lanterna::Result<image::RgbaImage> {
            let mut g = RenderGraph::new();
            let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 32, 32));
            let (pipeline, mesh) = (&pipeline, &mesh);
            g.add_pass("quads")
                .write_color(out, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                .record(move |cx| {
                    let r = cx.rendering()?;
                    r.bind_pipeline(pipeline)?;
                    r.bind_descriptor_set(heap)?;
                    r.draw_mesh(mesh)
                });
            g.output(out, Output::Readback);
            runner.run(g)?.rgba8(out)
        };
        let first = draw(&mut runner, &heap)?;
        // Texture 1 removed; its index is reused (the frame that read it
        // has finished) by a fifth texture, which quad 1 then shows. The
        // readback's fence may signal before the frame's timeline value
        // is seen (lavapipe signals them one after the other): wait for it.
        runner.wait_idle()?;
        heap.remove(indices[1])?;
        assert!(heap.remove(indices[1]).is_err(), "removed twice");
        let fifth = heap.add_texture("textures", &textures[4], &sampler)?;
        let second = draw(&mut runner, &heap)?;
        assert_eq!(heap.live("textures"), 4);
        // Declared draws: the pass binds the heap once (bind_set); without
        // it, the draw's error says so.
        let declared =
            |bind: bool, runner: &mut GraphRunner| -> lanterna::Result<image::RgbaImage> {
                let mut g = RenderGraph::new();
                let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 32, 32));
                let mut pass = g
                    .add_pass("declared")
                    .write_color(out, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]));
                if bind {
                    pass = pass.bind_set(&heap);
                }
                let _ = pass.draw(lanterna::graph::Draw::new(&vs, &fs, &mesh));
                g.output(out, Output::Readback);
                runner.run(g)?.rgba8(out)
            };
        let via_pass = declared(true, &mut runner)?;
        assert!(via_pass == second, "the declared draw drew another picture");
        let unbound = declared(false, &mut runner).unwrap_err().to_string();
        assert!(unbound.contains("bind_set"), "{unbound}");
        Ok((first, second, fifth.get()))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("bindless-quads", &first);
    let at = |img: &image::RgbaImage, x, y| img.get_pixel(x, y).0;
    // Vulkan's y points down: quad 0 (y from -0.9) is at the top.
    let centres = [(8, 8), (24, 8), (8, 24), (24, 24)];
    for (k, &(x, y)) in centres.iter().enumerate() {
        assert_eq!(at(&first, x, y), COLORS[k], "quad {k}");
    }
    assert_eq!(reused, 1, "the removed index was not reused");
    assert_eq!(
        at(&second, 24, 8),
        COLORS[4],
        "quad 1 shows the fifth texture"
    );
    assert_eq!(at(&second, 8, 8), COLORS[0]);
    assert_eq!(at(&first, 16, 16), [0, 0, 0, 255], "between the quads");
}

#[test]
fn without_descriptor_indexing_a_bindless_pipeline_is_a_typed_error() {
    let desc = ContextDesc::default()
        .validation(Validation::On)
        .act_as_if_absent(Feature::DescriptorIndexing);
    let err = try_with_desc(desc, |ctx| {
        let fs = ShaderModule::new(
            ctx,
            "descriptorindexing.frag.spv",
            &corpus("descriptorindexing.frag.spv"),
        );
        let vs = ShaderModule::new(
            ctx,
            "descriptorindexing.vert.spv",
            &corpus("descriptorindexing.vert.spv"),
        )?;
        let made = fs.and_then(|fs| {
            GraphicsPipeline::new(
                ctx,
                &GraphicsPipelineDesc::new("descriptorindexing", &vs, &fs)
                    .vertex::<TexturedVertex>()
                    .color(vk::Format::R8G8B8A8_UNORM),
            )
        });
        Ok(made.err())
    })
    .unwrap_or_else(|e| panic!("{e}"))
    .expect("the pipeline was made without descriptor indexing");
    assert!(
        matches!(
            err,
            Error::ShaderNeedsFeature { .. } | Error::MissingFeatures { .. }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("descriptor-indexing"), "{err}");
}

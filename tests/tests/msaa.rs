//! MSAA on the graph: a pass renders into a 4-sample transient colour
//! image (and a 4-sample depth buffer) and resolves it into a one-sample
//! image when it ends (`PassBuilder::write_color_resolved`), under
//! synchronization validation. A white triangle's slanted edge then holds
//! pixels between black and white, the fraction of their samples it
//! covers, where one sample a pixel gives black or white alone; the inside
//! stays exactly white.

use lanterna::graph::{DepthLoad, Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, Mesh, ShaderModule, Topology, Validation};
use lanterna_shaders::{compile_glsl, ShaderStage};
use lanterna_tests::try_with_context;

const SIZE: u32 = 32;

/// A triangle from gl_VertexIndex: its long edge runs diagonally across
/// the image, so it cuts pixels at every fraction.
const VS: &str = "#version 450
void main() {
    vec2 p[3] = vec2[](vec2(-0.9, -0.9), vec2(0.9, -0.7), vec2(-0.7, 0.9));
    gl_Position = vec4(p[gl_VertexIndex], 0.5, 1.0);
}";
const FS: &str = "#version 450
layout(location = 0) out vec4 color;
void main() { color = vec4(1.0); }";

fn render(samples: u32) -> image::RgbaImage {
    try_with_context(Validation::Sync, |ctx| {
        let vs = ShaderModule::new(
            ctx,
            "t.vert",
            &compile_glsl(VS, ShaderStage::Vertex, "t.vert")?,
        )?;
        let fs = ShaderModule::new(
            ctx,
            "t.frag",
            &compile_glsl(FS, ShaderStage::Fragment, "t.frag")?,
        )?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let out = g.image(
            "out",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE),
        );
        let depth_info =
            ImageInfo::new_2d(vk::Format::D32_SFLOAT, SIZE, SIZE).with_samples(samples);
        let depth = g.image("depth", depth_info);
        let pass = if samples > 1 {
            let ms = g.image(
                "out msaa",
                ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE).with_samples(samples),
            );
            g.add_pass("triangle").write_color_resolved(
                ms,
                LoadOp::Clear([0.0, 0.0, 0.0, 1.0]),
                out,
            )
        } else {
            g.add_pass("triangle")
                .write_color(out, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
        };
        pass.depth(depth, DepthLoad::Clear(1.0))
            .draw(Draw::new(&vs, &fs, &mesh).cull(vk::CullModeFlags::NONE));
        g.output(out, Output::Readback);
        runner.run(g)?.rgba8(out)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_resolved_four_sample_pass_smooths_the_edges_of_a_triangle() {
    let single = render(1);
    let multi = render(4);
    let partial =
        |img: &image::RgbaImage| img.pixels().filter(|p| p.0[0] > 0 && p.0[0] < 255).count();
    let levels = |img: &image::RgbaImage| {
        let mut seen: Vec<u8> = img.pixels().map(|p| p.0[0]).collect();
        seen.sort_unstable();
        seen.dedup();
        seen
    };
    assert_eq!(partial(&single), 0, "one sample: black or white");
    assert!(
        partial(&multi) > 20,
        "four samples: {} edge pixels",
        partial(&multi)
    );
    // Coverage in quarters (lavapipe's standard 4-sample pattern, resolved
    // by averaging): 0, 64, 128, 191, 255 and nothing else.
    for v in levels(&multi) {
        assert!(
            [0u8, 63, 64, 127, 128, 191, 192, 255].contains(&v),
            "a resolved value that is no quarter: {v}"
        );
    }
    // The middle of the triangle is white in both, a corner outside black.
    for img in [&single, &multi] {
        assert_eq!(img.get_pixel(8, 20).0[0], 255);
        assert_eq!(img.get_pixel(SIZE - 2, 1).0[0], 0);
    }
}

#[test]
fn a_sample_count_the_device_does_not_render_is_a_typed_error_before_any_image() {
    try_with_context(Validation::Sync, |ctx| {
        // Not a power of two: refused as declared.
        let mut g = RenderGraph::new();
        let out = g.image(
            "odd",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE).with_samples(3),
        );
        g.add_pass("clear")
            .write_color(out, LoadOp::Clear([0.0; 4]));
        g.output(out, Output::Export(None));
        let e = GraphRunner::new(ctx)?.run(g).unwrap_err().to_string();
        assert!(e.contains("image 'odd' has 3 samples"), "{e}");
        // More samples than the device renders colour with: named, with the
        // counts it does (lavapipe: 1 and 4).
        let counts = ctx.device_info().limits.framebuffer_color_sample_counts;
        let unsupported = [64u32, 32, 16, 8, 2]
            .into_iter()
            .find(|&n| !counts.contains(vk::SampleCountFlags::from_raw(n)))
            .expect("a device without some sample count");
        let mut g = RenderGraph::new();
        let out = g.image(
            "out",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE),
        );
        let ms = g.image(
            "too many",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE).with_samples(unsupported),
        );
        g.add_pass("clear")
            .write_color_resolved(ms, LoadOp::Clear([0.0; 4]), out);
        g.output(out, Output::Export(None));
        let e = GraphRunner::new(ctx)?.run(g).unwrap_err();
        match e {
            lanterna::Error::Graph(ref g) => match **g {
                lanterna::GraphError::UnsupportedSamples {
                    ref image,
                    samples,
                    ref supported,
                    ..
                } => {
                    assert_eq!((image.as_str(), samples), ("too many", unsupported));
                    assert!(supported.contains(&1), "{supported:?}");
                }
                ref other => panic!("{other}"),
            },
            other => panic!("{other}"),
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

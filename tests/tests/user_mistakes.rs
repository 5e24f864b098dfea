//! The mistakes an outside application made that the library let through
//! (issue 33), each now a typed error naming both sides: a push-constant
//! block given fewer bytes than it declares (a draw's and a dispatch's), a
//! multisampled colour attachment beside a single-sampled depth, an image
//! of another format bound where the shader declares a storage format, and
//! a history pair's current image read before this frame wrote it.

use lanterna::graph::{
    Access, DepthLoad, Dispatch, Draw, HistoryInit, ImageInfo, LoadOp, Output, RenderGraph,
    ShaderUse,
};
use lanterna::{vk, ComputePipeline, GraphError, Mesh, ShaderModule, Stage, Topology, Validation};
use lanterna_tests::try_with_context;

const PUSHED_VERT: &str = "#version 450
layout(push_constant) uniform Push { vec4 a; vec4 b; vec4 c; vec4 d; } p;
void main() {
    vec2 uv = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0) + p.a * 0.0;
}";

const PUSHED_FRAG: &str = "#version 450
layout(push_constant) uniform Push { vec4 a; vec4 b; vec4 c; vec4 d; } p;
layout(location = 0) out vec4 colour;
void main() { colour = p.b + p.c + p.d; }";

const PUSHED_COMP: &str = "#version 450
layout(local_size_x = 1) in;
layout(push_constant) uniform Push { vec4 a; vec4 b; vec4 c; vec4 d; } p;
layout(std430, binding = 0) buffer Out { vec4 v; } o;
void main() { o.v = p.a + p.d; }";

const RGBA8_COMP: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D picture;
void main() { imageStore(picture, ivec2(gl_GlobalInvocationID.xy), vec4(1.0)); }";

fn message(e: lanterna::Error) -> String {
    e.to_string()
}

#[test]
fn a_push_constant_block_given_fewer_bytes_than_it_declares_is_refused() {
    try_with_context(Validation::Sync, |ctx| {
        let vs = ShaderModule::from_glsl(ctx, PUSHED_VERT, Stage::Vertex, "pushed.vert")?;
        let fs = ShaderModule::from_glsl(ctx, PUSHED_FRAG, Stage::Fragment, "pushed.frag")?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = lanterna::GraphRunner::new(ctx)?;
        for bytes in [48usize, 64] {
            let mut g = RenderGraph::new();
            let target = g.image(
                "target",
                ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8),
            );
            g.add_pass("pushed")
                .write_color(target, LoadOp::Clear([0.0; 4]))
                .draw(Draw::new(&vs, &fs, &mesh).push_constants(&vec![0u8; bytes]));
            g.output(target, Output::Readback);
            let run = runner.run(g).map(|_| ());
            if bytes == 64 {
                run?;
            } else {
                let e = message(run.unwrap_err());
                assert!(
                    e.contains("48 bytes") && e.contains("'pushed'") && e.contains("all 64 bytes"),
                    "{e}"
                );
            }
        }
        let comp = ShaderModule::from_glsl(ctx, PUSHED_COMP, Stage::Compute, "pushed.comp")?;
        let pipeline = ComputePipeline::new(ctx, "pushed", &comp)?;
        let mut g = RenderGraph::new();
        let out = g.buffer("out", 16);
        g.add_compute_pass("pushed dispatch").dispatch(
            Dispatch::new(&pipeline)
                .storage_buffer("o", out)
                .push_constants(&[0u8; 48]),
        );
        g.output(out, Output::Readback);
        let e = message(runner.run(g).map(|_| ()).unwrap_err());
        assert!(
            e.contains("48 bytes") && e.contains("'pushed dispatch'") && e.contains("'pushed'"),
            "{e}"
        );
        runner.wait_idle()?;
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_multisampled_colour_beside_a_single_sampled_depth_is_refused_naming_both() {
    let mut g = RenderGraph::new();
    let colour = g.image(
        "colour",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8).with_samples(4),
    );
    let resolved = g.image(
        "resolved",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8),
    );
    let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, 8, 8));
    g.add_pass("scene")
        .write_color_resolved(colour, LoadOp::Clear([0.0; 4]), resolved)
        .depth(depth, DepthLoad::Clear(1.0));
    g.output(resolved, Output::Readback);
    match g.compile().map(|_| ()).unwrap_err() {
        lanterna::Error::Graph(e) => match *e {
            GraphError::SampleCountMismatch {
                pass,
                first,
                first_samples,
                second,
                second_samples,
            } => {
                assert_eq!(
                    (pass.as_str(), first.as_str(), first_samples),
                    ("scene", "colour", 4)
                );
                assert_eq!((second.as_str(), second_samples), ("depth", 1));
            }
            other => panic!("{other}"),
        },
        other => panic!("{other}"),
    }
    // The same depth with four samples is accepted.
    let mut g = RenderGraph::new();
    let colour = g.image(
        "colour",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8).with_samples(4),
    );
    let resolved = g.image(
        "resolved",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8),
    );
    let depth = g.image(
        "depth",
        ImageInfo::new_2d(vk::Format::D32_SFLOAT, 8, 8).with_samples(4),
    );
    g.add_pass("scene")
        .write_color_resolved(colour, LoadOp::Clear([0.0; 4]), resolved)
        .depth(depth, DepthLoad::Clear(1.0));
    g.output(resolved, Output::Readback);
    g.compile().unwrap();
}

#[test]
fn an_image_of_another_format_than_the_shader_declares_is_refused() {
    try_with_context(Validation::Sync, |ctx| {
        let comp = ShaderModule::from_glsl(ctx, RGBA8_COMP, Stage::Compute, "rgba8.comp")?;
        let pipeline = ComputePipeline::new(ctx, "rgba8 fill", &comp)?;
        let mut runner = lanterna::GraphRunner::new(ctx)?;
        for format in [vk::Format::R16G16B16A16_SFLOAT, vk::Format::R8G8B8A8_UNORM] {
            let mut g = RenderGraph::new();
            let picture = g.image("picture", ImageInfo::new_2d(format, 8, 8));
            g.add_compute_pass("fill").dispatch(
                Dispatch::new(&pipeline)
                    .storage_image("picture", picture)
                    .groups_for(8, 8),
            );
            g.output(picture, Output::Readback);
            let run = runner.run(g).map(|_| ());
            if format == vk::Format::R8G8B8A8_UNORM {
                run?;
            } else {
                let e = message(run.unwrap_err());
                assert!(
                    e.contains("R8G8B8A8_UNORM")
                        && e.contains("R16G16B16A16_SFLOAT")
                        && e.contains("'picture'")
                        && e.contains("'rgba8 fill'"),
                    "{e}"
                );
            }
        }
        runner.wait_idle()?;
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn reading_a_history_pairs_current_image_before_writing_it_suggests_previous() {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, 8, 8);
    let ema = g.history_image("ema", info, HistoryInit::Clear([0.0; 4]));
    g.add_compute_pass("blend").access(
        ema.current,
        Access::StorageReadWrite(ShaderUse::Compute),
        None,
    );
    let out = g.image("out", info);
    g.add_compute_pass("copy")
        .access(ema.current, Access::StorageRead(ShaderUse::Compute), None)
        .access(out, Access::StorageWrite(ShaderUse::Compute), None);
    g.output(out, Output::Readback);
    let e = g.compile().map(|_| ()).unwrap_err();
    let text = e.to_string();
    match e {
        lanterna::Error::Graph(e) => match *e {
            GraphError::HistoryCurrentRead {
                pass,
                resource,
                previous,
            } => {
                assert_eq!(
                    (pass.as_str(), resource.as_str(), previous.as_str()),
                    ("blend", "ema", "ema (previous)")
                );
            }
            other => panic!("{other}"),
        },
        other => panic!("{other}"),
    }
    assert!(text.contains("`previous`"), "{text}");
}

//! Render graphs executed on lavapipe under synchronization validation,
//! read back and checked against CPU expectations.

use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{
    vk, ComputePipeline, GraphicsPipeline, GraphicsPipelineDesc, Sampler, SamplerDesc,
    ShaderModule, Validation,
};
use lanterna_passes::deferred::{expected_ldr, Deferred, SCENE_TRIANGLE};

const FULLSCREEN_VS: &str = include_str!("../../shaders/glsl/fullscreen.vert");
use lanterna_tests::raster::{classify, unorm};
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    // Always synchronization validation for graph tests.
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn gbuffer_lighting_tonemap_readback_runs_clean_and_matches_the_cpu() {
    let (w, h) = (64, 64);
    let image = sync(|ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let (graph, ldr) = deferred.frame(ctx, w, h);
        let frame = runner.run(graph)?;
        frame.rgba8(ldr)
    });
    save_for_inspection("graph-deferred", &image);
    let tri = SCENE_TRIANGLE.map(|v| v.position);
    assert_pixels(
        &image,
        |x, y| {
            classify(tri, w, h, x, y, 1.5).map(|inside| match inside {
                Some(bary) => {
                    let mut c = [0.0f32; 3];
                    for (b, v) in bary.iter().zip(&SCENE_TRIANGLE) {
                        for (o, k) in c.iter_mut().zip(v.color) {
                            *o += b * k;
                        }
                    }
                    // The G-buffer stores albedo as UNORM8: quantize first.
                    let c = c.map(|v| unorm(v) as f32 / 255.0);
                    let l = expected_ldr(c);
                    [unorm(l[0]), unorm(l[1]), unorm(l[2]), 255]
                }
                None => [0, 0, 0, 255],
            })
        },
        Tolerance::channel(2),
    );
}

#[test]
fn a_graph_rebuilt_each_frame_reuses_its_plan_and_frames_overlap() {
    sync(|ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::with_frames(ctx, 2)?;
        let mut last = None;
        for i in 0..6 {
            let (mut graph, ldr) = deferred.frame(ctx, 32, 32);
            if i < 5 {
                // No readback: the frame stays in flight while the next is
                // recorded (two slots).
                graph.output(ldr, Output::Export(None));
            }
            let plan = runner.plan(&mut graph)?;
            assert!(plan.memory.aliased_bytes < plan.memory.unaliased_bytes);
            let out = runner.run(graph)?;
            if i == 5 {
                last = Some(out.rgba8(ldr)?);
            }
        }
        // Five frames of one shape, one of another (readback): two compiles.
        let (hits, misses) = runner.plan_cache_stats();
        assert_eq!(misses, 2, "hits {hits}");
        assert_eq!(runner.frames(), 6);
        let img = last.expect("the last frame read back");
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0, 255]);
        assert_ne!(img.get_pixel(16, 20).0, [0, 0, 0, 255]);
        Ok(())
    });
}

const COMPUTE_CS: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D field;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    imageStore(field, p, vec4(float(p.x) / 32.0, float(p.y) / 32.0, 0.25, 1.0));
}";

const SAMPLE_FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform texture2D field;
layout(set = 0, binding = 1) uniform sampler nearest;
void main() { color = texture(sampler2D(field, nearest), uv); }";

#[test]
fn compute_writes_a_storage_image_that_a_fragment_pass_samples() {
    let image = sync(|ctx| {
        let cs = ShaderModule::from_glsl(ctx, COMPUTE_CS, lanterna::Stage::Compute, "field.comp")?;
        let compute = ComputePipeline::new(ctx, "field", &cs)?;
        let vs = ShaderModule::from_glsl(
            ctx,
            FULLSCREEN_VS,
            lanterna::Stage::Vertex,
            "fullscreen.vert",
        )?;
        let fs = ShaderModule::from_glsl(ctx, SAMPLE_FS, lanterna::Stage::Fragment, "sample.frag")?;
        let show = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("show", &vs, &fs).color(vk::Format::R8G8B8A8_UNORM),
        )?;
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let field = g.image(
            "field",
            ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, 32, 32),
        );
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 32, 32));
        let (compute, show, sampler) = (&compute, &show, &sampler);
        g.add_compute_pass("simulate")
            .storage_write(field)
            .record(move |cx| {
                let set = compute
                    .descriptor_set(ctx, 0)
                    .image("field", cx.image(field)?)?
                    .build()?;
                let set = cx.retain(set);
                let mut c = cx.commands()?.compute(compute);
                c.bind_descriptor_set(&set)?;
                c.dispatch(4, 4, 1);
                Ok(())
            });
        g.add_pass("shade")
            .read(field)
            .write_color(out, LoadOp::DontCare)
            .record(move |cx| {
                let set = show
                    .descriptor_set(ctx, 0)
                    .image("field", cx.image(field)?)?
                    .sampler("nearest", sampler)?
                    .build()?;
                let set = cx.retain(set);
                let r = cx.rendering()?;
                r.bind_pipeline(show)?;
                r.bind_descriptor_set(&set)?;
                r.draw(3, 1)
            });
        g.output(out, Output::Readback);
        runner.run(g)?.rgba8(out)
    });
    save_for_inspection("graph-compute", &image);
    assert_pixels(
        &image,
        |x, y| {
            Some([
                unorm(x as f32 / 32.0),
                unorm(y as f32 / 32.0),
                unorm(0.25),
                255,
            ])
        },
        Tolerance::channel(1),
    );
}

const DOWN_FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform texture2D previous;
layout(set = 0, binding = 1) uniform sampler linear;
void main() { color = texture(sampler2D(previous, linear), uv) * vec4(0.5, 1.0, 1.0, 1.0); }";

#[test]
fn a_mip_chain_where_each_pass_reads_level_k_and_writes_level_k_plus_1() {
    let image = sync(|ctx| {
        let vs = ShaderModule::from_glsl(
            ctx,
            FULLSCREEN_VS,
            lanterna::Stage::Vertex,
            "fullscreen.vert",
        )?;
        let down_fs =
            ShaderModule::from_glsl(ctx, DOWN_FS, lanterna::Stage::Fragment, "down.frag")?;
        let fmt = vk::Format::R8G8B8A8_UNORM;
        let down = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("down", &vs, &down_fs).color(fmt),
        )?;
        let sampler = Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let pyramid = g.image("pyramid", ImageInfo::new_2d(fmt, 32, 32).mips(4));
        let out = g.image("top", ImageInfo::new_2d(fmt, 4, 4));
        let (down, sampler) = (&down, &sampler);
        g.add_pass("level0")
            .write_color_mip(pyramid, 0, LoadOp::Clear([0.8, 0.6, 0.4, 1.0]));
        for k in 1..4u32 {
            g.add_pass(&format!("down{k}"))
                .read_mip(pyramid, k - 1)
                .write_color_mip(pyramid, k, LoadOp::DontCare)
                .record(move |cx| {
                    let set = down
                        .descriptor_set(ctx, 0)
                        .image_level("previous", cx.image(pyramid)?, k - 1)?
                        .sampler("linear", sampler)?
                        .build()?;
                    let set = cx.retain(set);
                    let r = cx.rendering()?;
                    r.bind_pipeline(down)?;
                    r.bind_descriptor_set(&set)?;
                    r.draw(3, 1)
                });
        }
        // Level 3 (4x4) copied out through one more pass.
        g.add_pass("show")
            .read_mip(pyramid, 3)
            .write_color(out, LoadOp::DontCare)
            .record(move |cx| {
                let set = down
                    .descriptor_set(ctx, 0)
                    .image_level("previous", cx.image(pyramid)?, 3)?
                    .sampler("linear", sampler)?
                    .build()?;
                let set = cx.retain(set);
                let r = cx.rendering()?;
                r.bind_pipeline(down)?;
                r.bind_descriptor_set(&set)?;
                r.draw(3, 1)
            });
        g.output(out, Output::Readback);
        runner.run(g)?.rgba8(out)
    });
    // Four halvings of red: 0.8 / 16 = 0.05; green and blue kept.
    assert_pixels(
        &image,
        |_, _| Some([unorm(0.05), unorm(0.6), unorm(0.4), 255]),
        Tolerance::channel(2),
    );
}

/// The check above can fail: the same deferred frame with the barrier
/// before the tonemap pass removed is a hazard that synchronization
/// validation reports.
#[test]
fn a_missing_barrier_is_caught_by_synchronization_validation() {
    let err = try_with_context(Validation::Sync, |ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let (graph, ldr) = deferred.frame(ctx, 32, 32);
        let out = runner.run_with_plan_edit(graph, |plan| {
            let tonemap = plan
                .order
                .iter()
                .position(|&p| p == 2)
                .expect("tonemap runs");
            plan.barriers[tonemap].retain(|b| b.resource != 3); // hdr: write → sampled
        })?;
        out.rgba8(ldr)
    })
    .unwrap_err();
    assert!(
        err.to_string().contains("SYNC-HAZARD-READ-AFTER-WRITE"),
        "{err}"
    );
}

/// The same deferred frame with declared draws: no application code makes
/// a pipeline; the graph builds each by reflection with its pass's
/// attachment formats, caches it, and binds the textures by name. The image
/// equals the hand-recorded frame's, and later frames hit the cache.
#[test]
fn declared_draws_build_and_cache_their_pipelines() {
    use lanterna::graph::{DepthLoad, Draw};
    use lanterna::Mesh;
    use lanterna_shaders as s;
    let (w, h) = (48, 48);
    let (declared, recorded, stats) = sync(|ctx| {
        let m = |name: &str, words: &[u32]| ShaderModule::new(ctx, name, words);
        let (gvs, gfs) = (
            m("gbuffer.vert", s::GBUFFER_VERT)?,
            m("gbuffer.frag", s::GBUFFER_FRAG)?,
        );
        let fvs = m("fullscreen.vert", s::FULLSCREEN_VERT)?;
        let (lfs, tfs) = (
            m("deferred_lighting.frag", s::DEFERRED_LIGHTING_FRAG)?,
            m("tonemap.frag", s::TONEMAP_FRAG)?,
        );
        let triangle = Mesh::new(
            ctx,
            "triangle",
            &SCENE_TRIANGLE,
            None,
            lanterna::Topology::TRIANGLE_LIST,
        )?;
        let fullscreen = Mesh::procedural(3, lanterna::Topology::TRIANGLE_LIST);
        let nearest = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut declared = None;
        for _ in 0..3 {
            let mut g = RenderGraph::new();
            let albedo = g.image(
                "albedo",
                ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h),
            );
            let normal = g.image(
                "normal",
                ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, w, h),
            );
            let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
            let hdr = g.image(
                "hdr",
                ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, w, h),
            );
            let ldr = g.image("ldr", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
            g.add_pass("gbuffer")
                .write_color(albedo, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                .write_color(normal, LoadOp::Clear([0.5, 0.5, 1.0, 1.0]))
                .depth(depth, DepthLoad::Clear(1.0))
                .draw(Draw::new(&gvs, &gfs, &triangle));
            g.add_pass("lighting")
                .write_color(hdr, LoadOp::DontCare)
                .draw(
                    Draw::new(&fvs, &lfs, &fullscreen)
                        .texture("albedo", albedo)
                        .texture("normal", normal)
                        .sampler("nearest", &nearest),
                );
            g.add_pass("tonemap")
                .write_color(ldr, LoadOp::DontCare)
                .draw(
                    Draw::new(&fvs, &tfs, &fullscreen)
                        .texture("hdr", hdr)
                        .sampler("nearest", &nearest),
                );
            g.output(ldr, Output::Readback);
            declared = Some(runner.run(g)?.rgba8(ldr)?);
        }
        let c = runner.pipeline_cache();
        let stats = (c.misses(), c.hits(), c.len());
        let (graph, ldr) = deferred.frame(ctx, w, h);
        let recorded = runner.run(graph)?.rgba8(ldr)?;
        Ok((declared.unwrap(), recorded, stats))
    });
    // Built once, together before the first frame recorded; then every
    // draw of the three frames finds its pipeline.
    assert_eq!(stats, (3, 9, 3), "three pipelines built once, then found");
    assert!(
        declared == recorded,
        "declared and hand-recorded frames differ"
    );
    assert_ne!(declared.get_pixel(w / 2, h * 2 / 3).0, [0, 0, 0, 255]);
}

#[test]
fn a_declared_draw_binding_an_unknown_name_is_an_error() {
    use lanterna::graph::Draw;
    use lanterna::Mesh;
    use lanterna_shaders as s;
    sync(|ctx| {
        let fvs = ShaderModule::new(ctx, "fullscreen.vert", s::FULLSCREEN_VERT)?;
        let tfs = ShaderModule::new(ctx, "tonemap.frag", s::TONEMAP_FRAG)?;
        let fullscreen = Mesh::procedural(3, lanterna::Topology::TRIANGLE_LIST);
        let nearest = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
        g.add_pass("tonemap")
            .write_color(out, LoadOp::DontCare)
            .draw(Draw::new(&fvs, &tfs, &fullscreen).sampler("linear", &nearest));
        g.output(out, Output::Readback);
        let err = runner.run(g).unwrap_err();
        // The names the shaders declare, listed.
        match err.graph_error() {
            Some(lanterna::GraphError::UnknownBinding {
                pass,
                name,
                declared,
            }) => {
                assert_eq!((pass.as_str(), name.as_str()), ("tonemap", "linear"));
                assert!(declared.contains(&"hdr".to_string()), "{declared:?}");
                assert!(declared.contains(&"nearest".to_string()), "{declared:?}");
            }
            other => panic!("{other:?}: {err}"),
        }
        assert!(
            err.to_string().contains("they declare hdr, nearest"),
            "{err}"
        );

        let mut g = RenderGraph::new();
        let b = g.buffer("b", 16);
        g.add_compute_pass("c")
            .storage_write(b)
            .draw(Draw::new(&fvs, &tfs, &fullscreen));
        let err = runner.run(g).unwrap_err();
        assert_eq!(
            err.graph_error(),
            Some(&lanterna::GraphError::DrawOutsideGraphics { pass: "c".into() }),
            "{err}"
        );
        Ok(())
    });
}

/// A transfer pass clears an image that a graphics pass then samples, and
/// a second transfer pass copies a buffer that a compute pass filled.
#[test]
fn transfer_passes_clear_and_copy() {
    let (image, bytes) = sync(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let fs = ShaderModule::from_glsl(ctx, SAMPLE_FS, lanterna::Stage::Fragment, "sample.frag")?;
        let show = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("show", &vs, &fs).color(vk::Format::R8G8B8A8_UNORM),
        )?;
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let source = ctx.upload_buffer("source", &[7u8; 64], vk::BufferUsageFlags::TRANSFER_SRC)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let cleared = g.image(
            "cleared",
            ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, 8, 8),
        );
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
        let src = g.import_buffer("source", &source, lanterna::graph::ResourceState::UNDEFINED);
        let copy = g.buffer("copy", 64);
        g.add_transfer_pass("clear")
            .copy_dst(cleared)
            .record(move |cx| {
                let img = cx.image(cleared)?;
                cx.commands()?
                    .clear_color_image(img, [0.25, 0.5, 0.75, 1.0]);
                Ok(())
            });
        let (show, sampler) = (&show, &sampler);
        g.add_pass("shade")
            .read(cleared)
            .write_color(out, LoadOp::DontCare)
            .record(move |cx| {
                let set = show
                    .descriptor_set(ctx, 0)
                    .image("field", cx.image(cleared)?)?
                    .sampler("nearest", sampler)?
                    .build()?;
                let set = cx.retain(set);
                let r = cx.rendering()?;
                r.bind_pipeline(show)?;
                r.bind_descriptor_set(&set)?;
                r.draw(3, 1)
            });
        g.add_transfer_pass("copy")
            .copy_src(src)
            .copy_dst(copy)
            .record(move |cx| {
                let (s, d) = (cx.buffer(src)?, cx.buffer(copy)?);
                cx.commands()?.copy_buffer(s, d)
            });
        g.output(out, Output::Readback);
        g.output(copy, Output::Readback);
        let frame = runner.run(g)?;
        Ok((
            frame.rgba8(out)?,
            frame.buffer_bytes(copy).map(|b| b.to_vec()),
        ))
    });
    assert_pixels(
        &image,
        |_, _| Some([unorm(0.25), unorm(0.5), unorm(0.75), 255]),
        Tolerance::EXACT,
    );
    assert_eq!(bytes, Some(vec![7u8; 64]));
}

/// An error from inside a pass keeps its kind and gains the pass's name.
#[test]
fn an_error_inside_a_pass_keeps_its_kind_and_names_the_pass() {
    sync(|ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let b = g.buffer("b", 16);
        g.add_compute_pass("fails").storage_write(b).record(|_| {
            Err(lanterna::Error::InvalidInput {
                what: "dispatch size".into(),
                why: "zero groups".into(),
            })
        });
        g.output(b, Output::Readback);
        let err = runner.run(g).unwrap_err();
        match &err {
            lanterna::Error::InPass { pass, source } => {
                assert_eq!(pass, "fails");
                assert!(matches!(**source, lanterna::Error::InvalidInput { .. }));
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(err.root(), lanterna::Error::InvalidInput { .. }));
        assert!(
            err.to_string()
                .starts_with("pass 'fails': invalid dispatch size"),
            "{err}"
        );
        Ok(())
    });
}

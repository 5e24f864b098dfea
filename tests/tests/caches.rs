//! The plan and pipeline caches are bounded: filled past their limits they
//! evict the least recently used entries, and a pipeline evicted while a
//! frame in flight still uses it lives until that frame ends
//! (synchronization validation would report its destruction otherwise).

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, ShaderModule, Topology, Validation};
use lanterna_shaders::{compile_glsl, ShaderStage};
use lanterna_tests::try_with_context;

const RED: &str = "#version 450\nlayout(location = 0) out vec4 color;\nvoid main() { color = vec4(1.0, 0.0, 0.0, 1.0); }\n";

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// A frame clearing a `size`×`size` image and reading it back.
fn clear_frame<'a>(size: u32) -> (RenderGraph<'a>, lanterna::graph::ImageHandle) {
    let mut g = RenderGraph::new();
    let img = g.image(
        "img",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, size, size),
    );
    g.add_transfer_pass("clear")
        .copy_dst(img)
        .record(move |cx| {
            let image = cx.image(img)?;
            cx.commands()?
                .clear_color_image(image, [0.0, 1.0, 0.0, 1.0]);
            Ok(())
        });
    g.output(img, Output::Readback);
    (g, img)
}

#[test]
fn the_plan_cache_keeps_the_most_recent_shapes() {
    sync(|ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        runner.set_plan_limit(4);
        for size in 8..18 {
            let (g, img) = clear_frame(size);
            let out = runner.run(g)?.rgba8(img)?;
            assert_eq!(out.get_pixel(size - 1, size - 1).0, [0, 255, 0, 255]);
        }
        assert_eq!(
            runner.plan_cache_size(),
            (4, 6),
            "10 shapes through 4 places"
        );
        assert_eq!(runner.plan_cache_stats(), (0, 10));
        // The newest shape is still there; the oldest was evicted.
        runner.run(clear_frame(17).0)?;
        assert_eq!(runner.plan_cache_stats(), (1, 10));
        runner.run(clear_frame(8).0)?;
        assert_eq!(runner.plan_cache_stats(), (1, 11));
        Ok(())
    });
}

#[test]
fn an_evicted_pipeline_outlives_the_frames_that_use_it() {
    sync(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let fs = ShaderModule::new(
            ctx,
            "red.frag",
            &compile_glsl(RED, ShaderStage::Fragment, "red.frag").map_err(|e| {
                lanterna::Error::InvalidInput {
                    what: "red.frag".into(),
                    why: e.to_string(),
                }
            })?,
        )?;
        let fullscreen = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        runner.pipeline_cache().set_limit(1);
        // Two attachment formats: two pipelines, alternating, so each frame
        // evicts the pipeline of the frame still in flight before it.
        let formats = [vk::Format::R8G8B8A8_UNORM, vk::Format::R16G16B16A16_SFLOAT];
        for k in 0..8 {
            let mut g = RenderGraph::new();
            let img = g.image("img", ImageInfo::new_2d(formats[k % 2], 16, 16));
            g.add_pass("red")
                .write_color(img, LoadOp::Clear([0.0; 4]))
                .draw(Draw::new(&vs, &fs, &fullscreen));
            g.output(img, Output::Export(None));
            runner.run(g)?;
        }
        let mut g = RenderGraph::new();
        let img = g.image("img", ImageInfo::new_2d(formats[0], 16, 16));
        g.add_pass("red")
            .write_color(img, LoadOp::Clear([0.0; 4]))
            .draw(Draw::new(&vs, &fs, &fullscreen));
        g.output(img, Output::Readback);
        let out = runner.run(g)?.rgba8(img)?;
        assert_eq!(out.get_pixel(8, 8).0, [255, 0, 0, 255]);
        let cache = runner.pipeline_cache();
        assert_eq!(cache.len(), 1);
        assert_eq!(cache.misses(), 9, "every frame rebuilt the other pipeline");
        assert_eq!(cache.evictions(), 8);
        Ok(())
    });
}

/// A frame's new pipelines are created together before it records, in one
/// call: the runner's cache has them all once the first frame ran, and
/// later frames create none.
#[test]
fn a_frames_pipelines_are_created_together() {
    let fs_src = |c: f32| {
        format!(
            "#version 450\nlayout(location = 0) out vec4 color;\nvoid main() {{ color = vec4({c:?}, 0.0, 0.0, 1.0); }}\n"
        )
    };
    sync(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let shaders: Vec<ShaderModule> = (0..4)
            .map(|i| {
                let words =
                    compile_glsl(&fs_src(i as f32 / 4.0), ShaderStage::Fragment, "c.frag").unwrap();
                ShaderModule::new(ctx, "c.frag", &words)
            })
            .collect::<lanterna::Result<_>>()?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let batch = |descs: &[lanterna::GraphicsPipelineDesc<'_>]| {
            runner.pipeline_cache().graphics_batch(descs)
        };
        // The batch call itself: two new, then none.
        let descs: Vec<_> = shaders[..2]
            .iter()
            .map(|fs| {
                lanterna::GraphicsPipelineDesc::new("direct", &vs, fs)
                    .color(vk::Format::R8G8B8A8_UNORM)
            })
            .collect();
        assert_eq!(batch(&descs)?, 2);
        assert_eq!(batch(&descs)?, 0);
        for frame in 0..2 {
            let mut g = RenderGraph::new();
            let mut outputs = Vec::new();
            for (i, fs) in shaders.iter().enumerate() {
                let img = g.image(
                    &format!("img{i}"),
                    ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4),
                );
                g.add_pass(&format!("pass{i}"))
                    .write_color(img, LoadOp::DontCare)
                    .draw(Draw::new(&vs, fs, &mesh));
                g.output(img, Output::Readback);
                outputs.push(img);
            }
            let out = runner.run(g)?;
            for (i, img) in outputs.iter().enumerate() {
                let want = (i as f32 / 4.0 * 255.0).round() as u8;
                assert_eq!(out.rgba8(*img)?.get_pixel(1, 1).0, [want, 0, 0, 255]);
            }
            let c = runner.pipeline_cache();
            // Four passes' pipelines (two differ from the direct ones only by
            // name, which the key leaves out): built by the first frame.
            assert_eq!((frame, c.len()), (frame, 4));
        }
        Ok(())
    });
}

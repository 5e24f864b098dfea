//! Many draws at the cost of hand-written Vulkan (issue 18): what the
//! recorder emits for 1,000 draws sharing a pipeline and a mesh, draws
//! ordered by state, descriptor sets that persist, per-draw uniform data
//! in one arena a frame slot, and recording on several threads, all under
//! synchronization validation.

use lanterna::graph::{DepthLoad, Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{
    vk, Blend, CommandCounts, Error, GraphError, Image, Sampler, SamplerDesc, ShaderModule, Stage,
};
use lanterna::{Context, Validation, COLOR_FORMAT, DEPTH_FORMAT};
use lanterna_passes::many_draws::{self, Feed, ManyDraws, SIZE};
use lanterna_tests::try_with_context;

fn sync<T>(body: impl FnOnce(&Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `frames` frames of the scene (each posed as frame 0: a static
/// scene) and returns the last one's image and what it recorded.
fn run_scene(
    ctx: &Context,
    runner: &mut GraphRunner,
    scene: &ManyDraws,
    (n, passes, frames): (usize, usize, u64),
    feed: Feed,
) -> lanterna::Result<(image::RgbaImage, CommandCounts)> {
    let mut last = None;
    for f in 0..frames {
        let (g, color) = scene.frame(n, passes, 0, feed, f + 1 == frames);
        let out = runner.run(g)?;
        if f + 1 == frames {
            last = Some(out.rgba8(color)?);
        }
    }
    let _ = ctx;
    Ok((last.expect("at least one frame"), runner.command_counts()))
}

#[test]
fn a_thousand_draws_sharing_a_pipeline_and_mesh_bind_each_once() {
    let results = sync(|ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut out = Vec::new();
        for feed in [Feed::Declared, Feed::Closure] {
            let mut runner = GraphRunner::new(ctx)?;
            runner.set_recording_threads(1);
            out.push(run_scene(ctx, &mut runner, &scene, (1000, 1, 2), feed)?);
        }
        Ok(out)
    });
    for (image, c) in &results {
        assert_eq!(c.draws, 1000, "{c:?}");
        assert_eq!(c.push_constants, 1000, "{c:?}");
        assert_eq!(
            (
                c.pipeline_binds,
                c.descriptor_set_binds,
                c.vertex_buffer_binds,
                c.index_buffer_binds
            ),
            (1, 1, 1, 1),
            "one bind of each: {c:?}"
        );
        assert_eq!((c.viewports, c.scissors), (1, 1), "{c:?}");
        // Every cube drawn: the grid's cells are not the clear colour.
        let cell = SIZE / 32;
        let lit = (0..32)
            .flat_map(|y| (0..32).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                image.get_pixel(x * cell + cell / 2, y * cell + cell / 2).0 != [13, 13, 20, 255]
            })
            .count();
        assert!(lit > 900, "{lit} of 1,000 cells show their cube");
    }
    assert!(
        results[0].0 == results[1].0,
        "declared and closure pictures differ"
    );
}

#[test]
fn push_constant_ranges_carry_only_the_stages_that_declare_them() {
    let layout = sync(|ctx| {
        let vs = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let fs = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let p = lanterna::GraphicsPipeline::new(
            ctx,
            &lanterna::GraphicsPipelineDesc::new("cubes", &vs, &fs)
                .vertex::<lanterna_passes::shapes::LitVertex>()
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        Ok(p.resources().push_constants)
    });
    assert_eq!(layout, Some((0, 80, vk::ShaderStageFlags::VERTEX)));
}

const RED_FRAG: &str = "#version 450
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec4 vColor;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(1.0, 0.0, 0.0, 1.0) + vec4(vNormal, 0.0) * 0.0; }
";

#[test]
fn declared_draws_are_ordered_by_pipeline_unless_the_pass_keeps_their_order() {
    let (sorted, kept, blended, same) = sync(|ctx| {
        let vs = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let lambert = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let red = ShaderModule::from_glsl(ctx, RED_FRAG, Stage::Fragment, "red.frag")?;
        let (mesh, camera) = (cube_mesh(ctx)?, camera(ctx)?);
        let mut runner = GraphRunner::new(ctx)?;
        let mut frame =
            |in_order: bool, blend: Blend| -> lanterna::Result<(CommandCounts, image::RgbaImage)> {
                let mut g = RenderGraph::new();
                let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 64, 64));
                let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, 64, 64));
                let mut pass = g
                    .add_pass("alternating")
                    .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                    .depth(depth, DepthLoad::Clear(1.0))
                    .bind("camera", &camera);
                if in_order {
                    pass = pass.draw_in_order();
                }
                for k in 0..100 {
                    let fs = if k % 2 == 0 { &lambert } else { &red };
                    let o = many_draws::object(k, 100, 0);
                    pass = pass.draw(
                        Draw::new(&vs, fs, &mesh)
                            .push_constants(bytemuck::bytes_of(&o))
                            .blend(blend),
                    );
                }
                let _ = pass;
                g.output(color, Output::Readback);
                let image = runner.run(g)?.rgba8(color)?;
                Ok((runner.command_counts(), image))
            };
        let sorted = frame(false, Blend::Opaque)?;
        let kept = frame(true, Blend::Opaque)?;
        let blended = frame(false, Blend::Alpha)?;
        Ok((sorted.0, kept.0, blended.0, sorted.1 == kept.1))
    });
    assert_eq!(sorted.pipeline_binds, 2, "ordered by pipeline: {sorted:?}");
    assert_eq!(kept.pipeline_binds, 100, "declaration order: {kept:?}");
    assert_eq!(
        blended.pipeline_binds, 100,
        "blended draws keep their order: {blended:?}"
    );
    assert_eq!(sorted.draws, 100);
    assert!(
        same,
        "the cubes do not overlap, so the order changes no pixel"
    );
}

fn cube_mesh(ctx: &Context) -> lanterna::Result<lanterna::Mesh> {
    let (v, i) = lanterna_passes::shapes::cube(1.0);
    lanterna::Mesh::new(
        ctx,
        "cube",
        &v,
        Some(&lanterna::Indices::U32(i)),
        lanterna::Topology::TRIANGLE_LIST,
    )
}

fn camera(ctx: &Context) -> lanterna::Result<lanterna::Buffer> {
    let mut b = lanterna::Buffer::new(
        ctx,
        &lanterna::BufferDesc {
            name: "camera",
            size: 64,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: lanterna::MemoryLocation::CpuToGpu,
        },
    )?;
    b.write(
        0,
        bytemuck::bytes_of(&many_draws::view_proj().to_cols_array()),
    )?;
    Ok(b)
}

const TEXTURED_FRAG: &str = "#version 450
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec4 vColor;
layout(location = 0) out vec4 outColor;
layout(set = 1, binding = 0) uniform texture2D albedo;
layout(set = 1, binding = 1) uniform sampler smp;
void main() { outColor = texture(sampler2D(albedo, smp), vec2(0.5)) + vec4(vNormal, 0.0) * 0.0; }
";

#[test]
fn a_static_scene_allocates_no_descriptor_set_after_its_first_frame() {
    let (after_one, after_hundred, images_equal) = sync(|ctx| {
        let vs = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let fs = ShaderModule::from_glsl(ctx, TEXTURED_FRAG, Stage::Fragment, "textured.frag")?;
        let (mesh, camera) = (cube_mesh(ctx)?, camera(ctx)?);
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let textures: Vec<Image> = lanterna_tests::textures::solid_textures(
            ctx,
            &[[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]],
        )?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut stats = Vec::new();
        let mut images = Vec::new();
        for f in 0..100 {
            let mut g = RenderGraph::new();
            let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 64, 64));
            let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, 64, 64));
            let mut pass = g
                .add_pass("textured")
                .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                .depth(depth, DepthLoad::Clear(1.0))
                .bind("camera", &camera)
                .bind("smp", &sampler);
            for k in 0..9 {
                let o = many_draws::object(k, 9, 0);
                pass = pass.draw(
                    Draw::new(&vs, &fs, &mesh)
                        .push_constants(bytemuck::bytes_of(&o))
                        .external_image("albedo", &textures[k % 3]),
                );
            }
            let _ = pass;
            let readback = f == 0 || f == 99;
            g.output(
                color,
                if readback {
                    Output::Readback
                } else {
                    Output::Export(None)
                },
            );
            let out = runner.run(g)?;
            if readback {
                images.push(out.rgba8(color)?);
            }
            stats.push(runner.descriptor_stats());
        }
        Ok((stats[0], stats[99], images[0] == images[1]))
    });
    // The camera's set and one set a texture.
    assert_eq!(after_one.allocated, 4, "{after_one:?}");
    assert_eq!(
        after_hundred.allocated, after_one.allocated,
        "the count stays flat: {after_hundred:?}"
    );
    assert_eq!(after_hundred.live, 4);
    assert!(after_hundred.reused >= 99, "{after_hundred:?}");
    assert!(images_equal);
}

/// Draws binding what the draw before them bound take its sets without
/// resolving them again; a draw binding something else must not.
#[test]
fn a_draw_binding_what_the_draw_before_bound_shares_its_set_and_no_other_does() {
    let (runs, alternating, colours, sets) = sync(|ctx| {
        let vs = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let fs = ShaderModule::from_glsl(ctx, TEXTURED_FRAG, Stage::Fragment, "textured.frag")?;
        let (mesh, camera) = (cube_mesh(ctx)?, camera(ctx)?);
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let textures: Vec<Image> = lanterna_tests::textures::solid_textures(
            ctx,
            &[[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]],
        )?;
        let mut runner = GraphRunner::new(ctx)?;
        // Cube k shows texture k / 3, declared in `order`.
        let mut frame = |order: &[usize]| -> lanterna::Result<image::RgbaImage> {
            let mut g = RenderGraph::new();
            let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 64, 64));
            let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, 64, 64));
            let mut pass = g
                .add_pass("textured")
                .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                .depth(depth, DepthLoad::Clear(1.0))
                .bind("smp", &sampler);
            for &k in order {
                let o = many_draws::object(k, 9, 0);
                pass = pass.draw(
                    Draw::new(&vs, &fs, &mesh)
                        .push_constants(bytemuck::bytes_of(&o))
                        .buffer("camera", &camera)
                        .external_image("albedo", &textures[k / 3]),
                );
            }
            let _ = pass;
            g.output(color, Output::Readback);
            runner.run(g)?.rgba8(color)
        };
        // Runs of three draws binding one texture (the second and third of
        // each take the first's sets), then no two neighbours alike (every
        // draw resolves its own).
        let runs = frame(&[0, 1, 2, 3, 4, 5, 6, 7, 8])?;
        let alternating = frame(&[0, 3, 6, 1, 4, 7, 2, 5, 8])?;
        let mut colours = [0usize; 3];
        for p in runs.pixels() {
            for (c, n) in colours.iter_mut().enumerate() {
                if p[c] > 200 && p.0.iter().take(3).filter(|&&v| v > 50).count() == 1 {
                    *n += 1;
                }
            }
        }
        Ok((runs, alternating, colours, runner.descriptor_stats()))
    });
    // Each texture covers its three cubes: none took a neighbour's set.
    let (lo, hi) = (colours.iter().min().unwrap(), colours.iter().max().unwrap());
    assert!(*lo > 30, "red, green and blue pixels: {colours:?}");
    assert!(hi - lo <= hi / 4, "three cubes a colour: {colours:?}");
    // The cubes do not overlap, so the declaration order changes no pixel.
    assert!(runs == alternating, "runs and alternating orders differ");
    // The camera and the sampler with each texture: three sets, reused by
    // the second frame.
    assert!(sets.allocated <= 4, "{sets:?}");
}

#[test]
fn ten_thousand_draws_with_256_byte_uniforms_use_one_arena_a_frame_slot() {
    let (arena, image_uniform, image_push, counts) = sync(|ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        runner.set_recording_threads(1);
        let (image_uniform, counts) =
            run_scene(ctx, &mut runner, &scene, (10_000, 1, 4), Feed::Uniform)?;
        let arena = runner.uniform_arena_stats();
        let sets = runner.descriptor_stats();
        let (image_push, _) = run_scene(ctx, &mut runner, &scene, (10_000, 1, 1), Feed::Declared)?;
        assert!(sets.allocated <= 4, "camera + object set a slot: {sets:?}");
        Ok((arena, image_uniform, image_push, counts))
    });
    assert_eq!(
        arena.0, 2,
        "one arena buffer a frame slot (two in flight), over four frames"
    );
    assert_eq!(arena.1, 10_000 * 256, "every draw's 256 bytes");
    assert_eq!(counts.draws, 10_000);
    assert_eq!(counts.push_constants, 0);
    assert_eq!(
        counts.descriptor_set_binds, 10_001,
        "the camera once, the object set at each offset"
    );
    assert!(
        image_uniform == image_push,
        "uniform and push-constant pictures differ"
    );
}

#[test]
fn one_and_four_recording_threads_record_byte_identical_images() {
    let results = sync(|ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut out = Vec::new();
        for threads in [1, 4] {
            let mut runner = GraphRunner::new(ctx)?;
            runner.set_recording_threads(threads);
            out.push(run_scene(
                ctx,
                &mut runner,
                &scene,
                (3000, 3, 2),
                Feed::Declared,
            )?);
        }
        Ok(out)
    });
    let ((one, c1), (four, c4)) = (&results[0], &results[1]);
    assert_eq!(c1.secondary_buffers, 0, "{c1:?}");
    assert!(c4.secondary_buffers >= 6, "3 passes, 4 threads: {c4:?}");
    assert_eq!((c1.draws, c4.draws), (3000, 3000));
    assert!(one == four, "1 and 4 threads recorded different pictures");
}

#[test]
fn pass_bindings_and_per_draw_data_are_checked() {
    let errors = sync(|ctx| {
        let scene_vs =
            ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
        let ubo_vs = ShaderModule::new(
            ctx,
            "many_draws_uniform.vert",
            lanterna_shaders::MANY_DRAWS_UNIFORM_VERT,
        )?;
        let fs = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let (mesh, camera) = (cube_mesh(ctx)?, camera(ctx)?);
        let attempt = |draw: Draw<'_>, extra: Option<&str>| -> lanterna::Error {
            let mut runner = GraphRunner::new(ctx).expect("a runner");
            let mut g = RenderGraph::new();
            let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 16, 16));
            let mut pass = g
                .add_pass("checked")
                .write_color(color, LoadOp::Clear([0.0; 4]))
                .bind("camera", &camera);
            if let Some(name) = extra {
                pass = pass.bind(name, &camera);
            }
            pass.draw(draw);
            g.output(color, Output::Readback);
            runner.run(g).expect_err("the frame must be refused")
        };
        let o = many_draws::object(0, 1, 0);
        Ok(vec![
            attempt(
                Draw::new(&scene_vs, &fs, &mesh).push_constants(bytemuck::bytes_of(&o)),
                Some("kamera"),
            ),
            attempt(
                Draw::new(&ubo_vs, &fs, &mesh).uniform_data("object", &[0u8; 80]),
                None,
            ),
            attempt(
                Draw::new(&scene_vs, &fs, &mesh).push_constants(&[0u8; 96]),
                None,
            ),
        ])
    });
    assert!(
        matches!(&errors[0], Error::Graph(g) if matches!(&**g, GraphError::UnusedPassBinding { name, .. } if name == "kamera")),
        "{}",
        errors[0]
    );
    let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    assert!(
        text[1].contains("'object'") && text[1].contains("256"),
        "{}",
        text[1]
    );
    assert!(
        text[2].contains("96 bytes of push constants") && text[2].contains("0..80"),
        "{}",
        text[2]
    );
}

#[test]
fn a_runner_on_a_cpu_device_records_on_one_thread_by_default() {
    let (threads, device) = sync(|ctx| {
        let runner = GraphRunner::new(ctx)?;
        Ok((runner.recording_threads(), ctx.device_info().device_type))
    });
    if device == vk::PhysicalDeviceType::CPU {
        // Its rasterizer runs on the same cores: more threads only compete.
        assert_eq!(threads, 1);
    } else {
        assert!(threads >= 1);
    }
}

//! GPU-driven drawing (issue 30), under synchronization validation: the
//! many-draws scene drawn by one indirect draw, and culled on the GPU
//! first, draws the per-draw picture byte for byte in both views; the
//! culling pass keeps exactly the objects the CPU reference sees (the mesh
//! allocator and a frame's uploads, which these build on, are
//! gpu_building_blocks.rs's).

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{
    vk, Context, Indices, Mesh, MeshPool, ShaderModule, Topology, Validation, COLOR_FORMAT,
    DEPTH_FORMAT,
};
use lanterna_passes::culling::{
    frustum_planes, sphere_visible, CullObject, FrustumCulling, COMMAND_BYTES,
};
use lanterna_passes::many_draws::{self, Feed, ManyDraws, View, SIZE};
use lanterna_passes::shapes::{cube, LitVertex};
use lanterna_tests::{save_for_inspection, try_with_context};

pub(crate) fn sync<T>(body: impl FnOnce(&Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// The scene's last of two frames (the second reuses the slot's uploads).
fn picture(
    runner: &mut GraphRunner,
    scene: &ManyDraws,
    n: usize,
    feed: Feed,
) -> lanterna::Result<image::RgbaImage> {
    let mut last = None;
    for f in 0..2 {
        let (g, color) = scene.frame(n, 1, 3, feed, f == 1);
        let out = runner.run(g)?;
        if f == 1 {
            last = Some(out.rgba8(color)?);
        }
    }
    Ok(last.expect("two frames"))
}

#[test]
fn indirect_and_culled_feeds_draw_the_per_draw_picture() {
    let n = 400;
    let pictures = sync(|ctx| {
        let mut scene = ManyDraws::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut out = Vec::new();
        for view in [View::All, View::Quarter] {
            scene.set_view(view)?;
            for feed in [Feed::Declared, Feed::Indirect, Feed::IndirectFrustum] {
                out.push((view, feed, picture(&mut runner, &scene, n, feed)?));
            }
        }
        Ok(out)
    });
    for chunk in pictures.chunks(3) {
        let (view, _, declared) = &chunk[0];
        for (_, feed, image) in &chunk[1..] {
            assert!(
                image == declared,
                "{feed:?} drew another picture than the declared draws in view {view:?}"
            );
        }
        // Not an empty picture: most grid cells in view show their cube.
        let side = 20u32; // sqrt(400)
        let seen = if *view == View::All { side } else { side / 2 };
        let centre = |c: u32| ((c as f32 + 0.5) * SIZE as f32 / seen as f32) as u32;
        let lit = (0..seen * seen)
            .filter(|i| {
                let (x, y) = (i % seen, i / seen);
                declared.get_pixel(centre(x), centre(y)).0 != [13, 13, 20, 255]
            })
            .count() as u32;
        assert!(
            lit * 10 > seen * seen * 9,
            "{lit} of {} cells lit",
            seen * seen
        );
        save_for_inspection(&format!("many-draws-culled-{}", view.name()), &chunk[2].2);
    }
}

#[test]
fn a_retained_set_uploads_only_what_changed() {
    let n = 400;
    let (pictures, uploads, culled) = sync(|ctx| {
        let mut scene = ManyDraws::new(ctx)?;
        scene.set_view(View::Quarter)?;
        let mut runner = GraphRunner::new(ctx)?;
        let (g, color) = scene.frame(n, 1, 0, Feed::IndirectFrustum, true);
        let culled = runner.run(g)?.rgba8(color)?;
        let mut shot = |scene: &mut ManyDraws| -> lanterna::Result<(image::RgbaImage, u64)> {
            let mut last = None;
            for f in 0..2 {
                let (g, color) = scene.frame_mut(n, 1, 7, Feed::Retained, f == 1)?;
                let out = runner.run(g)?;
                if f == 1 {
                    last = Some(out.rgba8(color)?);
                }
            }
            let uploaded = scene.retained_set().map_or(0, |s| s.uploaded());
            Ok((last.expect("two frames"), uploaded))
        };
        let (still, first) = shot(&mut scene)?;
        // Object 210 (row 10, column 10: in the quarter view) hidden, then
        // shown again where it was.
        let (centre, radius) = many_draws::bounds(210, n);
        let row = many_draws::object(210, n, 0);
        let set = scene.retained_set_mut().expect("made by the first frame");
        set.hide(210)?;
        let (hidden, second) = shot(&mut scene)?;
        let set = scene.retained_set_mut().expect("made by the first frame");
        set.set(
            210,
            bytemuck::bytes_of(&row),
            CullObject::new(centre, radius, (36, 0, 0), 0),
        )?;
        let (shown, third) = shot(&mut scene)?;
        Ok(([still, hidden, shown], [first, second, third], culled))
    });
    let [still, hidden, shown] = &pictures;
    assert!(
        still == &culled,
        "the retained set drew another picture than the culled feed"
    );
    assert!(hidden != still, "hiding an object changed nothing");
    assert!(shown == still, "the object shown again is not where it was");
    assert_eq!(
        uploads,
        [400, 401, 402],
        "only the changed object is uploaded"
    );
    let (centre, _) = many_draws::bounds(210, n);
    let px = |v: f32| ((v * 2.0 + 1.0) * 0.5 * SIZE as f32) as u32; // the quarter view's x2 zoom
    let (x, y) = (px(centre[0]), SIZE - 1 - px(centre[1]));
    assert_ne!(
        still.get_pixel(x, y).0,
        [13, 13, 20, 255],
        "object 210 is at ({x}, {y})"
    );
    assert_eq!(
        hidden.get_pixel(x, y).0,
        [13, 13, 20, 255],
        "hidden object 210 still drawn"
    );
}

#[test]
fn occlusion_culling_draws_the_unculled_picture_and_skips_what_the_wall_hides() {
    let n = 400;
    let (occluded, unculled, visible) = sync(|ctx| {
        let mut scene = ManyDraws::new(ctx)?;
        scene.set_view(View::Walled)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut last = None;
        // The first frame draws everything late; the third draws what the
        // second saw early and tests the rest.
        for f in 0..4 {
            let (g, color) = scene.frame_mut(n, 1, 5, Feed::IndirectOccluded, f == 3)?;
            let out = runner.run(g)?;
            if f == 3 {
                last = Some(out.rgba8(color)?);
            }
        }
        let visible = scene.occlusion_state().expect("made").visible(ctx)?;
        let (g, color) = scene.frame(n, 1, 5, Feed::Indirect, true);
        let unculled = runner.run(g)?.rgba8(color)?;
        Ok((last.expect("four frames"), unculled, visible))
    });
    save_for_inspection("many-draws-occluded", &occluded);
    assert!(
        occluded == unculled,
        "the occlusion-culled picture differs from the unculled one"
    );
    assert_eq!(visible.len(), n + 1, "the cubes and the wall");
    assert!(visible[n], "the wall is visible");
    // The CPU reference: a cube whose bounding sphere lies wholly above the
    // wall's top edge (y = 0.8) is seen; the GPU must keep every one.
    let mut seen = 0;
    for (i, &kept) in visible[..n].iter().enumerate() {
        let (c, r) = many_draws::bounds(i, n);
        if c[1] - r > 0.8 {
            seen += 1;
            assert!(
                kept,
                "cube {i} (centre y {}) is in view above the wall, but culled",
                c[1]
            );
        }
    }
    let kept = visible.iter().filter(|v| **v).count();
    assert!(seen > 10, "{seen} cubes above the wall: a weak test");
    assert!(
        kept * 5 < n,
        "{kept} of {n} kept: the wall hides 90 % of the grid"
    );
}

/// Frames of `n` cubes over two passes, fed `feed`, on a context with
/// multi-draw indirect switched off when `single`.
fn rows_picture(n: usize, feed: Feed, single: bool) -> (image::RgbaImage, lanterna::CommandCounts) {
    let mut desc = lanterna::ContextDesc::default().validation(Validation::Sync);
    if single {
        desc = desc.act_as_if_absent(lanterna::Feature::MultiDrawIndirect);
    }
    lanterna_tests::try_with_desc(desc, |ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        runner.set_recording_threads(1);
        let (mut last, mut counts) = (None, None);
        for f in 0..2 {
            let (g, color) = scene.frame(n, 2, 9, feed, f == 1);
            let out = runner.run(g)?;
            if f == 1 {
                last = Some(out.rgba8(color)?);
                counts = Some(runner.command_counts());
            }
        }
        Ok((last.expect("two frames"), counts.expect("two frames")))
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn declared_draws_with_rows_batch_into_one_indirect_draw_a_pass() {
    let n = 500;
    let (declared, _) = rows_picture(n, Feed::Declared, false);
    let (rows, counts) = rows_picture(n, Feed::Rows, false);
    let (single, single_counts) = rows_picture(n, Feed::Rows, true);
    assert!(
        rows == declared,
        "the batched rows drew another picture than push constants"
    );
    assert!(
        single == declared,
        "the rows drawn one by one drew another picture"
    );
    assert_eq!(
        (counts.draws, counts.indirect_draws, counts.push_constants),
        (0, 2, 0),
        "{counts:?}"
    );
    assert_eq!(counts.pipeline_binds, 1, "{counts:?}");
    // Without multi-draw indirect: a draw each, each its row's firstInstance.
    assert_eq!(
        (single_counts.draws, single_counts.indirect_draws),
        (n as u64, 0),
        "{single_counts:?}"
    );
}

#[test]
fn rows_of_different_slices_of_a_pool_batch_and_mistakes_are_errors() {
    let sizes = [0.3f32, 0.5, 0.7, 0.9];
    let (pooled, separate, counts, errors) = sync(|ctx| {
        let vs = ShaderModule::new(
            ctx,
            "many_draws_rows.vert",
            lanterna_shaders::MANY_DRAWS_ROWS_VERT,
        )?;
        let fs = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
        let mut camera = lanterna::Buffer::new(
            ctx,
            &lanterna::BufferDesc {
                name: "camera",
                size: 64,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: lanterna::MemoryLocation::CpuToGpu,
            },
        )?;
        camera.write(
            0,
            bytemuck::bytes_of(&many_draws::view_proj().to_cols_array()),
        )?;
        let mut pool = MeshPool::new::<LitVertex>(ctx, "cubes", Topology::TRIANGLE_LIST)?;
        let mut slices = Vec::new();
        let mut meshes = Vec::new();
        for &s in &sizes {
            let (v, i) = cube(s);
            slices.push(pool.add(ctx, &v, &i)?);
            meshes.push(Mesh::new(
                ctx,
                "cube",
                &v,
                Some(&Indices::U32(i)),
                Topology::TRIANGLE_LIST,
            )?);
        }
        let row = |k: usize| many_draws::Object {
            model: Mat4::from_translation(Vec3::new(
                if k.is_multiple_of(2) { -0.5 } else { 0.5 },
                if k < 2 { -0.5 } else { 0.5 },
                0.0,
            ))
            .to_cols_array(),
            color: [1.0, 0.3 + 0.2 * k as f32, 0.2, 1.0],
        };
        let mut runner = GraphRunner::new(ctx)?;
        let mut picture =
            |pooled: bool| -> lanterna::Result<(image::RgbaImage, lanterna::CommandCounts)> {
                let mut g = RenderGraph::new();
                let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 64, 64));
                let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, 64, 64));
                let mut pass = g
                    .add_pass("cubes")
                    .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                    .depth(depth, lanterna::graph::DepthLoad::Clear(1.0))
                    .bind("camera", &camera);
                for k in 0..4 {
                    let o = row(k);
                    let draw = if pooled {
                        lanterna::graph::Draw::new(&vs, &fs, pool.mesh()).slice(&slices[k])
                    } else {
                        lanterna::graph::Draw::new(&vs, &fs, &meshes[k])
                    };
                    pass = pass.draw(draw.row("Rows", bytemuck::bytes_of(&o)));
                }
                let _ = pass;
                g.output(color, Output::Readback);
                let image = runner.run(g)?.rgba8(color)?;
                Ok((image, runner.command_counts()))
            };
        let (pooled, counts) = picture(true)?;
        let (separate, _) = picture(false)?;
        // A row for a block the shader lacks, and a row with instances.
        let mut errors = Vec::new();
        for bad in [0, 1] {
            let mut g = RenderGraph::new();
            let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 8, 8));
            let o = row(0);
            let draw = lanterna::graph::Draw::new(&vs, &fs, &meshes[0]);
            let draw = if bad == 0 {
                draw.row("Nope", bytemuck::bytes_of(&o))
            } else {
                draw.row("Rows", bytemuck::bytes_of(&o)).instances(2)
            };
            g.add_pass("bad")
                .write_color(color, LoadOp::Clear([0.0; 4]))
                .bind("camera", &camera)
                .draw(draw);
            g.output(color, Output::Readback);
            errors.push(runner.run(g).unwrap_err().to_string());
        }
        Ok((pooled, separate, counts, errors))
    });
    assert!(
        pooled == separate,
        "the pool's batched slices drew another picture"
    );
    assert_ne!(
        pooled.get_pixel(16, 48).0,
        [0, 0, 0, 255],
        "a cube in a quadrant"
    );
    assert_eq!(
        (counts.draws, counts.indirect_draws),
        (0, 1),
        "four meshes, one indirect draw: {counts:?}"
    );
    assert!(errors[0].contains("no storage block"), "{}", errors[0]);
    assert!(errors[1].contains("draws one"), "{}", errors[1]);
}

#[test]
fn without_draw_indirect_count_the_culled_draw_is_a_typed_error() {
    let desc = lanterna::ContextDesc::default()
        .validation(Validation::On)
        .act_as_if_absent(lanterna::Feature::DrawIndirectCount);
    let err = lanterna_tests::try_with_desc(desc, |ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let (g, _) = scene.frame(100, 1, 0, Feed::IndirectFrustum, false);
        Ok(runner.run(g).err())
    })
    .unwrap_or_else(|e| panic!("{e}"))
    .expect("the culled draw ran without drawIndirectCount");
    assert!(err.to_string().contains("draw-indirect-count"), "{err}");
}

/// A small deterministic generator (no dependency, same spheres each run).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

#[test]
fn the_culling_pass_keeps_exactly_what_the_cpu_reference_sees() {
    // A perspective camera among spheres scattered around it; spheres
    // within 1e-3 of touching a plane are left out, so that float
    // rounding cannot decide the answer.
    let view_proj = lanterna::glam::camera::rh::proj::vulkan::perspective(1.1, 1.3, 0.5, 40.0)
        * lanterna::glam::camera::rh::view::look_at_mat4(
            Vec3::new(0.0, 2.0, 8.0),
            Vec3::ZERO,
            Vec3::Y,
        );
    let planes = frustum_planes(view_proj);
    let mut rng = Lcg(7);
    let mut objects = Vec::new();
    while objects.len() < 700 {
        let c = [
            rng.next() * 60.0 - 30.0,
            rng.next() * 30.0 - 15.0,
            rng.next() * 60.0 - 40.0,
        ];
        let o = CullObject::new(
            c,
            0.2 + rng.next() * 2.0,
            (36, 0, 0),
            objects.len() as u32 * 3,
        );
        let margin = planes
            .iter()
            .map(|p| (p.dot(lanterna::glam::Vec4::new(c[0], c[1], c[2], 1.0)) + o.sphere[3]).abs());
        if margin.fold(f32::MAX, f32::min) > 1e-3 {
            objects.push(o);
        }
    }
    let expected: Vec<u32> = objects
        .iter()
        .filter(|o| sphere_visible(&planes, o))
        .map(|o| o.row)
        .collect();
    assert!(
        expected.len() > 20 && expected.len() < 600,
        "{} of 700 in view: a weak test",
        expected.len()
    );
    let (count, mut rows) = sync(|ctx| {
        let culling = FrustumCulling::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let input = g.upload("objects", bytemuck::cast_slice(&objects[..]));
        let culled = culling.add(&mut g, input, objects.len() as u32, view_proj);
        g.output(culled.commands, Output::Readback);
        g.output(culled.count, Output::Readback);
        let out = runner.run(g)?;
        let words = |b| -> Vec<u32> {
            out.buffer_bytes(b)
                .map(bytemuck::pod_collect_to_vec)
                .unwrap_or_default()
        };
        let count = words(culled.count)[0];
        let commands = words(culled.commands);
        let rows: Vec<u32> = commands
            .chunks_exact(COMMAND_BYTES as usize / 4)
            .take(count as usize)
            .map(|c| {
                assert_eq!((c[0], c[1]), (36, 1), "index count and one instance: {c:?}");
                c[4]
            })
            .collect();
        Ok((count, rows))
    });
    assert_eq!(
        count as usize,
        expected.len(),
        "the GPU kept another number of objects"
    );
    rows.sort_unstable();
    assert_eq!(
        rows, expected,
        "the GPU kept other objects than the CPU reference"
    );
}

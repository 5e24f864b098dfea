//! Acceleration structures built on the graph (issue 31), under
//! synchronization validation: a frame that builds a bottom level from
//! triangles uploaded with it, the top level that instances it, and traces
//! it, the graph placing the barriers between and aliasing the two builds'
//! scratch; the top level rebuilt in place each frame after; a mesh-pool
//! slice built from the pool's own buffers; a bottom level refitted to
//! moved vertices; a compaction in two frames; and the typed errors of a
//! structure traced before anything built it. Each shadow equals the CPU
//! ray-cast of `ray_query.rs`.

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{Access, Dispatch, GraphRunner, Output, RenderGraph};
use lanterna::vk::{AccessFlags2 as A, PipelineStageFlags2 as S};
use lanterna::{
    AccelerationFlags, AccelerationInstance, AccelerationStructure, ComputePipeline, Validation,
};
use lanterna_tests::try_with_context;

use super::ray_query::{differences, shadow_pipeline, sphere, CENTRE, N};

/// Adds the shadow dispatch tracing `scene` (`tlas`'s handle) and reads
/// its texels back.
fn shadow_of<'a>(
    g: &mut RenderGraph<'a>,
    pipeline: &'a ComputePipeline,
    tlas: &'a AccelerationStructure,
    scene: lanterna::graph::BufferHandle,
) -> lanterna::graph::BufferHandle {
    let out = g.buffer("shadow", u64::from(N * N) * 4);
    g.add_compute_pass("shadow rays").dispatch(
        Dispatch::new(pipeline)
            .trace("scene", tlas, scene)
            .storage_buffer("shadow", out)
            .groups_for(N, N),
    );
    g.output(out, Output::Readback);
    out
}

/// The message of the error `g` fails with on `runner` (after waiting for
/// what it submitted).
fn refusal(runner: &mut GraphRunner, g: RenderGraph<'_>) -> lanterna::Result<String> {
    let e = runner
        .run(g)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    runner.wait_idle()?;
    Ok(e)
}

fn texels(frame: &lanterna::graph::FrameOutput, out: lanterna::graph::BufferHandle) -> Vec<u32> {
    let bytes = frame.buffer_bytes(out).expect("read back");
    bytemuck::cast_slice::<u8, u32>(bytes).to_vec()
}

#[test]
fn a_frame_builds_both_levels_and_traces_them_then_rebuilds_the_top_level_in_place() {
    let path = |f: usize| Vec3::new(-0.5 + 0.25 * f as f32, 0.4 - 0.15 * f as f32, 1.1);
    let frames = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let counts = ((indices.len() / 3) as u32, positions.len() as u32);
        let blas = AccelerationStructure::for_triangles(
            ctx,
            "sphere",
            counts,
            true,
            AccelerationFlags::STATIC,
        )?;
        let tlas =
            AccelerationStructure::for_instances(ctx, "scene", 4, AccelerationFlags::REBUILT)?;
        assert!(!blas.is_built() && !tlas.is_built());
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let place = |f: usize| {
            [AccelerationInstance::new(
                &blas,
                Mat4::from_translation(path(f)),
            )]
        };
        let mut out = Vec::new();
        // Frame 0 builds both levels; the plan orders and fences them.
        let first = place(0);
        let mut g = RenderGraph::new();
        let triangles = g.upload_triangles("sphere", &positions, &indices);
        let built = g.build_bottom_levels("build sphere", &[(&blas, triangles)]);
        let scene = g.build_top_level("build scene", &tlas, &first);
        let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
        let plan = runner.plan(&mut g)?;
        assert_eq!(plan.order.len(), 3, "{:?}", plan.order);
        let fenced = |p: usize, src: A, dst_stage: S| {
            plan.barriers[p].iter().any(|b| {
                b.src_stage.contains(S::ACCELERATION_STRUCTURE_BUILD_KHR)
                    && b.src_access.contains(A::ACCELERATION_STRUCTURE_WRITE_KHR)
                    && b.dst_stage.contains(dst_stage)
                    && b.dst_access.contains(src)
            })
        };
        assert!(
            fenced(
                1,
                A::ACCELERATION_STRUCTURE_READ_KHR,
                S::ACCELERATION_STRUCTURE_BUILD_KHR
            ),
            "the top level's build waits for the bottom level's: {:?}",
            plan.barriers[1]
        );
        assert!(
            fenced(2, A::ACCELERATION_STRUCTURE_READ_KHR, S::COMPUTE_SHADER),
            "the trace waits for the top level's build: {:?}",
            plan.barriers[2]
        );
        plan.verify(g.desc())?;
        // The two builds' scratches are transients that share memory.
        let scratch = |name: &str| {
            let r = g.desc().resources.iter().position(|r| r.name == name);
            plan.placements[r.expect(name)].expect("a transient")
        };
        let (a, b) = (
            scratch("build sphere scratch"),
            scratch("build scene scratch"),
        );
        assert!(
            a.group == b.group && a.offset < b.offset + b.size && b.offset < a.offset + a.size,
            "the scratches alias: {a:?} {b:?}"
        );
        assert_eq!(built.len(), 1);
        let frame = runner.run(g)?;
        out.push((0, texels(&frame, shadow)));
        drop(frame);
        assert!(blas.is_built() && tlas.is_built());
        // Frames after rebuild only the top level, in place, back to back.
        let moved: Vec<_> = (1..6).map(place).collect();
        for (k, instances) in moved.iter().enumerate() {
            let f = k + 1;
            let mut g = RenderGraph::new();
            let scene = g.build_top_level("build scene", &tlas, instances);
            let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
            let frame = runner.run(g)?;
            if f % 2 == 1 {
                out.push((f, texels(&frame, shadow)));
            }
        }
        runner.wait_idle()?;
        Ok(out)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(frames.len(), 4);
    for (f, gpu) in &frames {
        let (wrong, shadowed) = differences(gpu, path(*f));
        assert!(shadowed > 100, "frame {f}: {shadowed}");
        assert!(
            wrong.is_empty(),
            "frame {f}: {} texels differ: {wrong:?}",
            wrong.len()
        );
    }
    assert_ne!(
        frames[0].1, frames[1].1,
        "the shadow moved with the instance"
    );
}

#[test]
fn a_mesh_pool_slice_builds_on_the_graph_from_the_pools_buffers() {
    let gpu = try_with_context(Validation::Sync, |ctx| {
        let mut pool = lanterna::MeshPool::new::<lanterna_passes::shapes::LitVertex>(
            ctx,
            "shapes",
            lanterna::Topology::TRIANGLE_LIST,
        )?;
        let (cube_v, cube_i) = lanterna_passes::shapes::cube(0.3);
        let cube = pool.add(ctx, &cube_v, &cube_i)?;
        let (v, i) = lanterna_passes::shapes::uv_sphere(0.8, 24, 16);
        let slice = pool.add(ctx, &v, &i)?;
        let input = pool.triangle_input(&slice)?;
        let counts = (input.triangle_count, input.vertex_count);
        let blas = AccelerationStructure::for_triangles(
            ctx,
            "slice",
            counts,
            true,
            AccelerationFlags::STATIC,
        )?;
        // A structure sized for one triangle: the cube's twelve are refused.
        let small = AccelerationStructure::for_triangles(
            ctx,
            "small",
            (1, 3),
            true,
            AccelerationFlags::STATIC,
        )?;
        let tlas =
            AccelerationStructure::for_instances(ctx, "scene", 1, AccelerationFlags::REBUILT)?;
        let place = [AccelerationInstance::new(
            &blas,
            Mat4::from_translation(Vec3::from(CENTRE)),
        )];
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        {
            let mut g = RenderGraph::new();
            let t = g.import_triangles(&pool.triangle_input(&cube)?);
            let h = g.build_bottom_levels("build small", &[(&small, t)]);
            g.output(h[0], Output::Export(None));
            let e = refusal(&mut runner, g)?;
            assert!(e.contains("sized for 1 to 1"), "{e}");
        }
        let mut g = RenderGraph::new();
        let t = g.import_triangles(&input);
        g.build_bottom_levels("build slice", &[(&blas, t)]);
        let scene = g.build_top_level("build scene", &tlas, &place);
        let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
        let frame = runner.run(g)?;
        let gpu = texels(&frame, shadow);
        drop(frame);
        runner.wait_idle()?;
        Ok(gpu)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (wrong, shadowed) = differences(&gpu, Vec3::from(CENTRE));
    assert!(shadowed > 100, "{shadowed}");
    assert!(wrong.is_empty(), "{} texels differ: {wrong:?}", wrong.len());
}

#[test]
fn a_bottom_level_refitted_to_moved_vertices_casts_their_shadow() {
    let offset = Vec3::new(0.45, -0.3, 0.0);
    let (before, after) = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let counts = ((indices.len() / 3) as u32, positions.len() as u32);
        let blas = AccelerationStructure::for_triangles(
            ctx,
            "sphere",
            counts,
            true,
            AccelerationFlags::MOVING,
        )?;
        let tlas =
            AccelerationStructure::for_instances(ctx, "scene", 1, AccelerationFlags::REBUILT)?;
        let place = [AccelerationInstance::new(
            &blas,
            Mat4::from_translation(Vec3::from(CENTRE)),
        )];
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        // A refit of a structure never built is refused when it records.
        {
            let mut g = RenderGraph::new();
            let t = g.upload_triangles("sphere", &positions, &indices);
            let h = g.refit_bottom_levels("refit sphere", &[(&blas, t)]);
            g.output(h[0], Output::Export(None));
            let e = refusal(&mut runner, g)?;
            assert!(e.contains("a refit needs a structure built before"), "{e}");
        }
        let mut frame_of = |vertices: &[[f32; 3]], refit: bool| -> lanterna::Result<Vec<u32>> {
            let mut g = RenderGraph::new();
            let t = g.upload_triangles("sphere", vertices, &indices);
            if refit {
                g.refit_bottom_levels("refit sphere", &[(&blas, t)]);
            } else {
                g.build_bottom_levels("build sphere", &[(&blas, t)]);
            }
            let scene = g.build_top_level("build scene", &tlas, &place);
            let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
            let frame = runner.run(g)?;
            Ok(texels(&frame, shadow))
        };
        let before = frame_of(&positions, false)?;
        let moved: Vec<[f32; 3]> = positions
            .iter()
            .map(|p| (Vec3::from(*p) + offset).to_array())
            .collect();
        let after = frame_of(&moved, true)?;
        runner.wait_idle()?;
        Ok((before, after))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (wrong, _) = differences(&before, Vec3::from(CENTRE));
    assert!(wrong.is_empty(), "before: {wrong:?}");
    let (wrong, shadowed) = differences(&after, Vec3::from(CENTRE) + offset);
    assert!(shadowed > 100, "{shadowed}");
    assert!(
        wrong.is_empty(),
        "after the refit: {} differ: {wrong:?}",
        wrong.len()
    );
}

#[test]
fn a_bottom_level_compacts_in_a_later_frame_and_traces_the_same() {
    let (full, compact, sizes) = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let counts = ((indices.len() / 3) as u32, positions.len() as u32);
        let blas = AccelerationStructure::for_triangles(
            ctx,
            "sphere",
            counts,
            true,
            AccelerationFlags::STATIC,
        )?;
        let tlas =
            AccelerationStructure::for_instances(ctx, "scene", 1, AccelerationFlags::REBUILT)?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let at = Mat4::from_translation(Vec3::from(CENTRE));
        let place = [AccelerationInstance::new(&blas, at)];
        assert_eq!(blas.compacted_size(), None, "nothing built yet");
        assert!(blas.compaction_target(ctx)?.is_none());
        let mut g = RenderGraph::new();
        let t = g.upload_triangles("sphere", &positions, &indices);
        g.build_bottom_levels("build sphere", &[(&blas, t)]);
        let scene = g.build_top_level("build scene", &tlas, &place);
        let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
        let full = texels(&runner.run(g)?, shadow);
        runner.wait_idle()?;
        let size = blas.compacted_size().expect("the frame finished");
        let small = blas.compaction_target(ctx)?.expect("its size is known");
        let compacted_place = [AccelerationInstance::new(&small, at)];
        // The copy, the top level of the copy and the trace in one frame.
        let mut g = RenderGraph::new();
        let copied = g.compact_bottom_level("compact sphere", &blas, &small);
        let scene = g.build_top_level("build scene", &tlas, &compacted_place);
        let shadow = shadow_of(&mut g, &pipeline, &tlas, scene);
        let plan = runner.plan(&mut g)?;
        let copy_then_build = plan.barriers[1].iter().any(|b| {
            b.src_access.contains(A::ACCELERATION_STRUCTURE_WRITE_KHR)
                && b.dst_access.contains(A::ACCELERATION_STRUCTURE_READ_KHR)
        });
        assert!(copy_then_build, "{:?}", plan.barriers[1]);
        let _ = copied;
        plan.verify(g.desc())?;
        let compact = texels(&runner.run(g)?, shadow);
        runner.wait_idle()?;
        Ok((
            full,
            compact,
            (blas.storage_size(), size, small.storage_size()),
        ))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "built {} bytes, compacted size {}, copy's storage {}",
        sizes.0, sizes.1, sizes.2
    );
    assert!(
        sizes.1 > 0 && sizes.1 <= sizes.0 && sizes.2 >= sizes.1,
        "{sizes:?}"
    );
    assert_eq!(full, compact, "the compacted copy traces another shadow");
    let (wrong, _) = differences(&full, Vec3::from(CENTRE));
    assert!(wrong.is_empty(), "{wrong:?}");
}

#[test]
fn tracing_a_structure_nothing_built_is_a_typed_error_naming_both() {
    try_with_context(Validation::Sync, |ctx| {
        let tlas = AccelerationStructure::for_instances(
            ctx,
            "unbuilt scene",
            1,
            AccelerationFlags::REBUILT,
        )?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        // Through its handle: the first pass that uses it must build it.
        let mut g = RenderGraph::new();
        let scene = g.import_acceleration_structure("scene", &tlas);
        shadow_of(&mut g, &pipeline, &tlas, scene);
        match runner.run(g).err() {
            Some(lanterna::Error::Graph(e)) => match *e {
                lanterna::GraphError::AccelerationNotBuilt { pass, structure } => assert_eq!(
                    (pass.as_str(), structure.as_str()),
                    ("shadow rays", "scene")
                ),
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
        // Bound by name without a handle, and built nowhere in the graph.
        let mut g = RenderGraph::new();
        let out = g.buffer("shadow", u64::from(N * N) * 4);
        g.add_compute_pass("bound rays").dispatch(
            Dispatch::new(&pipeline)
                .acceleration_structure("scene", &tlas)
                .storage_buffer("shadow", out)
                .groups_for(N, N),
        );
        g.output(out, Output::Readback);
        let e = runner
            .run(g)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("'bound rays'")
                && e.contains("'unbuilt scene'")
                && e.contains("build_top_level"),
            "{e}"
        );
        // A build input declared on an image is refused like any misuse.
        let mut g = RenderGraph::new();
        let img = g.image(
            "img",
            lanterna::graph::ImageInfo::new_2d(lanterna::vk::Format::R8G8B8A8_UNORM, 4, 4),
        );
        g.add_compute_pass("odd")
            .access(img, Access::AccelerationBuildRead, None);
        g.output(img, Output::Readback);
        assert!(runner.run(g).is_err());
        runner.wait_idle()?;
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

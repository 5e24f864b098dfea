//! Acceleration structures that change (issue 31), under synchronization
//! validation: a top level refitted to a moved instance, on its own and as
//! a graph pass of each frame (its scratch a transient or its own), and a
//! bottom level compacted; each casts the shadow a CPU ray-cast of the
//! moved triangles finds (the scene and the references of
//! `ray_query.rs`).

use std::sync::Arc;

use lanterna::glam::{Mat4, Vec3};
use lanterna::{AccelerationInstance, AccelerationStructure, ComputePipeline, Validation};
use lanterna_tests::try_with_context;

use super::ray_query::{differences, shadow_pipeline, sphere, trace, CENTRE, N};

#[test]
fn a_refitted_top_level_casts_the_moved_shadow() {
    let moved = Vec3::new(-0.5, 0.4, 1.0);
    let (before, after) = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let at = |c: Vec3| [AccelerationInstance::new(&blas, Mat4::from_translation(c))];
        let tlas = AccelerationStructure::top_level(ctx, "scene", &at(Vec3::from(CENTRE)))?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let before = trace(ctx, &pipeline, &tlas)?;
        tlas.refit(ctx, &at(moved))?;
        let after = trace(ctx, &pipeline, &tlas)?;
        // A refit keeps the count and the bottom levels; the errors say so.
        let two = [at(moved)[0].clone(), at(moved)[0].clone()];
        let e = tlas.refit(ctx, &two).unwrap_err().to_string();
        assert!(e.contains("keeps the count"), "{e}");
        let other = AccelerationStructure::bottom_level(ctx, "other", &positions, &indices, true)?;
        let swapped = [AccelerationInstance::new(&other, Mat4::IDENTITY)];
        let e = tlas.refit(ctx, &swapped).unwrap_err().to_string();
        assert!(e.contains("another bottom level"), "{e}");
        let e = blas.refit(ctx, &at(moved)).unwrap_err().to_string();
        assert!(e.contains("bottom level"), "{e}");
        Ok((before, after))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (wrong, _) = differences(&before, Vec3::from(CENTRE));
    assert!(wrong.is_empty(), "before the refit: {wrong:?}");
    let (wrong, shadowed) = differences(&after, moved);
    assert!(wrong.is_empty(), "after the refit: {wrong:?}");
    assert!(shadowed > 100, "{shadowed}");
    assert_ne!(before, after, "the shadow moved with the sphere");
}

#[test]
fn a_compacted_bottom_level_is_smaller_and_traces_the_same() {
    let (full, compact, sizes) = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let small = blas.compacted(ctx)?;
        let place = Mat4::from_translation(Vec3::from(CENTRE));
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let full = AccelerationStructure::top_level(
            ctx,
            "full",
            &[AccelerationInstance::new(&blas, place)],
        )?;
        let compact = AccelerationStructure::top_level(
            ctx,
            "compact",
            &[AccelerationInstance::new(&small, place)],
        )?;
        let e = full.compacted(ctx).unwrap_err().to_string();
        assert!(e.contains("top level"), "{e}");
        Ok((
            trace(ctx, &pipeline, &full)?,
            trace(ctx, &pipeline, &compact)?,
            (blas.storage_size(), small.storage_size()),
        ))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("bottom level {} bytes, compacted {}", sizes.0, sizes.1);
    assert!(sizes.1 > 0 && sizes.1 <= sizes.0, "{sizes:?}");
    assert_eq!(full, compact, "the compacted copy traces another shadow");
}

/// A frame that refits `tlas` to the sphere at `centre` in a graph pass
/// (its instances uploaded with the frame) and traces its shadow in the
/// next, the graph placing the barrier between; read back when asked.
fn refit_and_trace<'a>(
    tlas: &'a AccelerationStructure,
    blas: &Arc<AccelerationStructure>,
    pipeline: &'a ComputePipeline,
    (centre, graph_scratch): (Vec3, bool),
) -> lanterna::Result<(
    lanterna::graph::RenderGraph<'a>,
    lanterna::graph::BufferHandle,
)> {
    use lanterna::graph::{Access, Dispatch, RenderGraph};
    let mut g = RenderGraph::new();
    let place = [AccelerationInstance::new(
        blas,
        Mat4::from_translation(centre),
    )];
    let instances = g.upload("instances", tlas.refit_input(&place)?);
    let scene = g.import_acceleration_structure("scene", tlas);
    // The refit's scratch: a transient of the frame's, or the
    // structure's own.
    let scratch = graph_scratch.then(|| g.buffer("refit scratch", tlas.refit_scratch_size()));
    let mut refit = g
        .add_compute_pass("refit")
        .access(instances, Access::AccelerationBuildInput, None)
        .access(scene, Access::AccelerationBuild, None);
    if let Some(s) = scratch {
        refit = refit.access(s, Access::AccelerationScratch, None);
    }
    refit.record(move |cx| {
        let input = cx.buffer(instances)?;
        match scratch {
            Some(s) => {
                let scratch = cx.buffer(s)?;
                tlas.record_refit_with(cx.commands()?, input, scratch)
            }
            None => tlas.record_refit(cx.commands()?, input),
        }
    });
    let out = g.buffer("shadow", u64::from(N * N) * 4);
    g.add_compute_pass("shadow rays").dispatch(
        Dispatch::new(pipeline)
            .trace("scene", tlas, scene)
            .storage_buffer("shadow", out)
            .groups_for(N, N),
    );
    Ok((g, out))
}

#[test]
fn refits_on_the_graph_move_the_shadow_frame_by_frame() {
    let path = |f: usize| Vec3::new(-0.6 + 0.3 * f as f32, 0.5 - 0.2 * f as f32, 1.1);
    let frames = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let start = [AccelerationInstance::new(&blas, Mat4::IDENTITY)];
        let tlas = AccelerationStructure::top_level(ctx, "scene", &start)?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let mut runner = lanterna::graph::GraphRunner::new(ctx)?;
        // The plan: the trace waits for the refit's write of the structure.
        let (mut g, out) = refit_and_trace(&tlas, &blas, &pipeline, (path(0), true))?;
        g.output(out, lanterna::graph::Output::Export(None));
        let plan = runner.plan(&mut g)?;
        assert_eq!(plan.order.len(), 2, "the refit and the trace both run");
        let before_trace = &plan.barriers[1];
        use lanterna::vk::{AccessFlags2 as A, PipelineStageFlags2 as S};
        assert!(
            before_trace.iter().any(|b| {
                b.src_stage.contains(S::ACCELERATION_STRUCTURE_BUILD_KHR)
                    && b.src_access.contains(A::ACCELERATION_STRUCTURE_WRITE_KHR)
                    && b.dst_stage.contains(S::COMPUTE_SHADER)
                    && b.dst_access.contains(A::ACCELERATION_STRUCTURE_READ_KHR)
            }),
            "{before_trace:?}"
        );
        plan.verify(g.desc())?;
        let mut shadows = Vec::new();
        // Frames in flight back to back (the refit of one while the one
        // before may still trace), each fifth one read back.
        for f in 0..10 {
            // Even frames refit with a transient scratch, odd ones with the
            // structure's own (frames 4 and 9 are read back).
            let (mut g, out) = refit_and_trace(&tlas, &blas, &pipeline, (path(f), f % 2 == 0))?;
            let read = f % 5 == 4;
            // What the frame is for (a frame that is not read back still
            // exports the shadow, so that nothing is culled).
            g.output(
                out,
                if read {
                    lanterna::graph::Output::Readback
                } else {
                    lanterna::graph::Output::Export(None)
                },
            );
            let frame = runner.run(g)?;
            if read {
                let bytes = frame.buffer_bytes(out).expect("read back").to_vec();
                shadows.push((f, bytemuck::cast_slice::<u8, u32>(&bytes).to_vec()));
            }
        }
        runner.wait_idle()?;
        // A transient scratch smaller than the refit needs is refused
        // when recorded, with the size to give.
        let mut g = lanterna::graph::RenderGraph::new();
        let input = g.upload("instances", tlas.refit_input(&start)?);
        let scene = g.import_acceleration_structure("scene", &tlas);
        let small = g.buffer("small scratch", 16);
        {
            use lanterna::graph::Access;
            let tlas = &tlas;
            g.add_compute_pass("refit")
                .access(input, Access::AccelerationBuildInput, None)
                .access(scene, Access::AccelerationBuild, None)
                .access(small, Access::AccelerationScratch, None)
                .record(move |cx| {
                    let (i, s) = (cx.buffer(input)?, cx.buffer(small)?);
                    tlas.record_refit_with(cx.commands()?, i, s)
                });
        }
        g.output(scene, lanterna::graph::Output::Export(None));
        let refused = runner
            .run(g)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(refused.contains("refit_scratch_size"), "{refused}");
        runner.wait_idle()?;
        Ok(shadows)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(frames.len(), 2);
    for (f, gpu) in &frames {
        let (wrong, shadowed) = differences(gpu, path(*f));
        assert!(shadowed > 100, "frame {f}: {shadowed}");
        assert!(
            wrong.is_empty(),
            "frame {f}: {} texels differ: {wrong:?}",
            wrong.len()
        );
    }
    assert_ne!(frames[0].1, frames[1].1);
}

#[test]
fn moved_instances_are_the_refit_input_of_the_same_transforms() {
    try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let mut second = AccelerationInstance::new(&blas, Mat4::IDENTITY);
        (second.custom_index, second.mask, second.hit_group) = (7, 0x0f, 2);
        let built = [AccelerationInstance::new(&blas, Mat4::IDENTITY), second];
        let tlas = AccelerationStructure::top_level(ctx, "scene", &built)?;
        let moves = [
            Mat4::from_translation(Vec3::new(0.5, -0.25, 2.0)),
            Mat4::from_scale_rotation_translation(
                Vec3::splat(0.5),
                lanterna::glam::Quat::from_rotation_y(0.7),
                Vec3::X,
            ),
        ];
        let mut moved = built.clone();
        for (i, m) in moved.iter_mut().zip(moves) {
            i.transform = m;
        }
        assert_eq!(tlas.moved_input(&moves)?, tlas.refit_input(&moved)?);
        // One transform short, or not finite: refused, naming it.
        let e = tlas.moved_input(&moves[..1]).unwrap_err().to_string();
        assert!(e.contains("1 transforms"), "{e}");
        let nan = [
            moves[0],
            Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0)),
        ];
        let e = tlas.moved_input(&nan).unwrap_err().to_string();
        assert!(e.contains("transform 1 is not finite"), "{e}");
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

//! Per-pass GPU times from timestamp queries: one entry per pass that ran,
//! in execution order, measured on the device (lavapipe has timestamps),
//! validation-clean under synchronization validation; none when profiling
//! is off.

use std::time::Duration;

use lanterna::graph::{format_pass_times, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, Validation};
use lanterna_tests::try_with_context;

fn frame<'a>(size: u32) -> (RenderGraph<'a>, lanterna::graph::ImageHandle) {
    let mut g = RenderGraph::new();
    let a = g.image(
        "a",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, size, size),
    );
    let b = g.image(
        "b",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, size, size),
    );
    g.add_transfer_pass("clear a")
        .copy_dst(a)
        .record(move |cx| {
            let image = cx.image(a)?;
            cx.commands()?
                .clear_color_image(image, [1.0, 0.0, 0.0, 1.0]);
            Ok(())
        });
    // Culled: nothing reads what it writes.
    let unused = g.image(
        "unused",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4),
    );
    g.add_pass("culled")
        .write_color(unused, LoadOp::Clear([0.0; 4]));
    g.add_transfer_pass("copy a to b")
        .copy_src(a)
        .copy_dst(b)
        .record(move |cx| {
            let (src, dst) = (cx.image(a)?, cx.image(b)?);
            cx.commands()?.blit_image(src, dst)
        });
    g.add_pass("draw over b").write_color(b, LoadOp::Load);
    g.output(b, Output::Readback);
    (g, b)
}

#[test]
fn each_pass_that_ran_has_its_gpu_time() {
    let (times, off) = try_with_context(Validation::Sync, |ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        let (g, _) = frame(64);
        runner.run(g)?;
        let off = runner.pass_times().map(|t| t.len());
        assert!(runner.set_profiling(true), "lavapipe has timestamps");
        let mut times = Vec::new();
        for size in [64, 1024, 64] {
            let (g, b) = frame(size);
            let image = runner.run(g)?.rgba8(b)?;
            assert_eq!(image.get_pixel(1, 1).0, [255, 0, 0, 255]);
            times.push(
                runner
                    .pass_times()
                    .expect("a profiled frame finished")
                    .to_vec(),
            );
        }
        Ok((times, off))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(off, None, "no times without profiling");
    for t in &times {
        let names: Vec<&str> = t.iter().map(|p| p.pass.as_str()).collect();
        assert_eq!(names, ["clear a", "copy a to b", "draw over b"]);
        let total: Duration = t.iter().map(|p| p.gpu).sum();
        assert!(
            total > Duration::ZERO && total < Duration::from_secs(10),
            "{t:?}"
        );
    }
    // A 1024² clear and blit take longer than a 64² one.
    let clear = |i: usize| times[i][0].gpu + times[i][1].gpu;
    assert!(clear(1) > clear(0) && clear(1) > clear(2), "{times:?}");
    let table = format_pass_times(&times[1]);
    assert!(table.starts_with("pass") && table.contains("copy a to b") && table.contains("total"));
}

/// The first frame of a plan is marked as warm-up (one-time costs in its
/// times); later frames of that plan are not, and the table says so.
#[test]
fn the_first_frame_of_a_plan_is_marked_warm_up() {
    let marks = try_with_context(Validation::Off, |ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        assert!(runner.set_profiling(true));
        let mut marks = Vec::new();
        for size in [64, 64, 32, 64] {
            let (g, b) = frame(size);
            runner.run(g)?.rgba8(b)?;
            let times = runner.pass_times().expect("timed");
            marks.push(times.iter().all(|t| t.warm_up));
            let table = format_pass_times(times);
            assert_eq!(
                table.contains("first frame of its plan"),
                *marks.last().unwrap()
            );
        }
        Ok(marks)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(marks, [true, false, true, false]);
}

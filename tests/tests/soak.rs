//! The soak test: 10,000 frames of the deferred sample, the graph rebuilt
//! every frame, two frames in flight, with the validation layer on. After
//! a warm-up of 1,000 frames nothing grows: resident memory stays within
//! 1 %, and the live objects (handles on the device, allocations, retained
//! descriptor pools) are the same at frame 1,000 and 10,000. A binary of
//! its own, so that its resident memory is its alone; about 10 s in a
//! debug build (the dependencies build optimized), so ci/test runs it with
//! the other tests, without a release build of its own.

use lanterna::graph::GraphRunner;
use lanterna::Validation;
use lanterna_passes::Deferred;
use lanterna_tests::try_with_context;

/// Resident set size in bytes, from /proc/self/statm.
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn ten_thousand_frames_grow_nothing() {
    let frames: u64 = std::env::var("LANTERNA_SOAK_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let (at_warm, at_end) = try_with_context(Validation::On, |ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let count = |runner: &GraphRunner| {
            (
                ctx.live_handles(),
                ctx.live_allocations(),
                runner.retained_descriptor_pools(),
            )
        };
        let mut warm = None;
        let start = std::time::Instant::now();
        for frame in 1..=frames {
            // Rebuilt every frame; two sizes alternate every 100 frames so
            // transients are also re-made and plans found again.
            let size = if (frame / 100) % 2 == 0 { 32 } else { 48 };
            let (g, _) = deferred.frame(ctx, size, size);
            runner.run(g)?;
            if frame == frames / 10 {
                runner.wait_idle()?;
                warm = Some((rss(), count(&runner)));
            }
        }
        runner.wait_idle()?;
        let end = (rss(), count(&runner));
        println!(
            "soak: {frames} frames in {:.1} s; at frame {}: {:?}; at the end: {end:?}",
            start.elapsed().as_secs_f64(),
            frames / 10,
            warm
        );
        Ok((warm.unwrap(), end))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (rss_warm, objects_warm) = at_warm;
    let (rss_end, objects_end) = at_end;
    assert_eq!(
        objects_warm, objects_end,
        "live objects (handles, allocations, pools)"
    );
    let growth = (rss_end as f64 - rss_warm as f64) / rss_warm as f64;
    assert!(
        growth.abs() < 0.01,
        "resident memory {rss_warm} → {rss_end} bytes ({:+.2} %)",
        growth * 100.0
    );
}

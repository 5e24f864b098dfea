//! The raw-ash baseline draws the very image Lanterna's path draws, so the
//! benchmark compares equal work: with the generic shaders and with the
//! variant specialized for the scene, which agree within 1/255.

use std::time::{Duration, Instant};

use lanterna_passes::lighting::Shading;

fn render(dir: &std::path::Path, shading: Shading) -> image::RgbaImage {
    let (fw, raw) = (
        dir.join(format!("fw-{shading:?}.png")),
        dir.join(format!("raw-{shading:?}.png")),
    );
    let ctx = lanterna::Context::new().unwrap();
    let options = lanterna_cli::bench_lit::BenchOptions {
        frames: 1,
        out: Some(&fw),
        shading,
        profile: true,
    };
    let report =
        lanterna_cli::bench_lit::run(&ctx, Instant::now(), Duration::ZERO, options).unwrap();
    assert_eq!(report.frames.len(), 1);
    // The one pass, timed on the device; the start-up steps, in order.
    assert_eq!(report.pass_times.len(), 1, "{:?}", report.pass_times);
    assert_eq!(report.pass_times[0].pass, "forward");
    assert!(report.pass_times[0].gpu > Duration::ZERO);
    let steps: Vec<&str> = report.startup.iter().map(|(s, _)| s.as_str()).collect();
    assert!(steps[0].starts_with("context: instance"), "{steps:?}");
    assert!(
        steps.iter().any(|s| s.starts_with("plan and pipelines")),
        "{steps:?}"
    );
    assert!(
        steps.last().unwrap().starts_with("first frame"),
        "{steps:?}"
    );
    let log = ctx.validation_log();
    drop(ctx);
    log.check_clean().unwrap();
    lanterna_cli::bench_lit::run_baseline(Instant::now(), 1, Some(&raw), shading).unwrap();
    let a = image::open(&fw).unwrap().into_rgba8();
    let b = image::open(&raw).unwrap().into_rgba8();
    assert_eq!(a.dimensions(), (1920, 1080));
    assert!(
        a == b,
        "the baseline's image differs from Lanterna's ({shading:?})"
    );
    let lit = a.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
    assert!(
        lit > (1920 * 1080) / 10,
        "spheres are drawn ({lit} lit pixels)"
    );
    a
}

#[test]
fn the_raw_ash_baseline_renders_the_same_lit_spheres_image() {
    let dir = std::env::temp_dir().join(format!("lanterna-baseline-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let specialized = render(&dir, Shading::Specialized);
    let generic = render(&dir, Shading::Generic);
    let worst = specialized
        .pixels()
        .zip(generic.pixels())
        .flat_map(|(a, b)| (0..4).map(move |c| a.0[c].abs_diff(b.0[c])))
        .max()
        .unwrap();
    assert!(worst <= 1, "specialized and generic differ by {worst}/255");
    let _ = std::fs::remove_dir_all(&dir);
}

/// many-draws: Lanterna's three ways of feeding per-draw data (declared
/// draws with push constants, the record closure, per-draw uniforms), on
/// one and on two recording threads, draw the raw-ash baseline's image
/// byte for byte.
#[test]
fn the_raw_ash_baseline_renders_the_same_many_draws_image() {
    use lanterna_cli::bench_many::{run, run_baseline, ManyOptions, Twin};
    use lanterna_passes::many_draws::{Feed, View};
    let dir = std::env::temp_dir().join(format!("lanterna-many-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let raw = dir.join("raw.png");
    fn options(feed: Feed, threads: usize, out: &std::path::Path) -> ManyOptions<'_> {
        ManyOptions {
            draws: 2500,
            passes: 3,
            frames: 2,
            feed,
            view: View::All,
            threads: Some(threads),
            out: Some(out),
        }
    }
    run_baseline(
        Instant::now(),
        options(Feed::Declared, 1, &raw),
        Twin::RawAsh,
    )
    .unwrap();
    let expected = image::open(&raw).unwrap().into_rgba8();
    let lit = expected
        .pixels()
        .filter(|p| p.0 != [13, 13, 20, 255])
        .count();
    assert!(lit > 256 * 256 / 4, "cubes are drawn ({lit} lit pixels)");
    let ctx = lanterna::Context::new().unwrap();
    for (feed, threads) in [
        (Feed::Declared, 1),
        (Feed::Declared, 2),
        (Feed::Closure, 1),
        (Feed::Uniform, 2),
    ] {
        let path = dir.join(format!("{}-{threads}.png", feed.name()));
        let report = run(&ctx, options(feed, threads, &path)).unwrap();
        assert_eq!(report.counts.map(|c| c.draws), Some(2500));
        let image = image::open(&path).unwrap().into_rgba8();
        assert!(
            image == expected,
            "{} on {threads} thread(s) differs from the baseline",
            feed.name()
        );
    }
    // GPU-driven (issue 30), in the view of a quarter of the grid: the
    // raw-ash indirect twins and Lanterna's indirect feeds draw the
    // per-draw twin's picture.
    fn quarter(feed: Feed, out: &std::path::Path) -> ManyOptions<'_> {
        ManyOptions {
            view: View::Quarter,
            ..options(feed, 1, out)
        }
    }
    let per_draw = dir.join("raw-quarter.png");
    run_baseline(
        Instant::now(),
        quarter(Feed::Declared, &per_draw),
        Twin::RawAsh,
    )
    .unwrap();
    let expected = image::open(&per_draw).unwrap().into_rgba8();
    for twin in [Twin::Indirect, Twin::IndirectFrustum] {
        let path = dir.join(format!("{}.png", twin.name()));
        run_baseline(Instant::now(), quarter(Feed::Declared, &path), twin).unwrap();
        let image = image::open(&path).unwrap().into_rgba8();
        assert!(
            image == expected,
            "{} differs from the per-draw twin",
            twin.name()
        );
    }
    for feed in [Feed::Indirect, Feed::IndirectFrustum] {
        let path = dir.join(format!("{}-quarter.png", feed.name()));
        let report = run(&ctx, quarter(feed, &path)).unwrap();
        let image = image::open(&path).unwrap().into_rgba8();
        assert!(
            image == expected,
            "{} differs from the baseline",
            feed.name()
        );
        let c = report.counts.unwrap();
        assert_eq!(
            (c.draws, c.indirect_draws),
            (0, 1),
            "one indirect draw: {c:?}"
        );
    }
    let log = ctx.validation_log();
    drop(ctx);
    log.check_clean().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

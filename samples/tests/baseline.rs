//! The raw-ash baseline draws the very image Lanterna's path draws, so the
//! benchmark compares equal work.

use std::time::Instant;

#[test]
fn the_raw_ash_baseline_renders_the_same_lit_spheres_image() {
    let dir = std::env::temp_dir().join(format!("lanterna-baseline-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (fw, raw) = (dir.join("fw.png"), dir.join("raw.png"));
    let ctx = lanterna::Context::new().unwrap();
    let report = lanterna_samples::bench_lit::run(&ctx, Instant::now(), 1, Some(&fw)).unwrap();
    assert_eq!(report.frames.len(), 1);
    let log = ctx.validation_log();
    drop(ctx);
    log.check_clean().unwrap();
    lanterna_samples::bench_lit::run_baseline(Instant::now(), 1, Some(&raw)).unwrap();
    let a = image::open(&fw).unwrap().into_rgba8();
    let b = image::open(&raw).unwrap().into_rgba8();
    assert_eq!(a.dimensions(), (1920, 1080));
    assert!(a == b, "the baseline's image differs from Lanterna's");
    let lit = a.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
    assert!(
        lit > (1920 * 1080) / 10,
        "spheres are drawn ({lit} lit pixels)"
    );
}

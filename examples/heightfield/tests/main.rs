//! The downstream example, run as a user runs it and checked by pixels:
//! the lit terrain against docs/lighting.md's equation on the CPU, the tint against
//! the palette's formula, and the binary's PNG against the library's frame,
//! all under synchronization validation.

use heightfield::{checker, expected_lit, model_footprint, pixel_ground, Heightfield};
use lanterna_tests::with_context_sync;

const SIZE: u32 = 96;

/// Three frames on the application's one runner; they must agree.
fn frame() -> heightfield::Frame {
    with_context_sync(|ctx| {
        let mut app = Heightfield::new(ctx, SIZE, SIZE)?;
        let first = app.render()?;
        for _ in 0..2 {
            let again = app.render()?;
            assert_eq!(again.graded, first.graded, "a later frame differs");
        }
        Ok(first)
    })
}

#[test]
fn the_lit_terrain_matches_the_cpu_and_the_tint_matches_the_palette() {
    let frame = frame();
    let mut worst = 0.0f32;
    let mut sum = 0.0f32;
    let mut off = 0;
    let (lo, hi) = model_footprint();
    // Where the model stands (with a pixel's margin for its edges) the CPU's
    // terrain does not apply; well inside, the model must show.
    let margin = 2.0 * 2.0 / SIZE as f32;
    let (mut on_model, mut model_pixels, mut terrain_pixels) = (0, 0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let got = frame.lit.get_pixel(x, y).0;
            let want = expected_lit(x, y, SIZE, SIZE);
            let (gx, gz) = pixel_ground(x, y, SIZE, SIZE);
            let inside =
                |m: f32| gx > lo[0] - m && gx < hi[0] + m && gz > lo[1] - m && gz < hi[1] + m;
            let err_now = (0..3)
                .map(|c| (got[c] as f32 / 255.0 - want[c]).abs())
                .fold(0.0, f32::max);
            if inside(margin) {
                if inside(-margin) {
                    model_pixels += 1;
                    on_model += (err_now > 4.0 / 255.0) as u32;
                }
                continue;
            }
            terrain_pixels += 1;
            // The mesh interpolates normals between 64×64 vertices; the CPU
            // uses the terrain's exact normal (measured: worst 0.55/255).
            let err = (0..3)
                .map(|c| (got[c] as f32 / 255.0 - want[c]).abs())
                .fold(0.0, f32::max);
            worst = worst.max(err);
            sum += err;
            if err > 2.0 / 255.0 {
                off += 1;
            }
            // The tint: lit × checker, per channel, within rounding.
            let tint = checker(x, y);
            let graded = frame.graded.get_pixel(x, y).0;
            for c in 0..3 {
                let expect = got[c] as f32 * tint[c];
                assert!(
                    (graded[c] as f32 - expect).abs() <= 1.0,
                    "graded pixel ({x}, {y}) channel {c}: {} against {expect}",
                    graded[c]
                );
            }
            assert_eq!(graded[3], 255);
        }
    }
    let mean = sum / terrain_pixels as f32;
    // The box's footprint is turned, so its bounding rectangle's corners are
    // terrain: most of it, not all, is the model.
    eprintln!("model: {on_model} of the {model_pixels} pixels inside its footprint show it");
    assert!(model_pixels > 50, "{model_pixels}");
    assert!(
        on_model * 10 > model_pixels * 6,
        "{on_model} of {model_pixels}"
    );
    eprintln!(
        "lit terrain against the CPU: worst {:.2}/255, mean {:.3}/255, {off} pixels past 2/255",
        worst * 255.0,
        mean * 255.0
    );
    assert!(worst <= 1.0 / 255.0, "worst {:.2}/255", worst * 255.0);
    assert_eq!(off, 0, "{off} pixels past 2/255");
    // Not flat: the terrain's slopes shade it (a missing normal or light
    // would give one color).
    let greens: Vec<u8> = frame.lit.pixels().map(|p| p.0[1]).collect();
    let (lo, hi) = (greens.iter().min().unwrap(), greens.iter().max().unwrap());
    assert!(hi - lo > 40, "green spans {lo}..{hi}");
}

#[test]
fn the_binary_writes_the_frame_the_library_renders() {
    let dir = std::env::temp_dir().join(format!("heightfield-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("heightfield.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_heightfield"))
        .args(["--out", out.to_str().unwrap(), "--size", &SIZE.to_string()])
        .env("LANTERNA_VALIDATION", "sync")
        .status()
        .expect("the heightfield binary runs");
    assert!(status.success(), "{status}");
    let written = lanterna::image::open(&out).unwrap().to_rgba8();
    assert_eq!(written, frame().graded);
    let _ = std::fs::remove_dir_all(&dir);
    // Bad arguments are a usage error, not a panic.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_heightfield"))
        .args(["--size", "zero"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--size"));
}

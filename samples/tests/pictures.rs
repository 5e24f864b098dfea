//! What the teaching samples show (issue 14, item 5): strip-vs-list colours
//! each triangle and draws the strips' vertex order with the restart's cut;
//! deferred lights its scene with dozens of coloured point lights.

use std::process::Command;

/// Runs sample `bin` with `args` and `--out` a PNG named `name`,
/// validation on; returns the picture and what it printed.
fn run_sample(bin: &str, args: &[&str], name: &str) -> (image::RgbaImage, String) {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("pictures");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join(name);
    let run = Command::new(bin)
        .args(args)
        .arg("--out")
        .arg(&out)
        .env("LANTERNA_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let image = image::open(&out).unwrap().into_rgba8();
    (image, String::from_utf8_lossy(&run.stdout).into_owned())
}

#[test]
fn strip_vs_list_shows_every_triangle_and_the_restart_cut() {
    let (image, _) = run_sample(
        env!("CARGO_BIN_EXE_strip-vs-list"),
        &["--height", "128"],
        "strip-vs-list.png",
    );
    assert_eq!((image.width(), image.height()), (384, 128));
    let colours = |x0: u32| {
        let mut set = std::collections::HashSet::new();
        let mut white = 0;
        for y in 0..128 {
            for x in x0..x0 + 128 {
                let p = image.get_pixel(x, y).0;
                if p[..3].iter().all(|&c| c > 240) {
                    white += 1;
                } else if p[..3].iter().any(|&c| c > 100) {
                    set.insert([p[0] / 16, p[1] / 16, p[2] / 16]);
                }
            }
        }
        (set.len(), white)
    };
    // Strip and list: four triangles, four colours, white edges.
    for panel in [0, 128] {
        let (n, white) = colours(panel);
        assert!(n >= 4, "panel at {panel}: {n} colours");
        assert!(white > 50, "panel at {panel}: {white} edge pixels");
    }
    // The restart panel: two strips side by side, nothing drawn between
    // them where the restart cut the line.
    let gap = (256 + 62..256 + 66)
        .flat_map(|x| (0..128).map(move |y| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[..3].iter().any(|&c| c > 100))
        .count();
    assert_eq!(gap, 0, "the restart cuts the strips apart");
    assert!(colours(256).0 >= 4);
}

#[test]
fn deferred_lights_its_spheres_with_dozens_of_coloured_lights() {
    let (image, stdout) = run_sample(
        env!("CARGO_BIN_EXE_deferred"),
        &["--width", "160", "--height", "120"],
        "deferred.png",
    );
    assert!(stdout.contains("48 point lights"), "{stdout}");
    // Light of many hues: pixels whose dominant channel differs, in
    // several distinct mixes.
    let mut hues = std::collections::HashSet::new();
    for p in image.pixels().filter(|p| p.0[..3].iter().any(|&c| c > 60)) {
        let max = *p.0[..3].iter().max().unwrap() as f32;
        hues.insert([p[0], p[1], p[2]].map(|c| (c as f32 / max * 3.0).round() as u8));
    }
    assert!(hues.len() >= 8, "{} hues", hues.len());
}

#[test]
fn the_showcase_sets_the_ambient_models_side_by_side_the_pbr_grid_and_ray_traced_light_below() {
    let (image, _) = run_sample(
        env!("CARGO_BIN_EXE_showcase"),
        &["--panel", "96"],
        "showcase.png",
    );
    assert_eq!((image.width(), image.height()), (384, 216));
    // Top row: the constant and hemispheric panels are black above the
    // floor; the SH and cubemap ones show their sky there.
    let top = |panel: u32| image.get_pixel(panel * 96 + 48, 2).0;
    for panel in [0, 1] {
        assert!(top(panel)[..3].iter().all(|&c| c < 10), "{:?}", top(panel));
    }
    for panel in [2, 3] {
        let p = top(panel);
        assert!(p[2] > 120 && p[2] > p[0], "panel {panel}: {p:?}");
    }
    // Middle row: the grid's spheres in their gold base colour, in every
    // panel (one an ambient model: no cell is left empty).
    for panel in 0..4u32 {
        let gold = (panel * 96..panel * 96 + 96)
            .flat_map(|x| (72..144).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let p = image.get_pixel(x, y).0;
                p[0] > 90 && p[1] > 50 && p[2] < p[1] && p[1] < p[0]
            })
            .count();
        assert!(gold > 100, "panel {panel}: {gold} gold pixels");
    }
    // Third row: ray-traced shadows and occlusion only take light away,
    // and take some (the floor under and beside the balls).
    let luma = |x: u32, y: u32| {
        image.get_pixel(x, y).0[..3]
            .iter()
            .map(|&c| u32::from(c))
            .sum::<u32>()
    };
    for panel in [1, 2, 3] {
        let (mut darker, mut lighter) = (0, 0);
        for y in 144..216 {
            for x in 0..96 {
                let (plain, traced) = (luma(x, y), luma(panel * 96 + x, y));
                darker += usize::from(traced + 9 < plain);
                lighter += usize::from(traced > plain + 9);
            }
        }
        assert!(
            darker > 40 && lighter == 0,
            "panel {panel}: {darker} darker, {lighter} lighter"
        );
    }
}

#[test]
fn temporal_accumulation_converges_to_smoother_edges_than_its_first_frame() {
    let (image, printed) = run_sample(
        env!("CARGO_BIN_EXE_temporal"),
        &["--width", "160", "--height", "120", "--frames", "16"],
        "temporal.png",
    );
    assert_eq!((image.width(), image.height()), (160, 120));
    // "… frame 1 0.0387, frame 16 0.0079 (20 % of frame 1's)"
    let number_after = |key: &str| -> f64 {
        let at = printed.find(key).unwrap_or_else(|| panic!("{printed}")) + key.len();
        printed[at..]
            .split(|c: char| c == ',' || c.is_whitespace())
            .find(|s| !s.is_empty())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("{printed}"))
    };
    let (first, last) = (number_after("frame 1 "), number_after("frame 16 "));
    assert!(first > 0.01, "frame 1 is aliased: {printed}");
    assert!(last < 0.5 * first, "{printed}");
    // Spheres were drawn: red dominates where they are.
    let red = image
        .pixels()
        .filter(|p| p[0] > 100 && p[0] as u16 > 2 * p[2] as u16)
        .count();
    assert!(red > 2000, "{red} red pixels");
}

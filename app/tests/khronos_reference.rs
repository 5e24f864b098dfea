//! The Khronos glTF Sample Renderer as a reference in CI: every model of
//! ../shared/gltf-conformance rendered as `../shared/khronos-reference`
//! renders it (the same camera, the same sky, 640 × 400, tone map none,
//! 4× MSAA), compared by FLIP with that renderer's image committed in
//! tests/goldens/khronos/ (re-encoded from its pow(1/2.2) output to the
//! exact sRGB curve). Issue 20's targets: every model within 0.06, the
//! median within 0.035. No browser is needed: the references were rendered
//! once with run_all.sh. `LANTERNA_SAVE_IMAGES=1` keeps the renders in
//! target/test-images/khronos-NAME.png.

use std::path::PathBuf;

use lanterna_app::reference::{self, gamma22_to_srgb, mean_abs_difference, read_views};

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Each half's FLIP per model, for the median over all 18 (checked by
/// whichever half ends last).
static RESULTS: std::sync::Mutex<Vec<(String, f32)>> = std::sync::Mutex::new(Vec::new());

/// Renders the models whose place in the views' list is `half` modulo 2
/// (the halves run as two tests, in parallel, on contexts of their own)
/// and checks each within 0.06; the half that ends second checks the
/// median of all within 0.035.
fn check_half(half: usize) {
    let folder = workspace().join("tests/goldens/khronos");
    let models = workspace().join("../shared/gltf-conformance");
    let views = read_views(&folder).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(views.len(), 18, "one view per conformance model");
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::On),
    )
    .unwrap();
    let sky = lanterna_scene::FilteredEnvironment::new(
        &ctx,
        &reference::read_environment(&folder).unwrap_or_else(|e| panic!("{e}")),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let log = ctx.validation_log();
    let mut results = Vec::new();
    for v in views.iter().skip(half).step_by(2) {
        let ours = v
            .render(&ctx, &models, &sky)
            .unwrap_or_else(|e| panic!("{}: {e}", v.name));
        lanterna_tests::golden::save_for_inspection(&format!("khronos-{}", v.name), &ours);
        let png = folder.join(format!("{}.png", v.name));
        let theirs = gamma22_to_srgb(
            &image::open(&png)
                .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
                .to_rgba8(),
        );
        let flip = reference::flip(&theirs, &ours).unwrap_or_else(|e| panic!("{}: {e}", v.name));
        let mad = mean_abs_difference(&theirs, &ours);
        println!("{:<28} FLIP {flip:.4}  MAD {mad:.2}", v.name);
        results.push((v.name.clone(), flip));
    }
    drop(sky);
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    let over: Vec<_> = results.iter().filter(|r| r.1 > 0.06).collect();
    assert!(over.is_empty(), "FLIP over 0.06: {over:?}");
    let all = {
        let mut all = RESULTS.lock().unwrap_or_else(|e| e.into_inner());
        all.extend(results);
        all.clone()
    };
    if all.len() == views.len() {
        let mut flips: Vec<f32> = all.iter().map(|r| r.1).collect();
        flips.sort_by(f32::total_cmp);
        let median = flips[flips.len() / 2];
        println!(
            "median FLIP {median:.4}, largest {:.4}",
            flips[flips.len() - 1]
        );
        assert!(median <= 0.035, "median FLIP {median} over 0.035");
    }
}

#[test]
fn conformance_models_match_the_khronos_sample_renderer_by_flip() {
    check_half(0);
}

#[test]
fn conformance_models_match_the_khronos_sample_renderer_by_flip_the_other_half() {
    check_half(1);
}

#[test]
fn the_reference_encoding_is_undone_exactly_at_the_ends_and_the_middle() {
    let mut i = image::RgbaImage::new(1, 1);
    i.put_pixel(0, 0, image::Rgba([0, 255, 186, 255]));
    let o = gamma22_to_srgb(&i);
    // 186/255 under pow(2.2) is 0.4995 linear, which sRGB writes as 187.
    assert_eq!(o.get_pixel(0, 0).0, [0, 255, 187, 255]);
}

#[test]
fn a_reference_folder_with_bad_views_is_an_error_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("lanterna-reference-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("views.json"),
        r#"[{"name": "A", "file": "a.gltf", "eye": [0, 0], "target": [0, 0, 0], "yfov": 1, "znear": 0.1, "zfar": 10}]"#,
    )
    .unwrap();
    let e = read_views(&dir).unwrap_err().to_string();
    assert!(
        e.contains("views.json") && e.contains("'eye' is not three numbers"),
        "{e}"
    );
}

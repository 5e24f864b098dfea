//! The Khronos glTF test models in ../shared/gltf-conformance, rendered as
//! the viewer renders them (front view, sRGB image) under synchronization
//! validation, each checked against what its README says a correct render
//! shows and against a golden image (tests/goldens/gltf-NAME.png).

use std::path::PathBuf;

use lanterna_scene::gltf_model::{load_with, LoadOptions, Model};
use lanterna_scene::view::{render, Orbit, View};
use lanterna_tests::compare::Tolerance;
use lanterna_tests::golden::{assert_golden, save_for_inspection};

const SIZE: u32 = 192;

/// The model file of conformance folder `name`.
pub(crate) fn model_path(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/gltf-conformance")
        .join(name);
    for variant in ["glTF-Binary", "glTF-Embedded", "glTF"] {
        if let Ok(entries) = std::fs::read_dir(dir.join(variant)) {
            let mut files: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "glb" || x == "gltf"))
                .collect();
            files.sort();
            if let Some(f) = files.into_iter().next() {
                return f;
            }
        }
    }
    panic!("no model in {}", dir.display())
}

fn load_model(name: &str, scene: Option<usize>) -> Model {
    load_with(
        &model_path(name),
        LoadOptions {
            scene,
            ..LoadOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Renders `model` with `view` under synchronization validation; a
/// validation message fails the test.
fn draw_view(model: &Model, view: &View) -> image::RgbaImage {
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let image = render(&ctx, model, view, (SIZE, SIZE)).unwrap_or_else(|e| panic!("{e}"));
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    image
}

/// The model seen from the front (the self-checking models face +Z).
fn draw(model: &Model) -> image::RgbaImage {
    let view = View::framing_from(
        model,
        SIZE,
        SIZE,
        Orbit {
            azimuth: 0.0,
            elevation: 0.0,
            distance: None,
        },
    );
    draw_view(model, &view)
}

/// Renders conformance model `name` from the front, checks it against its
/// golden (FLIP, as lavapipe's rasterization may move an edge) and returns
/// it.
fn golden(name: &str) -> (Model, image::RgbaImage) {
    let model = load_model(name, None);
    let image = draw(&model);
    save_for_inspection(&format!("gltf-{name}"), &image);
    assert_golden(&format!("gltf-{name}"), &image, FLIP);
    (model, image)
}

const FLIP: Tolerance = Tolerance::Flip {
    mean: 0.01,
    percentile: 0.99,
    at_percentile: 0.2,
};

/// Pixels that are the test models' failure red: a saturated red with
/// little green and blue.
fn red_marks(image: &image::RgbaImage) -> usize {
    image
        .pixels()
        .filter(|p| p[0] > 150 && p[1] < 70 && p[2] < 70)
        .count()
}

/// Pixels that are clearly lit (not the black background).
fn drawn(image: &image::RgbaImage) -> usize {
    image
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c > 24))
        .count()
}

#[test]
fn alpha_blend_mode_test_shows_no_red_marks() {
    // OPAQUE ignoring alpha, MASK with the default and given cutoffs and
    // BLEND each hide a red X behind a green check when done right.
    let (_, image) = golden("AlphaBlendModeTest");
    assert_eq!(
        red_marks(&image),
        0,
        "a red X shows: an alpha mode is wrong"
    );
    assert!(drawn(&image) > 2000);
}

#[test]
fn texture_settings_test_shows_no_red_marks() {
    // doubleSided, CLAMP_TO_EDGE, REPEAT and MIRRORED_REPEAT: each wrong
    // choice shows a red X or a red block.
    let (_, image) = golden("TextureSettingsTest");
    assert_eq!(
        red_marks(&image),
        0,
        "a sampler wrap or doubleSided is wrong"
    );
    let green = image
        .pixels()
        .filter(|p| p[1] > 150 && p[0] < 100 && p[2] < 100)
        .count();
    assert!(
        green > 300,
        "the green checks and bars show ({green} pixels)"
    );
}

#[test]
fn negative_scale_test_shows_no_red_marks() {
    let (model, image) = golden("NegativeScaleTest");
    assert!(model.primitives.iter().any(|p| p.mirrored));
    assert_eq!(red_marks(&image), 0, "a mirrored node lost its front faces");
}

#[test]
fn vertex_color_test_multiplies_color_0() {
    // Ignoring COLOR_0 shows cyan, magenta and yellow X's over the top row's
    // checks: pixels with two channels high and the third low.
    let (_, image) = golden("VertexColorTest");
    let mixed = image
        .pixels()
        .filter(|p| {
            let high = p.0[..3].iter().filter(|&&c| c > 170).count();
            let low = p.0[..3].iter().filter(|&&c| c < 60).count();
            high == 2 && low == 1
        })
        .count();
    assert!(
        mixed < 20,
        "{mixed} cyan/magenta/yellow pixels: COLOR_0 ignored"
    );
}

#[test]
fn box_vertex_colors_are_interpolated() {
    let (_, image) = golden("BoxVertexColors");
    // Many distinct hues where a box without its colours is one grey.
    let mut hues = std::collections::HashSet::new();
    for p in image.pixels().filter(|p| p.0[..3].iter().any(|&c| c > 24)) {
        hues.insert((p[0] / 32, p[1] / 32, p[2] / 32));
    }
    assert!(hues.len() > 20, "{} colours", hues.len());
}

#[test]
fn texture_coordinate_test_puts_uv_0_0_top_left() {
    let (_, image) = golden("TextureCoordinateTest");
    let at = |fx: f32, fy: f32| {
        image
            .get_pixel((fx * SIZE as f32) as u32, (fy * SIZE as f32) as u32)
            .0
    };
    let is = |p: [u8; 4], r: bool, g: bool, b: bool| {
        (p[0] > 150) == r && (p[1] > 150) == g && (p[2] > 150) == b
    };
    // Yellow top left, orange-red top right, blue bottom left, green bottom
    // right (the README's screenshot).
    assert!(
        is(at(0.22, 0.25), true, true, false),
        "{:?}",
        at(0.22, 0.25)
    );
    assert!(
        at(0.78, 0.25)[0] > 150 && at(0.78, 0.25)[2] < 80,
        "{:?}",
        at(0.78, 0.25)
    );
    assert!(
        at(0.22, 0.75)[2] > 150 && at(0.22, 0.75)[0] < 80,
        "{:?}",
        at(0.22, 0.75)
    );
    assert!(
        is(at(0.78, 0.75), false, true, false),
        "{:?}",
        at(0.78, 0.75)
    );
}

#[test]
fn texture_transform_test_applies_offsets() {
    // The top row: UV (0,0)-(0.5,0.5) offset by (0.5,0), (0,0.5), (0.5,0.5);
    // "a yellow image indicates that offset was not applied".
    let (model, image) = golden("TextureTransformTest");
    assert!(model.primitives.iter().any(|p| p
        .material
        .textures
        .iter()
        .flatten()
        .any(|t| t.transform != lanterna::glam::Mat3::IDENTITY)));
    let yellow = image
        .pixels()
        .filter(|p| p[0] > 170 && p[1] > 170 && p[2] < 80)
        .count();
    assert!(
        yellow < 40,
        "{yellow} yellow pixels: an offset was not applied"
    );
}

#[test]
fn multi_uv_test_reads_texcoord_1() {
    let (model, image) = golden("MultiUVTest");
    assert!(model.primitives.iter().any(|p| p
        .material
        .textures
        .iter()
        .flatten()
        .any(|t| t.tex_coord == 1)));
    // The two textures (one per uv set) both show: the yellow-green logo
    // and its background differ.
    assert!(drawn(&image) > 5000);
}

#[test]
fn unlit_test_is_flat_base_color() {
    let (model, image) = golden("UnlitTest");
    assert!(model.primitives.iter().all(|p| p.material.unlit));
    // Every pixel of each shape is one colour: no light term changes it.
    let mut colors = std::collections::HashMap::new();
    for p in image.pixels().filter(|p| p.0[..3].iter().any(|&c| c > 24)) {
        *colors
            .entry((p[0] / 8, p[1] / 8, p[2] / 8))
            .or_insert(0usize) += 1;
    }
    let mut counts: Vec<usize> = colors.values().copied().collect();
    counts.sort_unstable_by(|a, b| b.cmp(a));
    let total: usize = counts.iter().sum();
    assert!(
        counts.iter().take(2).sum::<usize>() * 100 > total * 95,
        "the two shapes are not flat: {counts:?}"
    );
}

#[test]
fn emissive_strength_test_gets_brighter_left_to_right() {
    let (model, _) = golden("EmissiveStrengthTest");
    let mut strengths: Vec<f32> = model
        .primitives
        .iter()
        .map(|p| p.material.emissive.max_element())
        .collect();
    strengths.sort_by(f32::total_cmp);
    strengths.dedup();
    // The cubes' emissive factors × KHR_materials_emissive_strength go above 1.
    assert!(
        strengths.last().copied().unwrap_or(0.0) > 1.5,
        "{strengths:?}"
    );
}

#[test]
fn simple_sparse_accessor_moves_the_vertices() {
    let (model, image) = golden("SimpleSparseAccessor");
    // The sparse values lift some of a flat grid's vertices into peaks.
    let (lo, hi) = model.bounds();
    let ys: Vec<f32> = model.positions().map(|p| p.y).collect();
    let raised = ys
        .iter()
        .filter(|&&y| y > lo.y + 0.5 * (hi.y - lo.y))
        .count();
    assert!(
        raised > 0 && raised < ys.len() / 2,
        "{raised} of {}",
        ys.len()
    );
    // The silhouette's top edge is not straight: columns end at different
    // heights.
    let tops: Vec<u32> = (0..SIZE)
        .filter_map(|x| (0..SIZE).find(|&y| image.get_pixel(x, y).0[..3].iter().any(|&c| c > 24)))
        .collect();
    let (min, max) = (tops.iter().min().unwrap(), tops.iter().max().unwrap());
    assert!(max - min > SIZE / 5, "top edge from {min} to {max}");
}

#[test]
fn multiple_scenes_shows_the_files_scene_and_another_on_request() {
    // scene 1 (the file's choice) is a square, scene 0 a triangle.
    let (square, image) = golden("MultipleScenes");
    assert_eq!(square.scene, 1);
    let triangle = load_model("MultipleScenes", Some(0));
    assert_eq!(triangle.scene, 0);
    let tri = draw(&triangle);
    // Framed alike, the triangle covers about half what the square does.
    let ratio = drawn(&tri) as f32 / drawn(&image) as f32;
    assert!((0.35..0.65).contains(&ratio), "{ratio}");
    let e = load_with(
        &model_path("MultipleScenes"),
        LoadOptions {
            scene: Some(2),
            ..LoadOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("there is no scene 2"), "{e}");
}

#[test]
fn cameras_perspective_and_orthographic_from_the_file() {
    let model = load_model("Cameras", None);
    assert_eq!(model.cameras.len(), 2, "{:?}", model.cameras);
    let kinds: Vec<bool> = model
        .cameras
        .iter()
        .map(|c| {
            matches!(
                c.projection,
                lanterna_scene::gltf_model::Projection::Orthographic { .. }
            )
        })
        .collect();
    assert!(kinds.contains(&true) && kinds.contains(&false), "{kinds:?}");
    for k in 0..2 {
        let view = View::from_camera(&model, k, SIZE, SIZE).unwrap();
        let image = draw_view(&model, &view);
        save_for_inspection(&format!("gltf-Cameras-{k}"), &image);
        assert_golden(&format!("gltf-Cameras-{k}"), &image, FLIP);
        assert!(drawn(&image) > 500, "camera {k} sees the square");
    }
    let e = View::from_camera(&model, 2, SIZE, SIZE).unwrap_err();
    assert!(e.contains("there is no camera 2"), "{e}");
}

#[test]
fn mesh_primitive_modes_draws_points_lines_and_triangles() {
    use lanterna::Primitive as Kind;
    let (model, image) = golden("MeshPrimitiveModes");
    let kinds: std::collections::HashSet<_> = model
        .primitives
        .iter()
        .map(|p| p.topology.primitive)
        .collect();
    // (Its strip and fan have no normals: drawn as lists, flat-shaded.)
    for k in [
        Kind::PointList,
        Kind::LineList,
        Kind::LineStrip,
        Kind::TriangleList,
    ] {
        assert!(kinds.contains(&k), "{k:?} missing: {kinds:?}");
    }
    // Three rows (points, lines, triangles), each drawn.
    for (row, min) in [(0.0..0.3f32, 3), (0.3..0.6, 40), (0.6..1.0, 500)] {
        let n = image
            .enumerate_pixels()
            .filter(|(_, y, p)| {
                row.contains(&(*y as f32 / SIZE as f32)) && p.0[..3].iter().any(|&c| c > 24)
            })
            .count();
        assert!(n >= min, "row {row:?}: {n} pixels");
    }
}

#[test]
fn normal_maps_change_the_shading_with_generated_and_given_tangents() {
    use lanterna_passes::lighting::TextureSlot;
    for name in ["NormalTangentTest", "NormalTangentMirrorTest"] {
        let (model, image) = golden(name);
        let mut flat = model.clone();
        for p in &mut flat.primitives {
            p.material.textures[TextureSlot::Normal as usize] = None;
        }
        let plain = draw(&flat);
        let changed = image
            .pixels()
            .zip(plain.pixels())
            .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 12))
            .count();
        assert!(
            changed > 1000,
            "{name}: the normal map changes {changed} pixels"
        );
    }
}

#[test]
fn metal_rough_spheres_and_orientation_render_as_their_goldens() {
    let (model, _) = golden("MetalRoughSpheresNoTextures");
    let metals = model
        .primitives
        .iter()
        .filter(|p| p.material.metallic > 0.9)
        .count();
    assert!(metals > 0);
    golden("OrientationTest");
}

//! Scene files: every kind of broken file is an error with file:line:column
//! and what was expected, and nothing is rendered; a good file renders.

use std::path::{Path, PathBuf};
use std::process::Command;

use lanterna_scene::{parse, SceneError};

const GOOD: &str = r#"[output]
width = 64
height = 48

[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]

[ambient]
model = "constant"
color = [0.0, 0.0, 0.0]

[materials.glow]
diffuse = [0.5, 0.5, 0.5]
emission = [0.2, 0.4, 0.6]

[meshes.ball]
shape = "sphere"
radius = 1.0

[[instances]]
mesh = "ball"
material = "glow"
"#;

fn err(text: &str) -> SceneError {
    parse(Path::new("scene.toml"), text).unwrap_err()
}

fn at(e: &SceneError) -> (usize, usize) {
    (e.line, e.column)
}

#[test]
fn the_good_scene_parses() {
    let s = parse(Path::new("scene.toml"), GOOD).unwrap();
    assert_eq!(s.size, (64, 48));
    assert_eq!(s.instances.len(), 1);
}

#[test]
fn a_syntax_error_has_its_position() {
    let e = err("[camera]\neye = [0.0, 1.0\n");
    assert_eq!(e.line, 2, "{e}");
    assert!(e.to_string().starts_with("scene.toml:2:"), "{e}");
}

#[test]
fn an_unknown_field_is_named_with_what_is_expected() {
    let e = err(&GOOD.replace("eye = [0.0, 0.0, 5.0]", "eye = [0.0, 0.0, 5.0]\nzoom = 2.0"));
    assert_eq!(at(&e), (7, 1), "{e}");
    assert!(
        e.message.contains("unknown field `zoom`") && e.message.contains("`eye`"),
        "{e}"
    );
}

#[test]
fn a_wrong_type_says_what_was_expected() {
    let e = err(&GOOD.replace("eye = [0.0, 0.0, 5.0]", "eye = \"above\""));
    assert_eq!(e.line, 6, "{e}");
    assert!(e.message.contains("invalid type: string"), "{e}");
}

#[test]
fn an_out_of_range_value_points_at_the_value() {
    let e = err(&GOOD.replace("[camera]\n", "[camera]\nfov = 500.0\n"));
    assert_eq!(at(&e), (6, 7), "{e}");
    assert!(
        e.message.contains("camera.fov is 500, expected 1 to 179"),
        "{e}"
    );
    let e = err(&GOOD.replace("radius = 1.0", "radius = 1.0\nsegments = 2"));
    assert!(
        e.message
            .contains("meshes.ball.segments is 2, expected 3 to 1024"),
        "{e}"
    );
    assert_eq!(e.line, 20, "{e}");
}

#[test]
fn a_missing_environment_file_is_named() {
    let e = err(&GOOD.replace(
        "model = \"constant\"\ncolor = [0.0, 0.0, 0.0]",
        "model = \"cubemap\"\nenvironment = { kind = \"file\", path = \"missing.hdr\" }",
    ));
    assert_eq!(e.line, 11, "{e}");
    assert!(e.message.contains("missing.hdr does not exist"), "{e}");
}

#[test]
fn unknown_kinds_and_names_list_the_choices() {
    let e = err(&GOOD.replace("shape = \"sphere\"", "shape = \"teapot\""));
    assert!(
        e.message
            .contains("unknown shape 'teapot', expected sphere, plane, cube, torus or gltf"),
        "{e}"
    );
    assert_eq!(at(&e), (18, 9), "{e}");
    let e = err(&GOOD.replace("material = \"glow\"", "material = \"gold\""));
    assert!(
        e.message.contains("no material named 'gold'") && e.message.contains("glow"),
        "{e}"
    );
    let e = err(&GOOD.replace("model = \"constant\"", "model = \"ambient-occlusion\""));
    assert!(
        e.message
            .contains("expected constant, hemispheric, sh1, sh2 or cubemap"),
        "{e}"
    );
    let e = err(&GOOD.replace("color = [0.0, 0.0, 0.0]", ""));
    assert!(
        e.message.contains("'constant' needs the field 'color'"),
        "{e}"
    );
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn lanterna_render_renders_a_good_scene_and_refuses_a_broken_one() {
    let good = temp("good.toml", GOOD);
    let out = good.with_extension("png");
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&good)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let image = image::open(&out).unwrap().into_rgba8();
    assert_eq!(image.dimensions(), (64, 48));
    // Emission alone: exactly m_E at the sphere's centre, black around.
    assert_eq!(image.get_pixel(32, 24).0, [51, 102, 153, 255]);
    assert_eq!(image.get_pixel(1, 1).0, [0, 0, 0, 255]);

    let bad = temp("bad.toml", &GOOD.replace("radius = 1.0", "radius = -1.0"));
    let bad_out = bad.with_extension("png");
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&bad)
        .arg("-o")
        .arg(&bad_out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.toml:19:10: meshes.ball.radius is -1"),
        "{stderr}"
    );
    assert!(!bad_out.exists(), "nothing is rendered half");

    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", "/nonexistent/scene.toml", "-o", "/tmp/x.png"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr)
        .contains("/nonexistent/scene.toml: cannot read the scene"));

    // The size can be overridden.
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&good)
        .arg("-o")
        .arg(&out)
        .args(["--width", "40", "--height", "30"])
        .output()
        .unwrap();
    assert!(run.status.success());
    assert_eq!(
        image::open(&out).unwrap().into_rgba8().dimensions(),
        (40, 30)
    );
}

#[test]
fn every_sample_scene_parses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/scenes");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            lanterna_scene::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert_eq!(n, 7);
}

#[test]
fn cubes_tori_and_gltf_meshes_with_frames_and_a_dot_file() {
    let dir = std::env::temp_dir().join(format!("lanterna-scenes-more-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    lanterna_scene::gltf_model::write_demo_model(&dir.join("demo.gltf")).unwrap();
    let text = r#"[output]
width = 96
height = 64

[camera]
eye = [0.0, 3.0, 8.0]
target = [0.0, 0.0, 0.0]

[[lights]]
type = "directional"
toward = [0.3, 0.8, 0.5]
color = [1.0, 1.0, 1.0]

[ambient]
model = "constant"
color = [0.1, 0.1, 0.1]

[materials.white]
diffuse = [0.8, 0.8, 0.8]

[meshes.box]
shape = "cube"
size = 1.0

[meshes.ring]
shape = "torus"
major = 1.0
minor = 0.25

[meshes.spheres]
shape = "gltf"
path = "demo.gltf"

[[instances]]
mesh = "box"
material = "white"
translation = [-2.5, 0.0, 0.0]

[[instances]]
mesh = "ring"
material = "white"
translation = [2.5, 0.0, 0.0]

[[instances]]
mesh = "spheres"
"#;
    let scene = dir.join("more.toml");
    std::fs::write(&scene, text).unwrap();
    let (out, dot) = (dir.join("more.png"), dir.join("more.dot"));
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--frames", "4", "--dot"])
        .arg(&dot)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("3 frames: median"), "{stdout}");
    // What the glTF uses that a still render does not show is said once.
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(
        stderr.matches("note: demo.gltf has 1 animation(s)").count(),
        1,
        "{stderr}"
    );
    assert!(std::fs::read_to_string(&dot)
        .unwrap()
        .starts_with("digraph lanterna"));
    let image = image::open(&out).unwrap().into_rgba8();
    let lit = |x0: u32, x1: u32| {
        (x0..x1)
            .flat_map(|x| (0..64).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0 != [0, 0, 0, 255])
            .count()
    };
    assert!(
        lit(0, 30) > 20 && lit(66, 96) > 20 && lit(36, 60) > 20,
        "cube, torus and spheres are drawn"
    );
    // A glTF instance without a material uses the file's; a procedural one must name one.
    let e = parse(
        &scene,
        &text.replace("mesh = \"box\"\nmaterial = \"white\"", "mesh = \"box\""),
    )
    .unwrap_err();
    assert!(
        e.message.contains("the instance of 'box' needs a material"),
        "{e}"
    );
    let e = parse(&scene, &text.replace("demo.gltf", "nope.gltf")).unwrap_err();
    assert!(e.message.contains("nope.gltf does not exist"), "{e}");
}

/// A scene of `instances` (TOML) under a light shining straight at the
/// camera, rendered headless.
fn render_instances(instances: &str) -> image::RgbaImage {
    let text = format!(
        r#"[output]
width = 96
height = 64

[camera]
eye = [0.0, 0.0, 8.0]
target = [0.0, 0.0, 0.0]

[[lights]]
type = "directional"
toward = [0.0, 0.0, 1.0]
color = [1.0, 1.0, 1.0]

[ambient]
model = "constant"
color = [0.0, 0.0, 0.0]

[materials.white]
diffuse = [1.0, 1.0, 1.0]
specular = [0.0, 0.0, 0.0]

[meshes.floor]
shape = "plane"
size = 2.0

[meshes.box]
shape = "cube"
size = 1.0
{instances}"#
    );
    let scene = parse(Path::new("instances.toml"), &text).unwrap();
    let ctx = lanterna::Context::new().unwrap();
    let log = ctx.validation_log();
    let image = lanterna_scene::render(&ctx, &scene).unwrap();
    assert_eq!(
        ctx.live_allocations(),
        0,
        "everything the render made is freed"
    );
    // Teardown (leaked objects are reported then) is checked too.
    drop(ctx);
    log.check_clean().unwrap();
    image
}

fn lit_in(image: &image::RgbaImage, xs: std::ops::Range<u32>) -> (usize, u8) {
    let mut count = 0;
    let mut brightest = 0;
    for x in xs {
        for y in 0..image.height() {
            let v = image.get_pixel(x, y).0[0];
            brightest = brightest.max(v);
            if v > 8 {
                count += 1;
            }
        }
    }
    (count, brightest)
}

#[test]
fn instances_are_rotated_and_scaled_with_their_normals() {
    // The same plane twice: as declared (edge-on to the camera) and turned
    // 90° about X so that it faces the camera and the light.
    let image = render_instances(
        r#"
[[instances]]
mesh = "floor"
material = "white"
translation = [-2.0, 0.0, 0.0]

[[instances]]
mesh = "floor"
material = "white"
translation = [2.0, 0.0, 0.0]
rotation = [90.0, 0.0, 0.0]
"#,
    );
    let (edge_on, _) = lit_in(&image, 0..48);
    let (facing, brightest) = lit_in(&image, 48..96);
    assert!(
        edge_on < 40,
        "the unrotated plane is edge-on: {edge_on} pixels"
    );
    // A 2×2 square 8 away under a 45° field of view: about 20×20 pixels.
    assert!(
        facing > 250,
        "the rotated plane faces the camera: {facing} pixels"
    );
    // Its normal was rotated too: N·L = 1, full diffuse (an unrotated
    // normal would be perpendicular to the light, and black).
    assert!(brightest > 240, "brightest {brightest}");
    // Scale: the facing plane twice the size covers four times the area.
    let facing =
        "[[instances]]\nmesh = \"floor\"\nmaterial = \"white\"\nrotation = [90.0, 0.0, 0.0]\n";
    let one = lit_in(&render_instances(facing), 0..96).0;
    let two = lit_in(&render_instances(&format!("{facing}scale = 2.0\n")), 0..96).0;
    let ratio = two as f64 / one as f64;
    assert!(
        (3.6..4.4).contains(&ratio),
        "{one} → {two} pixels: ratio {ratio}"
    );
    // A cube turned 45° about Y shows two faces: wider than one face.
    let cube = "[[instances]]\nmesh = \"box\"\nmaterial = \"white\"\n";
    let square = lit_in(&render_instances(cube), 0..96).0;
    let turned = lit_in(
        &render_instances(&format!("{cube}rotation = [0.0, 45.0, 0.0]\n")),
        0..96,
    )
    .0;
    assert!(turned > square * 11 / 10, "{square} → {turned} pixels");
}

#[test]
fn a_zero_scale_is_refused_where_it_stands() {
    let e = err(&format!("{GOOD}scale = 0.0\n"));
    assert_eq!(e.line, GOOD.lines().count() + 1, "{e}");
    assert!(
        e.to_string()
            .contains("instances.scale is 0, expected 0.0001 to 10000"),
        "{e}"
    );
}

#[test]
fn one_size_override_keeps_the_other_and_the_aspect_follows() {
    let path = temp("sized.toml", GOOD);
    let s = lanterna_scene::load_sized(&path, Some(128), None).unwrap();
    assert_eq!(s.size, (128, 48));
    let e = lanterna_scene::load_sized(&path, Some(0), None).unwrap_err();
    assert!(
        e.to_string().contains("size 0x48, expected 1 to 8192 each"),
        "{e}"
    );
    // The projection's x scale follows the new aspect: 128/48 instead of 64/48.
    let wide = s.view_proj.x_axis.x;
    let base = parse(Path::new("scene.toml"), GOOD)
        .unwrap()
        .view_proj
        .x_axis
        .x;
    assert!((base / wide - 2.0).abs() < 1e-4, "{base} / {wide}");
}

/// Every sample scene renders alike with the generic shaders and with the
/// variants specialized for it (within 1/255 at every pixel), validation
/// clean.
#[test]
fn sample_scenes_render_alike_generic_and_specialized() {
    use lanterna_passes::lighting::Shading;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    for file in &files {
        let scene =
            lanterna_scene::load_sized(file, Some(96), Some(64)).unwrap_or_else(|e| panic!("{e}"));
        let generic = lanterna_scene::render_shaded(&ctx, &scene, Shading::Generic)
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let specialized = lanterna_scene::render_shaded(&ctx, &scene, Shading::Specialized)
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let worst = generic
            .pixels()
            .zip(specialized.pixels())
            .flat_map(|(a, b)| (0..4).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap();
        assert!(
            worst <= 1,
            "{}: shadings differ by {worst}/255",
            file.display()
        );
        let lit = generic.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
        assert!(
            lit > 96 * 64 / 10,
            "{}: only {lit} lit pixels",
            file.display()
        );
    }
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
}

/// `lanterna render` keeps its pipeline cache under `$XDG_CACHE_HOME/lanterna`
/// (one whole file), and `--no-pipeline-cache` writes none.
#[test]
fn lanterna_render_keeps_a_pipeline_cache_unless_told_not_to() {
    let good = temp("cached.toml", GOOD);
    let out = good.with_extension("png");
    let cache_home = good.with_file_name("cache-home");
    let _ = std::fs::remove_dir_all(&cache_home);
    let render = |extra: &[&str]| {
        let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
            .env("XDG_CACHE_HOME", &cache_home)
            .arg("render")
            .arg(&good)
            .arg("-o")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    };
    render(&["--no-pipeline-cache"]);
    // (Mesa may keep its own shader cache there too.)
    assert!(
        !cache_home.join("lanterna").exists(),
        "--no-pipeline-cache wrote a cache"
    );
    render(&[]);
    let files: Vec<_> = std::fs::read_dir(cache_home.join("lanterna"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let data = std::fs::read(&files[0]).unwrap();
    assert!(
        data.len() >= 32 && data[4..8] == 1u32.to_le_bytes(),
        "a cache header"
    );
    // The second run reads it and rewrites it, still one file.
    render(&[]);
    assert_eq!(
        std::fs::read_dir(cache_home.join("lanterna"))
            .unwrap()
            .count(),
        1
    );
    let _ = std::fs::remove_dir_all(&cache_home);
}

#[test]
fn lanterna_render_refuses_a_zero_size_and_an_unwritable_extension_before_rendering() {
    let good = temp("sizes.toml", GOOD);
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&good)
        .args(["--width", "0", "-o"])
        .arg(good.with_extension("png"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--width"));
    let jpg = good.with_extension("jpg");
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&good)
        .arg("-o")
        .arg(&jpg)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("give a .png path"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(!jpg.exists());
}

//! Issue 19's file cases, each input written by the test: a FIFO, a
//! device or a directory given as the model, the scene file or a buffer
//! is refused at once (nothing blocks, nothing is read without end); a
//! file over the limit is refused before it is read; buffer and image URIs
//! that leave the model's folder are refused with their names unless the
//! loader is told to allow them.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use lanterna_scene::gltf_model::{load_with, LoadOptions};
use serde_json::{json, Value};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lanterna-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

/// A triangle glTF whose one buffer has the uri `uri` (36 bytes of
/// positions).
fn triangle_with_buffer(uri: &str) -> String {
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"uri": uri, "byteLength": 36}],
    })
    .to_string()
}

fn triangle_bytes() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect()
}

/// `load_with` on `path`, which must fail within a few seconds; its
/// message.
fn refused(path: &Path, options: LoadOptions) -> String {
    let t = Instant::now();
    let e = load_with(path, options).expect_err("must be refused");
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "took {:?}",
        t.elapsed()
    );
    e.to_string()
}

#[test]
fn a_fifo_a_device_or_a_directory_as_the_model_is_refused_without_blocking() {
    let d = dir("model");
    let pipe = d.join("model.gltf");
    fifo(&pipe);
    let text = refused(&pipe, LoadOptions::default());
    assert!(text.contains("is a FIFO, not a regular file"), "{text}");
    let text = refused(Path::new("/dev/zero"), LoadOptions::default());
    assert!(
        text.contains("/dev/zero") && text.contains("character device"),
        "{text}"
    );
    let text = refused(&d, LoadOptions::default());
    assert!(text.contains("is a directory"), "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
}

#[test]
fn a_model_over_the_limit_is_refused_before_it_is_read() {
    let d = dir("limit");
    let path = d.join("triangle.gltf");
    std::fs::write(d.join("triangle.bin"), triangle_bytes()).unwrap();
    std::fs::write(&path, triangle_with_buffer("triangle.bin")).unwrap();
    let small = LoadOptions {
        max_file_bytes: Some(100),
        ..LoadOptions::default()
    };
    let text = refused(&path, small);
    assert!(text.contains("more than the limit of 100 bytes"), "{text}");
    // Within the limit it loads; its buffer (36 bytes) is within it too.
    let fits = LoadOptions {
        max_file_bytes: Some(4096),
        ..LoadOptions::default()
    };
    let model = load_with(&path, fits.clone()).unwrap();
    assert_eq!(model.primitives.len(), 1);
    // A buffer over the limit names the buffer's file and the glTF.
    std::fs::write(d.join("triangle.bin"), vec![0u8; 8192]).unwrap();
    let text = refused(&path, fits);
    assert!(
        text.contains("triangle.bin") && text.contains("buffers[0]") && text.contains("limit"),
        "{text}"
    );
}

#[test]
fn buffer_uris_that_are_fifos_or_devices_are_refused_without_blocking() {
    let d = dir("buffers");
    fifo(&d.join("pipe.bin"));
    let path = d.join("pipe.gltf");
    std::fs::write(&path, triangle_with_buffer("pipe.bin")).unwrap();
    let text = refused(&path, LoadOptions::default());
    assert!(text.contains("pipe.bin") && text.contains("FIFO"), "{text}");
    // /dev/zero through a link inside the folder is still a device.
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.bin")).unwrap();
    let path = d.join("zero.gltf");
    std::fs::write(&path, triangle_with_buffer("zero.bin")).unwrap();
    let text = refused(&path, LoadOptions::default());
    assert!(text.contains("character device"), "{text}");
}

#[test]
fn uris_that_leave_the_models_folder_are_refused_unless_allowed() {
    let d = dir("uris");
    let inner = d.join("model");
    std::fs::create_dir_all(inner.join("sub")).unwrap();
    std::fs::write(d.join("outside.bin"), triangle_bytes()).unwrap();
    std::fs::write(inner.join("sub/inside.bin"), triangle_bytes()).unwrap();
    let outside = d.join("outside.bin");
    let cases = [
        ("../outside.bin", "climbs out of the model's folder"),
        ("sub/../../outside.bin", "climbs out of the model's folder"),
        (outside.to_str().unwrap(), "is an absolute path"),
        (
            &format!("file://{}", outside.display()),
            "uses the 'file:' scheme",
        ),
        ("/etc/passwd", "is an absolute path"),
    ];
    for (k, (uri, why)) in cases.iter().enumerate() {
        let path = inner.join(format!("case{k}.gltf"));
        std::fs::write(&path, triangle_with_buffer(uri)).unwrap();
        let text = refused(&path, LoadOptions::default());
        assert!(
            text.contains(&format!("buffers[0] has the uri '{uri}'")) && text.contains(why),
            "{uri}: {text}"
        );
    }
    // `..` that stays inside is a plain relative path.
    let path = inner.join("inside.gltf");
    std::fs::write(&path, triangle_with_buffer("sub/../sub/inside.bin")).unwrap();
    load_with(&path, LoadOptions::default()).unwrap();
    // Allowed, the file outside is read.
    let path = inner.join("allowed.gltf");
    std::fs::write(&path, triangle_with_buffer("../outside.bin")).unwrap();
    let allowed = LoadOptions {
        allow_outside_uris: true,
        ..LoadOptions::default()
    };
    assert_eq!(load_with(&path, allowed).unwrap().primitives.len(), 1);
}

#[test]
fn a_scene_file_that_is_a_fifo_or_a_device_is_refused_without_blocking() {
    let d = dir("scenes");
    let pipe = d.join("scene.toml");
    fifo(&pipe);
    for path in [pipe.as_path(), Path::new("/dev/zero"), d.as_path()] {
        let t = Instant::now();
        let e = lanterna_scene::load(path).expect_err("must be refused");
        assert!(t.elapsed() < Duration::from_secs(5));
        let text = e.to_string();
        assert!(text.contains("not a regular file"), "{text}");
        assert!(text.contains(&path.display().to_string()), "{text}");
    }
}

#[test]
fn an_environment_that_is_a_device_is_refused() {
    let e = lanterna_passes::ibl::Environment::load(Path::new("/dev/zero")).unwrap_err();
    assert!(e.to_string().contains("character device"), "{e}");
}

const SCENE: &str = r#"
[output]
width = 64
height = 48

[camera]
eye = [0.0, 2.0, 5.0]
target = [0.0, 0.4, 0.0]

[ambient]
model = "constant"
color = [0.5, 0.55, 0.6]

[materials.red]
diffuse = [0.8, 0.3, 0.2]

[meshes.ball]
shape = "sphere"
radius = 0.5

[[instances]]
mesh = "ball"
material = "red"
"#;

/// NaN and Inf anywhere in a scene file, and cameras that see nothing,
/// are refused with the field named (NaN passed every range check: it
/// compares neither way).
#[test]
fn non_finite_numbers_and_degenerate_cameras_in_scene_files_are_refused() {
    let file = Path::new("hostile.toml");
    lanterna_scene::parse(file, SCENE).expect("the base scene is valid");
    let cases = [
        (
            "color = [0.5, 0.55, 0.6]",
            "color = [0.5, nan, 0.6]",
            "ambient.color[1] is NaN",
        ),
        ("radius = 0.5", "radius = inf", "meshes.ball.radius is inf"),
        (
            "target = [0.0, 0.4, 0.0]",
            "target = [0.0, 0.4, 0.0]\nfov = nan",
            "camera.fov is NaN",
        ),
        (
            "target = [0.0, 0.4, 0.0]",
            "target = [0.0, 2.0, 5.0]",
            "the camera looks nowhere",
        ),
        (
            "target = [0.0, 0.4, 0.0]",
            "target = [0.0, 7.0, 5.0]",
            "is parallel to the view direction",
        ),
        (
            "target = [0.0, 0.4, 0.0]",
            "target = [0.0, 0.4, 0.0]\nfar = 1e39",
            "camera.far is inf",
        ),
    ];
    for (from, to, why) in cases {
        let text = SCENE.replace(from, to);
        let e = lanterna_scene::parse(file, &text).expect_err(to);
        let message = e.to_string();
        assert!(message.contains(why), "{to}: {message}");
        assert!(message.contains("hostile.toml"), "{message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// Finite but absurd numbers (issue 34): a negative or huge colour, a
/// zero direction, a translation past the documented limit are refused at
/// their file:line:column with the field named, as one line.
#[test]
fn finite_but_absurd_numbers_and_zero_directions_in_scene_files_are_refused() {
    let file = Path::new("absurd.toml");
    let light =
        "\n[[lights]]\ntype = \"directional\"\ntoward = [0.0, 1.0, 0.0]\ncolor = [1.0, 1.0, 1.0]\n";
    let with_light = format!("{SCENE}{light}");
    lanterna_scene::parse(file, &with_light).expect("the base scene is valid");
    let hemisphere = "model = \"hemispheric\"\nup = [0.5, 0.5, 0.6]\ndown = [0.1, 0.1, 0.1]\ndirection = [0.0, 0.0, 0.0]";
    let cases = [
        (
            "diffuse = [0.8, 0.3, 0.2]",
            "diffuse = [-100.0, 0.0, 0.0]",
            "materials.red.diffuse is [-100.0, 0.0, 0.0]",
        ),
        (
            "diffuse = [0.8, 0.3, 0.2]",
            "diffuse = [0.8, 0.3, 0.2]\nemission = [1e30, 0.0, 0.0]",
            "materials.red.emission",
        ),
        (
            "color = [0.5, 0.55, 0.6]",
            "color = [0.5, 3e38, 0.6]",
            "ambient color",
        ),
        (
            "toward = [0.0, 1.0, 0.0]",
            "toward = [0.0, 0.0, 0.0]",
            "toward is [0.0, 0.0, 0.0], which points nowhere",
        ),
        (
            "color = [1.0, 1.0, 1.0]",
            "color = [-1.0, 1.0, 1.0]",
            "a light's color",
        ),
        (
            "model = \"constant\"\ncolor = [0.5, 0.55, 0.6]",
            hemisphere,
            "the hemisphere's direction",
        ),
        (
            "material = \"red\"",
            "material = \"red\"\ntranslation = [3e38, 0.0, 0.0]",
            "instances.translation",
        ),
    ];
    for (from, to, why) in cases {
        assert!(with_light.contains(from), "{from}");
        let text = with_light.replacen(from, to, 1);
        let e = lanterna_scene::parse(file, &text).expect_err(to);
        let message = e.to_string();
        assert!(message.contains(why), "{to}: {message}");
        assert!(
            message.starts_with("absurd.toml:") && e.line > 0,
            "{message}"
        );
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// An .hdr at the largest RGBE value loads with its texels clamped to
/// `MAX_RADIANCE`: the filtering's sums stay finite.
#[test]
fn the_brightest_hdr_texels_are_clamped() {
    let d = dir("hdr");
    let path = d.join("bright.hdr");
    let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n".to_vec();
    bytes.extend([255, 255, 255, 255, 128, 128, 128, 129]);
    std::fs::write(&path, bytes).unwrap();
    let before = lanterna_passes::ibl::clamped_texels();
    let env = lanterna_passes::ibl::Environment::load(&path).unwrap();
    // Said once, with the count (a warning on the log): one texel here.
    assert_eq!(lanterna_passes::ibl::clamped_texels() - before, 1);
    let max = lanterna_passes::ibl::MAX_RADIANCE;
    let texels = &env.texels;
    assert_eq!(texels[0], lanterna::glam::Vec3::splat(max), "{texels:?}");
    assert!(
        (texels[1].x - 1.0).abs() < 0.01,
        "an ordinary texel stays: {texels:?}"
    );
}

/// An .hdr's size comes from its header before anything is decoded: one
/// claiming 100,000 texels across (a few bytes of file) is refused with
/// the limit, in one line naming the file; `decode` of the same bytes
/// agrees.
#[test]
fn an_hdr_wider_than_the_side_limit_is_refused_before_decoding() {
    let d = dir("hdr-wide");
    let path = d.join("wide.hdr");
    let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n".to_vec();
    bytes.extend([128, 128, 128, 129]);
    std::fs::write(&path, &bytes).unwrap();
    let e = lanterna_passes::ibl::Environment::load(&path)
        .unwrap_err()
        .to_string();
    let side = lanterna_passes::ibl::MAX_ENVIRONMENT_SIDE;
    assert!(
        e.contains("wide.hdr") && e.contains(&format!("100000 x 100000 texels; 1 to {side}")),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    let e = lanterna_passes::ibl::Environment::decode(&bytes, &path).unwrap_err();
    assert!(e.to_string().contains("on a side"), "{e}");
}

/// Images are measured from their headers before any is decoded: one
/// wider than `MAX_IMAGE_SIDE`, or a set that would decode past the
/// model's image limit, refuses the file.
#[test]
fn images_too_large_to_decode_are_refused_before_decoding() {
    let d = dir("images");
    let wide = d.join("wide.png");
    image::RgbaImage::new(lanterna_scene::gltf_model::MAX_IMAGE_SIDE + 1, 1)
        .save(&wide)
        .unwrap();
    image::RgbaImage::new(64, 64)
        .save(d.join("small.png"))
        .unwrap();
    let model = |image: &str, count: usize| {
        let images: Vec<Value> = (0..count).map(|_| json!({"uri": image})).collect();
        let mut doc: Value = serde_json::from_str(&triangle_with_buffer("triangle.bin")).unwrap();
        doc["images"] = json!(images);
        // Each image used (images no material samples are never decoded
        // nor counted: hostile_data.rs).
        doc["textures"] = json!((0..count).map(|k| json!({"source": k})).collect::<Vec<_>>());
        doc["materials"] = json!((0..count)
            .map(|k| json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": k}}}))
            .collect::<Vec<_>>());
        doc["meshes"] = json!([{"primitives": (0..count)
            .map(|k| json!({"attributes": {"POSITION": 0}, "material": k}))
            .collect::<Vec<_>>()}]);
        doc.to_string()
    };
    std::fs::write(d.join("triangle.bin"), triangle_bytes()).unwrap();
    let path = d.join("wide.gltf");
    std::fs::write(&path, model("wide.png", 1)).unwrap();
    let text = refused(&path, LoadOptions::default());
    assert!(
        text.contains("images[0] is 16385 x 1 texels, more than 16384 on a side"),
        "{text}"
    );
    let path = d.join("many.gltf");
    std::fs::write(&path, model("small.png", 24)).unwrap();
    // 24 x 64 x 64 x 8 bytes = 786,432: within the default, past 100,000.
    load_with(&path, LoadOptions::default()).unwrap();
    let small = LoadOptions {
        max_image_bytes: Some(100_000),
        ..LoadOptions::default()
    };
    let text = refused(&path, small);
    assert!(
        text.contains("more than the limit of 100000 bytes (reached at images[3], 64 x 64)"),
        "{text}"
    );
}

/// An unknown name lists at most eight of the scene's names, not all of
/// them on one line.
#[test]
fn an_unknown_material_lists_a_few_names() {
    let mut text = SCENE.replace("material = \"red\"", "material = \"blue\"");
    for k in 0..1000 {
        text.push_str(&format!(
            "\n[materials.m{k:04}]\ndiffuse = [0.5, 0.5, 0.5]\n"
        ));
    }
    let e = lanterna_scene::parse(Path::new("names.toml"), &text).unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("no material named 'blue'") && message.contains("and 993 more"),
        "{message}"
    );
    assert!(message.len() < 300, "{message}");
}

/// A scene's environment file turns by `rotation` (degrees, default 90, as
/// the Khronos Sample Renderer's environment rotation): 180 is the loaded
/// image turned by 90; a rotation past ±3600 is refused at its position.
#[test]
fn an_environment_rotation_turns_the_file_and_a_wild_one_is_refused() {
    let d = dir("rotation");
    let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 4\n".to_vec();
    // Four texels of rising red.
    for r in [128u8, 160, 192, 224] {
        bytes.extend([r, 0, 0, 129]);
    }
    std::fs::write(d.join("strip.hdr"), &bytes).unwrap();
    let scene = |rotation: &str| {
        let text = SCENE.replace(
            "[ambient]\nmodel = \"constant\"\ncolor = [0.5, 0.55, 0.6]",
            &format!(
                "[ambient]\nmodel = \"cubemap\"\nenvironment = {{ kind = \"file\", path = \"strip.hdr\"{rotation} }}"
            ),
        );
        std::fs::write(d.join("rot.toml"), text).unwrap();
        lanterna_scene::load(&d.join("rot.toml"))
    };
    let env = |s: lanterna_scene::Scene| match s.ambient {
        lanterna_scene::AmbientModel::Cubemap(e) => e,
        other => panic!("{other:?}"),
    };
    let plain = env(scene("").unwrap());
    assert_eq!(env(scene(", rotation = 90.0").unwrap()), plain);
    assert_eq!(
        env(scene(", rotation = 180.0").unwrap()),
        plain.rotated(90.0)
    );
    assert_ne!(plain.rotated(90.0), plain);
    let e = scene(", rotation = 5000.0").unwrap_err();
    assert!(
        e.to_string().contains("environment.rotation is 5000"),
        "{e}"
    );
    assert!(e.to_string().contains("rot.toml:"), "{e}");
}

/// `[output] tonemap` and `exposure`: a known operator is taken, an unknown
/// one names the known ones at its position, an exposure out of range is
/// refused; without them the scene stays linear (none at exposure 1).
#[test]
fn an_output_tone_map_is_read_and_checked() {
    use lanterna_passes::tonemap::{ToneMap, ToneMapping};
    let with = |extra: &str| {
        let text = SCENE.replace("height = 48", &format!("height = 48\n{extra}"));
        lanterna_scene::parse(Path::new("tone.toml"), &text)
    };
    assert_eq!(with("").unwrap().tone_mapping, ToneMapping::default());
    let s = with("tonemap = \"neutral\"\nexposure = 2.0").unwrap();
    assert_eq!(
        s.tone_mapping,
        ToneMapping {
            operator: ToneMap::PbrNeutral,
            exposure: 2.0
        }
    );
    let e = with("tonemap = \"filmic\"").unwrap_err().to_string();
    assert!(
        e.starts_with("tone.toml:5:11:") && e.contains("unknown tone map 'filmic'"),
        "{e}"
    );
    let e = with("exposure = 0.0").unwrap_err().to_string();
    assert!(e.contains("output.exposure is 0"), "{e}");
}

//! How the programs take their arguments (issue 14, item 6): a glTF given
//! without `--model` is the model, a zero size is an argument error, and an
//! output path whose extension names no format written here is refused
//! before anything renders.

use std::process::Command;

fn dir() -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("arguments");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_gltf_given_without_model_is_the_model() {
    let d = dir();
    let model = d.join("demo.gltf");
    lanterna_scene::gltf_model::write_demo_model(&model).unwrap();
    let out = d.join("positional.png");
    let _ = std::fs::remove_file(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
        .arg(&model)
        .args(["--width", "64", "--height", "48", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (64, 48));
}

#[test]
fn zero_sizes_and_unwritable_extensions_are_refused_before_rendering() {
    let d = dir();
    let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
        .args(["--width", "0", "--out"])
        .arg(d.join("zero.png"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "clap's argument error");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--width") && err.contains('0'), "{err}");

    // A rotation that is not a finite number of degrees in range.
    let hdr = d.join("one.hdr");
    std::fs::write(
        &hdr,
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n\x80\x80\x80\x81",
    )
    .unwrap();
    for wild in ["NaN", "1e9"] {
        let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
            .args(["--environment-rotation", wild, "--environment"])
            .arg(&hdr)
            .arg("--out")
            .arg(d.join("rot.png"))
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(2), "{wild}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("--environment-rotation"), "{wild}: {err}");
    }

    // An unknown tone map (named with the known ones) and an exposure out
    // of range.
    for (args, says) in [
        (["--tonemap", "filmic"], "neutral"),
        (["--exposure", "0"], "--exposure"),
        (["--msaa", "3"], "1, 2, 4 or 8"),
    ] {
        let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
            .args(args)
            .arg("--out")
            .arg(d.join("tone.png"))
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }

    for bad in ["out.jpg", "out.bmp", "out"] {
        let path = d.join(bad);
        let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
            .arg("--out")
            .arg(&path)
            .output()
            .unwrap();
        assert!(!run.status.success(), "{bad}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("give a .png path"), "{bad}: {err}");
        assert!(!path.exists(), "{bad}: nothing is written");
        // Refused before the demo model is even written next to it.
        assert!(!path.with_extension("gltf").exists(), "{bad}");
    }
}

/// Bad input exits 2 with one line naming the file, as `lanterna` does
/// (issue 19): a device, a FIFO, a directory and a model whose buffer
/// climbs out of its folder.
#[test]
fn bad_models_exit_2_with_one_line() {
    let d = dir();
    let fifo = d.join("fifo.gltf");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let climbing = d.join("climbing.gltf");
    std::fs::write(
        &climbing,
        r#"{"asset":{"version":"2.0"},"buffers":[{"uri":"../../secret.bin","byteLength":4}]}"#,
    )
    .unwrap();
    let out = d.join("bad.png");
    for (model, what) in [
        (std::path::PathBuf::from("/dev/zero"), "character device"),
        (fifo.clone(), "FIFO"),
        (d.clone(), "directory"),
        (climbing, "climbs out of the model's folder"),
    ] {
        let run = Command::new(env!("CARGO_BIN_EXE_gltf-viewer"))
            .arg(&model)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(what), "{stderr}");
    }
    let _ = std::fs::remove_file(&fifo);
}

/// The hot-reload lesson's `--shader` is hostile input: a FIFO, /dev/zero,
/// a directory, a missing file, a file of NUL bytes or one that does not
/// compile is exit code 2 with one line naming it, before anything
/// renders (a FIFO is never opened: it would block).
#[test]
fn the_hot_reload_shader_path_is_checked_as_hostile_input() {
    let d = dir();
    let fifo = d.join("fifo.frag");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let nul = d.join("nul.frag");
    std::fs::write(&nul, [0u8; 64]).unwrap();
    let broken = d.join("broken.frag");
    std::fs::write(&broken, "#version 450\nvoid main() { nope }\n").unwrap();
    let missing = d.join("missing.frag");
    let dir_frag = d.join("dir.frag");
    std::fs::create_dir_all(&dir_frag).unwrap();
    let cases: [(std::path::PathBuf, &str); 6] = [
        (fifo.clone(), "not a regular file"),
        ("/dev/zero".into(), "/dev/zero: "),
        (dir_frag.clone(), "not a regular file"),
        (missing, "missing.frag"),
        (nul, "nul.frag"),
        (broken, "broken.frag:2:"),
    ];
    for (path, says) in cases {
        let run = Command::new(env!("CARGO_BIN_EXE_hot-reload"))
            .arg("--shader")
            .arg(&path)
            .args(["--width", "16", "--height", "16", "--out"])
            .arg(d.join("never.png"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{}: {err}", path.display());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{}: {err}", path.display());
        assert!(!err.contains("panicked"), "{err}");
    }
    let _ = std::fs::remove_file(&fifo);
}

/// What rustdoc writes and a terminal does not: code spans and links.
pub(crate) fn rustdoc_syntax(help: &str) -> Vec<&str> {
    help.lines()
        .filter(|l| l.contains('`') || l.contains("[`") || l.contains("]("))
        .collect()
}

#[test]
fn every_programs_help_is_plain_text() {
    for (name, exe) in [
        ("ambient", env!("CARGO_BIN_EXE_ambient")),
        ("deferred", env!("CARGO_BIN_EXE_deferred")),
        ("emission", env!("CARGO_BIN_EXE_emission")),
        (
            "ray-traced-shadows",
            env!("CARGO_BIN_EXE_ray-traced-shadows"),
        ),
        ("gltf-viewer", env!("CARGO_BIN_EXE_gltf-viewer")),
        ("gltf-gallery", env!("CARGO_BIN_EXE_gltf-gallery")),
        ("gpu-culling", env!("CARGO_BIN_EXE_gpu-culling")),
        ("hot-reload", env!("CARGO_BIN_EXE_hot-reload")),
        ("hemispheric", env!("CARGO_BIN_EXE_hemispheric")),
        (
            "image-based-lighting",
            env!("CARGO_BIN_EXE_image-based-lighting"),
        ),
        (
            "phong-ambient-emission",
            env!("CARGO_BIN_EXE_phong-ambient-emission"),
        ),
        ("showcase", env!("CARGO_BIN_EXE_showcase")),
        (
            "spherical-harmonics",
            env!("CARGO_BIN_EXE_spherical-harmonics"),
        ),
        ("strip-vs-list", env!("CARGO_BIN_EXE_strip-vs-list")),
        ("temporal", env!("CARGO_BIN_EXE_temporal")),
        ("triangle", env!("CARGO_BIN_EXE_triangle")),
        ("vertex-formats", env!("CARGO_BIN_EXE_vertex-formats")),
    ] {
        let run = Command::new(exe).arg("--help").output().unwrap();
        assert!(
            run.status.success(),
            "{name} --help: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let help = String::from_utf8_lossy(&run.stdout);
        assert!(help.contains("Usage:"), "{name}: {help}");
        let bad = rustdoc_syntax(&help);
        assert!(
            bad.is_empty(),
            "{name} --help carries rustdoc syntax: {bad:#?}"
        );
    }
}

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

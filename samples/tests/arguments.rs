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

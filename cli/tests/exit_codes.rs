//! `lanterna render` exits 2 for bad input, in one line naming the file
//! and the object, and 1 when the input was fine but the device failed:
//! the convention every program follows (README, "Input files").

use std::path::PathBuf;
use std::process::{Command, Output};

const SCENE: &str = r#"[output]
width = 32
height = 24

[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]

[ambient]
model = "constant"
color = [0.1, 0.1, 0.1]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]

[meshes.ball]
shape = "sphere"
radius = 1.0

[[instances]]
mesh = "ball"
material = "grey"
"#;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("lanterna-exit-codes-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render(scene: &std::path::Path, fault: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lanterna"));
    c.arg("render")
        .arg(scene)
        .arg("-o")
        .arg(scene.with_extension("png"))
        .arg("--no-pipeline-cache");
    if let Some(f) = fault {
        c.env("LANTERNA_FAULT", f);
    }
    c.output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_input_exits_2_in_one_line_and_device_failures_exit_1() {
    let d = dir();
    let good = d.join("good.toml");
    std::fs::write(&good, SCENE).unwrap();
    let out = render(&good, None);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));

    // Bad input: each names the file and what is wrong, in one line.
    let fifo = d.join("fifo.toml");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let nan = d.join("nan.toml");
    std::fs::write(&nan, SCENE.replace("radius = 1.0", "radius = nan")).unwrap();
    let cycle_gltf = d.join("cycle.gltf");
    std::fs::write(
        &cycle_gltf,
        r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"children":[0]}]}"#,
    )
    .unwrap();
    let uses_cycle = d.join("cycle.toml");
    std::fs::write(
        &uses_cycle,
        SCENE.replace(
            "shape = \"sphere\"\nradius = 1.0",
            "shape = \"gltf\"\npath = \"cycle.gltf\"",
        ),
    )
    .unwrap();
    let eye = d.join("eye.toml");
    std::fs::write(
        &eye,
        SCENE.replace("eye = [0.0, 0.0, 5.0]", "eye = [0.0, 0.0, 0.0]"),
    )
    .unwrap();
    for (scene, says) in [
        (fifo.clone(), "is a FIFO"),
        (PathBuf::from("/dev/zero"), "character device"),
        (d.clone(), "is a directory"),
        (nan.clone(), "nan.toml:"),
        (uses_cycle.clone(), "cycle.gltf"),
        (eye.clone(), "eye.toml:"),
    ] {
        let out = render(&scene, None);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{}: {e}", scene.display());
        assert_eq!(e.trim_end().lines().count(), 1, "{}: {e}", scene.display());
        assert!(e.contains(says), "{}: {e}", scene.display());
        assert!(!e.contains("panicked"), "{e}");
    }

    // The device fails on a good scene: exit 1, and it says so.
    let out = render(&good, Some("submit:device-lost@1"));
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("device was lost"), "{e}");
    let out = render(&good, Some("allocate:out-of-device-memory@1"));
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
}

#[test]
fn every_subcommands_help_is_plain_text() {
    let exe = env!("CARGO_BIN_EXE_lanterna");
    for args in [
        &["--help"][..],
        &["render", "--help"],
        &["reflect", "--help"],
        &["bench", "--help"],
    ] {
        let run = Command::new(exe).args(args).output().unwrap();
        assert!(
            run.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let help = String::from_utf8_lossy(&run.stdout);
        let bad: Vec<&str> = help
            .lines()
            .filter(|l| l.contains('`') || l.contains("]("))
            .collect();
        assert!(
            bad.is_empty(),
            "lanterna {args:?} carries rustdoc syntax: {bad:#?}"
        );
    }
}

/// A scene past the budget (issue 34: 10,000 instances of a 1024×1024
/// sphere ran past two minutes) is refused before anything is built, with
/// the count, the limit and the option; the option raises it.
#[test]
fn a_scene_past_its_budget_is_refused_and_the_option_raises_it() {
    let d = dir();
    let big = SCENE.replace(
        "radius = 1.0",
        "radius = 1.0\nsegments = 1024\nrings = 1024",
    ) + &"[[instances]]\nmesh = \"ball\"\nmaterial = \"grey\"\n".repeat(40);
    let path = d.join("budget.toml");
    std::fs::write(&path, big).unwrap();
    let started = std::time::Instant::now();
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .arg("render")
        .arg(&path)
        .arg("-o")
        .arg(d.join("budget.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(
        err.contains("budget.toml")
            && err.contains("41 instances build")
            && err.contains("vertices, more than the limit of 33554432")
            && err.contains("--max-vertices"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    eprintln!("refused in {:?}", started.elapsed());
    // A lower limit refuses the base scene too: the option is read.
    let small = d.join("small.toml");
    std::fs::write(&small, SCENE).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", "--max-triangles", "10", "-o"])
        .arg(d.join("small.png"))
        .arg(&small)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(
        err.contains("more than the limit of 10 (--max-triangles"),
        "{err}"
    );
}

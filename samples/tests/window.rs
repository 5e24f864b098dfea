//! Every sample opens a window: an X server (Xvfb) of its own, each
//! program run with `--window`, a resize, a screenshot that is not blank,
//! validation-clean.

use std::path::PathBuf;

use lanterna_tests::window::{check_clean, summary, Watching, XServer};

fn images_dir() -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("window");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn every_sample_opens_a_window() {
    let x = XServer::start();
    let bins: [(&str, &str); 4] = [
        ("triangle", env!("CARGO_BIN_EXE_triangle")),
        ("deferred", env!("CARGO_BIN_EXE_deferred")),
        ("emission", env!("CARGO_BIN_EXE_emission")),
        ("gltf-viewer", env!("CARGO_BIN_EXE_gltf-viewer")),
    ];
    for (name, bin) in bins {
        let shot = images_dir().join(format!("{name}.png"));
        let out = x
            .command(bin)
            .args([
                "--window",
                "--exit-after",
                "4",
                "--resize-test",
                "1",
                "--screenshot",
            ])
            .arg(&shot)
            .current_dir(env!("CARGO_TARGET_TMPDIR"))
            .output()
            .unwrap();
        let stdout = check_clean(&out, name);
        let (frames, recreations, ..) = summary(&stdout);
        assert!(frames >= 4 && recreations >= 1, "{name}: {stdout}");
        let img = image::open(&shot).unwrap().to_rgba8();
        let mut counts = std::collections::HashMap::new();
        for p in img.pixels() {
            *counts.entry(p.0).or_insert(0usize) += 1;
        }
        let most = counts.values().max().copied().unwrap_or(0);
        let n = img.pixels().len();
        assert!(
            most < n * 19 / 20,
            "{name}: one colour covers {most} of {n} pixels: blank?"
        );
    }
}

/// The hot-reload lesson in a window: its fragment shader edited while it
/// runs. The picture turns green at the next frame after a good save; a
/// broken save is printed once (file:line:column) and the last good shader
/// keeps drawing; validation-clean.
#[test]
fn the_hot_reload_sample_follows_edits_of_its_shader() {
    use std::time::Duration;
    let x = XServer::start();
    let dir = images_dir().join(format!("hot-reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shaders = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    for f in ["hot-reload.frag", "rings.glsl"] {
        std::fs::copy(format!("{shaders}/{f}"), dir.join(f)).unwrap();
    }
    let shader = dir.join("hot-reload.frag");
    let original = std::fs::read_to_string(&shader).unwrap();
    let shot = dir.join("shot.png");
    let mut cmd = x.command(env!("CARGO_BIN_EXE_hot-reload"));
    cmd.args(["--window", "--watch", "--width", "160", "--height", "120"])
        .arg("--shader")
        .arg(&shader)
        .arg("--screenshot")
        .arg(&shot);
    let run = Watching::start(&x, cmd);
    run.wait_for("hot-reload: watching");
    std::thread::sleep(Duration::from_millis(500));
    // A typo in main(): line 16 of the file (the include expanded above it
    // does not move the line the error names).
    let broken = original.replace("float r = rings(", "float r = ringz(");
    std::fs::write(&shader, &broken).unwrap();
    let line = run.wait_for("the last good shader stays");
    assert!(line.contains("hot-reload.frag:16:"), "{line}");
    std::thread::sleep(Duration::from_millis(300));
    // Good again, and plain green.
    let green = original.replace(
        "outColor = vec4(mix(vec3(0.05, 0.1, 0.3), vec3(1.0, 0.6, 0.2), r), 1.0);",
        "outColor = vec4(0.0, r * 0.0 + 1.0, 0.0, 1.0);",
    );
    assert_ne!(green, original);
    std::fs::write(&shader, &green).unwrap();
    run.wait_for("hot-reload: reloaded");
    std::thread::sleep(Duration::from_millis(500));
    let out = run.close("hot-reload");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    check_clean(&out, "hot-reload --window --watch");
    assert_eq!(
        stderr.matches("the last good shader stays").count(),
        1,
        "{stderr}"
    );
    let img = image::open(&shot).unwrap().to_rgba8();
    let green = img
        .pixels()
        .filter(|p| p.0[1] > 200 && p.0[0] < 30 && p.0[2] < 30)
        .count();
    assert!(green * 10 > img.pixels().len() * 9, "{green} green pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

//! The window, tested for real through the `lanterna` command: an X
//! server (Xvfb) per test, windows on it with lavapipe presenting, resizes,
//! the keyboard and the mouse driven through XTEST (xdotool), and the
//! swapchain image read back as the screenshot. Every run is
//! validation-clean: the command exits non-zero when the layer reports
//! anything.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use lanterna_tests::window::{check_clean, summary, Watching, XServer};

const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../samples/scenes/phong-ambient-emission.toml"
);

fn images_dir() -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("window");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A screenshot shows the lit scene: sphere red, floor grey, black sky, and
/// plenty of shading in between.
fn assert_scene_visible(path: &Path, size: (u32, u32)) -> image::RgbaImage {
    let img = image::open(path).unwrap().to_rgba8();
    assert_eq!(
        img.dimensions(),
        size,
        "screenshot size = final window size"
    );
    let mut colors = std::collections::HashSet::new();
    let (mut red, mut dark) = (0usize, 0usize);
    for p in img.pixels() {
        colors.insert(p.0);
        let [r, g, b, _] = p.0.map(|c| c as i32);
        if r > g + 60 && r > b + 60 {
            red += 1;
        }
        if r + g + b < 30 {
            dark += 1;
        }
    }
    let n = (size.0 * size.1) as usize;
    assert!(colors.len() > 200, "only {} colours: blank?", colors.len());
    assert!(red > n / 50, "no red sphere: {red} of {n} pixels");
    assert!(dark > n / 20, "no black sky: {dark} of {n} pixels");
    img
}

#[test]
fn a_scene_window_renders_survives_resizes_and_closes_clean() {
    let x = XServer::start();
    let shot = images_dir().join("resizes.png");
    let out = x
        .command(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", SCENE, "--window", "--exit-after", "30"])
        .args(["--resize-test", "20", "--screenshot"])
        .arg(&shot)
        .output()
        .unwrap();
    let stdout = check_clean(&out, "lanterna render --window");
    let (frames, recreations, resizes, size, mode) = summary(&stdout);
    assert!(frames >= 30, "{stdout}");
    assert_eq!(resizes, 20, "{stdout}");
    // Every resize made a new swapchain (on X11 the surface's extent is the
    // window's, so each one is seen).
    assert!(recreations >= 20, "{stdout}");
    assert_eq!(mode, "Fifo", "vsync is on by default");
    assert_scene_visible(&shot, size);
}

#[test]
fn vsync_off_presents_without_waiting_and_dot_writes_the_window_graph() {
    let x = XServer::start();
    let dot = images_dir().join("window.dot");
    let out = x
        .command(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", SCENE, "--window", "--exit-after", "5"])
        .args(["--vsync", "off", "--dot"])
        .arg(&dot)
        .output()
        .unwrap();
    let stdout = check_clean(&out, "lanterna render --window --vsync off");
    let (.., mode) = summary(&stdout);
    assert!(mode == "Mailbox" || mode == "Immediate", "{stdout}");
    // The first frame's graph: the forward pass into the swapchain image.
    let text = std::fs::read_to_string(&dot).unwrap();
    assert!(text.starts_with("digraph lanterna"), "{text}");
    assert!(
        text.contains("swapchain") && text.contains("forward"),
        "{text}"
    );
}

/// Runs `args` in a window with no frame limit, waits until its window
/// exists, drives it with xdotool (`drive`), presses Esc and returns the
/// output.
fn run_and_press_escape(
    x: &XServer,
    program: &str,
    args: &[&str],
    title: &str,
    drive: &[&[&str]],
) -> Output {
    let child = x
        .command(program)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let xdotool = |a: &[&str]| {
        let s = x
            .command("xdotool")
            .args(a)
            .output()
            .expect("xdotool is not installed: apt-get install xdotool (ci/setup installs it)");
        assert!(s.status.success(), "xdotool {a:?}: {s:?}");
        String::from_utf8_lossy(&s.stdout).trim().to_string()
    };
    let id = xdotool(&["search", "--sync", "--name", title]);
    let id = id.lines().next().unwrap().to_string();
    // Let a few frames render first.
    std::thread::sleep(Duration::from_millis(800));
    xdotool(&["windowfocus", "--sync", &id]);
    for step in drive {
        let step: Vec<&str> = step
            .iter()
            .map(|a| if *a == "ID" { id.as_str() } else { a })
            .collect();
        xdotool(&step);
        std::thread::sleep(Duration::from_millis(60));
    }
    xdotool(&["key", "Escape"]);
    let start = Instant::now();
    let mut child = child;
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("Esc did not close the window within 60 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn esc_closes_and_the_mouse_orbits_the_camera() {
    let x = XServer::start();
    let still = images_dir().join("still.png");
    let turned = images_dir().join("turned.png");
    let lanterna = env!("CARGO_BIN_EXE_lanterna");
    let title = "phong-ambient-emission.toml";
    let out = run_and_press_escape(
        &x,
        lanterna,
        &[
            "render",
            SCENE,
            "--window",
            "--screenshot",
            still.to_str().unwrap(),
        ],
        title,
        &[],
    );
    let stdout = check_clean(&out, "lanterna render --window (Esc)");
    let (.., size, _) = summary(&stdout);
    let a = assert_scene_visible(&still, size);
    // Drag from the middle a third of the window to the left: the camera
    // turns around the spheres.
    let out = run_and_press_escape(
        &x,
        lanterna,
        &[
            "render",
            SCENE,
            "--window",
            "--screenshot",
            turned.to_str().unwrap(),
        ],
        title,
        &[
            &["mousemove", "--window", "ID", "200", "150"],
            &["mousedown", "1"],
            &["mousemove_relative", "--", "-60", "0"],
            &["mousemove_relative", "--", "-60", "0"],
            &["mousemove_relative", "--", "-60", "0"],
            &["mouseup", "1"],
        ],
    );
    let stdout = check_clean(&out, "lanterna render --window (drag, Esc)");
    let (.., size2, _) = summary(&stdout);
    assert_eq!(size, size2);
    let b = assert_scene_visible(&turned, size2);
    let changed = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(u, v)| u.abs_diff(v) > 24))
        .count();
    assert!(
        changed > (size.0 * size.1) as usize / 20,
        "dragging changed only {changed} pixels"
    );
}

#[test]
fn no_display_is_an_error_with_advice() {
    let out = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", SCENE, "--window"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    // Not the input's fault: exit 1.
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("DISPLAY") && stderr.contains("Xvfb"),
        "{stderr}"
    );
}

/// `lanterna render --window` with a fault injected through LANTERNA_FAULT.
fn with_fault(x: &XServer, fault: &str) -> Output {
    x.command(env!("CARGO_BIN_EXE_lanterna"))
        .args(["render", SCENE, "--window", "--exit-after", "10"])
        .env("LANTERNA_FAULT", fault)
        .output()
        .unwrap()
}

#[test]
fn swapchain_and_device_faults_end_in_typed_errors_and_a_clean_teardown() {
    let x = XServer::start();
    // Out of date at the 5th acquire: recreated, and the run goes on.
    let out = with_fault(&x, "acquire:out-of-date@5");
    let stdout = check_clean(&out, "out-of-date acquire");
    let (frames, recreations, ..) = summary(&stdout);
    assert_eq!((frames, recreations), (10, 1), "{stdout}");
    // Out of date at a present: recreated before the next acquire.
    let out = with_fault(&x, "present:out-of-date@3");
    let stdout = check_clean(&out, "out-of-date present");
    assert_eq!(summary(&stdout).1, 1, "{stdout}");
    // A lost surface and a lost device are errors that say so; nothing
    // else is reported on the way out (no validation message, no leak).
    for (fault, says) in [
        ("present:surface-lost@4", "surface was lost"),
        ("acquire:surface-lost@4", "surface was lost"),
        (
            "submit:device-lost@4",
            "device was lost during vkQueueSubmit2",
        ),
    ] {
        let out = with_fault(&x, fault);
        let stderr = String::from_utf8_lossy(&out.stderr);
        // Exit 1: the input was fine, the device or the window failed.
        assert_eq!(out.status.code(), Some(1), "{fault}: {stderr}");
        assert!(stderr.contains(says), "{fault}: {stderr}");
        for bad in ["VUID", "Validation", "still live", "panicked"] {
            assert!(!stderr.contains(bad), "{fault}: {stderr}");
        }
    }
}

/// `--watch`: the scene file edited while the window shows it. A broken
/// edit is printed once, with the file and line, and the last good scene
/// stays; the fixed file (now a green sphere) replaces it at the next
/// frame. Validation-clean throughout.
#[test]
fn a_watched_scene_reloads_survives_a_broken_edit_and_recovers() {
    let x = XServer::start();
    let dir = images_dir().join(format!("watch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("watched.toml");
    let text = |diffuse: &str| {
        format!(
            "[output]\nwidth = 160\nheight = 120\n\n[camera]\neye = [0.0, 0.0, 3.0]\n\
             target = [0.0, 0.0, 0.0]\n\n[[lights]]\ntype = \"directional\"\n\
             toward = [0.0, 0.0, 1.0]\ncolor = [1.0, 1.0, 1.0]\n\n[ambient]\n\
             model = \"constant\"\ncolor = [0.2, 0.2, 0.2]\n\n[materials.ball]\n\
             diffuse = {diffuse}\n\n[meshes.ball]\nshape = \"sphere\"\nradius = 1.0\n\n\
             [[instances]]\nmesh = \"ball\"\nmaterial = \"ball\"\n"
        )
    };
    std::fs::write(&scene, text("[0.8, 0.1, 0.1]")).unwrap();
    let shot = dir.join("watched.png");
    let mut cmd = x.command(env!("CARGO_BIN_EXE_lanterna"));
    cmd.arg("render")
        .arg(&scene)
        .args(["--window", "--watch", "--screenshot"])
        .arg(&shot);
    let run = Watching::start(&x, cmd);
    run.wait_for("lanterna: watching");
    std::thread::sleep(Duration::from_millis(500));
    // Broken: a number where a list goes.
    std::fs::write(&scene, text("0.5")).unwrap();
    let broken = run.wait_for("the last good scene stays");
    assert!(broken.contains("watched.toml:"), "{broken}");
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, text("[0.1, 0.8, 0.1]")).unwrap();
    run.wait_for("lanterna: reloaded");
    std::thread::sleep(Duration::from_millis(500));
    let out = run.close("watched.toml");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    check_clean(&out, "lanterna render --window --watch");
    assert!(stdout.contains("(1 reloads)"), "{stdout}");
    assert_eq!(
        stderr.matches("the last good scene stays").count(),
        1,
        "the broken edit is printed once:\n{stderr}"
    );
    // The sphere is green now.
    let img = image::open(&shot).unwrap().to_rgba8();
    let (mut green, mut red) = (0, 0);
    for p in img.pixels() {
        let [r, g, b, _] = p.0.map(|c| c as i32);
        green += (g > r + 60 && g > b + 60) as u32;
        red += (r > g + 60 && r > b + 60) as u32;
    }
    assert!(green > 1000 && red == 0, "green {green}, red {red}");
    let _ = std::fs::remove_dir_all(&dir);
}

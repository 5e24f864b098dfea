//! Every sample opens a window: an X server (Xvfb) of its own, each
//! program run with `--window`, a resize, a screenshot that is not blank,
//! validation-clean.

use std::path::PathBuf;

use lanterna_tests::window::{check_clean, summary, XServer};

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

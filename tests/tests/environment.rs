//! Context creation in a broken environment: each failure is an error that
//! names what to install or change, never a panic. Each case runs the
//! probe-context binary in a child process with its own environment.

use std::process::Command;

fn probe(env: &[(&str, &str)]) -> (bool, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_probe-context"));
    cmd.env("LANTERNA_VALIDATION", "1");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("probe-context runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !text.contains("panicked"),
        "the probe panicked instead of returning an error:\n{text}"
    );
    (out.status.success(), text)
}

#[test]
fn the_normal_environment_gets_a_device() {
    let (ok, text) = probe(&[]);
    assert!(ok, "{text}");
    assert!(text.starts_with("ok: "), "{text}");
}

#[test]
fn no_driver_names_the_driver_package() {
    let missing = "/nonexistent/lanterna_icd.json";
    let (ok, text) = probe(&[("VK_DRIVER_FILES", missing), ("VK_ICD_FILENAMES", missing)]);
    assert!(!ok, "{text}");
    assert!(text.contains("mesa-vulkan-drivers"), "{text}");
}

#[test]
fn no_loader_names_the_loader_package() {
    let (ok, text) = probe(&[("LANTERNA_VULKAN_LIBRARY", "/nonexistent/libvulkan.so.1")]);
    assert!(!ok, "{text}");
    assert!(text.contains("libvulkan1"), "{text}");
}

#[test]
fn no_validation_layer_names_the_layer_package() {
    let (ok, text) = probe(&[("VK_LAYER_PATH", "/nonexistent")]);
    assert!(!ok, "{text}");
    assert!(text.contains("vulkan-validationlayers"), "{text}");
    // Without validation the same environment works.
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_probe-context"));
    let out = cmd
        .env("LANTERNA_VALIDATION", "0")
        .env("VK_LAYER_PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn lanterna_device_picks_by_name_and_lists_what_it_passed_over() {
    let (ok, text) = probe(&[("LANTERNA_DEVICE", "no-such-gpu-anywhere")]);
    assert!(!ok, "{text}");
    assert!(
        text.contains("LANTERNA_DEVICE='no-such-gpu-anywhere'"),
        "{text}"
    );

    // The device found without a filter is found again by part of its name.
    let (_, normal) = probe(&[]);
    let name = normal.trim().trim_start_matches("ok: ").to_string();
    let part: String = name.chars().take(4).collect::<String>().to_uppercase();
    let (ok, text) = probe(&[("LANTERNA_DEVICE", &part)]);
    assert!(ok, "{text}");
    assert_eq!(text.trim().trim_start_matches("ok: "), name);
}

#[test]
fn faults_from_the_environment_are_checked_and_fire() {
    let (ok, text) = probe(&[("LANTERNA_FAULT", "submit:explode@1")]);
    assert!(!ok, "{text}");
    assert!(
        text.contains("LANTERNA_FAULT item 'submit:explode@1'"),
        "{text}"
    );
    let (ok, text) = probe(&[("LANTERNA_FAULT", "allocate:out-of-device-memory@1")]);
    assert!(!ok, "the probe's first allocation fails: {text}");
    assert!(text.contains("out of device memory"), "{text}");
}

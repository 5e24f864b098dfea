//! GLSL compiled by glslc (shaderc, Debian package `glslc`, installed by
//! `ci/setup`): modules written the way other projects write them, with
//! what naga cannot express (`layout(constant_id = N)`).

use std::io::Write;
use std::process::{Command, Stdio};

/// Compiles `source` for `stage` (`vert`, `frag` or `comp`) with
/// `glslc --target-env=vulkan1.3`; panics with glslc's message, or with
/// how to install it.
pub fn glslc(source: &str, stage: &str) -> Vec<u32> {
    let mut child = Command::new("glslc")
        .args([
            &format!("-fshader-stage={stage}"),
            "--target-env=vulkan1.3",
            "-o",
            "-",
            "-",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| {
            panic!("cannot run glslc ({e}): install it with ci/setup (apt-get install glslc)")
        });
    child
        .stdin
        .take()
        .expect("piped stdin")
        .write_all(source.as_bytes())
        .expect("glslc reads its input");
    let out = child.wait_with_output().expect("glslc runs");
    assert!(
        out.status.success(),
        "glslc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    lanterna::reflect::words_from_bytes(&out.stdout, "glslc output").expect("glslc writes SPIR-V")
}

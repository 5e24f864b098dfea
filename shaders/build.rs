//! Compiles every GLSL file under glsl/ to SPIR-V 1.3 with naga and embeds
//! the words as `&'static [u32]` constants (see src/lib.rs).

#[path = "src/compile.rs"]
#[allow(dead_code)]
mod compile;

use std::fmt::Write as _;
use std::path::Path;

/// Replaces each `#include "name.glsl"` line with that file of `dir` (one
/// level; naga's front end has no #include). The included text keeps a
/// marker comment so errors can be traced.
fn expand_includes(source: &str, dir: &Path, shown: &str) -> Result<String, String> {
    let mut out = String::new();
    for (i, line) in source.lines().enumerate() {
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            let path = dir.join(name);
            println!("cargo:rerun-if-changed={}", path.display());
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("{shown}:{}: cannot include \"{name}\": {e}", i + 1))?;
            out.push_str(&format!("// begin {name}\n{text}\n// end {name}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}

fn main() {
    let glsl_dir = Path::new("glsl");
    println!("cargo:rerun-if-changed=glsl");
    println!("cargo:rerun-if-changed=src/compile.rs");
    let mut files: Vec<_> = std::fs::read_dir(glsl_dir)
        .expect("shaders/glsl/ must exist")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .and_then(compile::ShaderStage::from_extension)
                .is_some()
        })
        .collect();
    files.sort();

    let mut out = String::new();
    let mut all = String::new();
    let mut failures = Vec::new();
    for path in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let ext = path.extension().unwrap().to_string_lossy();
        let stage = compile::ShaderStage::from_extension(&ext).unwrap();
        let source = std::fs::read_to_string(path).expect("readable GLSL file");
        let shown = format!("shaders/glsl/{file}");
        let source = match expand_includes(&source, glsl_dir, &shown) {
            Ok(s) => s,
            Err(e) => {
                failures.push(e);
                continue;
            }
        };
        match compile::compile_glsl(&source, stage, &shown) {
            Ok(words) => {
                let ident = file.replace(['.', '-'], "_").to_uppercase();
                writeln!(
                    out,
                    "/// `glsl/{file}` compiled to SPIR-V 1.3 ({} words).",
                    words.len()
                )
                .unwrap();
                write!(out, "pub static {ident}: &[u32] = &[").unwrap();
                for (i, w) in words.iter().enumerate() {
                    if i % 8 == 0 {
                        out.push_str("\n    ");
                    }
                    write!(out, "{w:#010x}, ").unwrap();
                }
                out.push_str("\n];\n\n");
                writeln!(
                    out,
                    "/// The source of `glsl/{file}`, `#include`s expanded.\npub static {ident}_GLSL: &str = {source:?};\n"
                )
                .unwrap();
                writeln!(
                    all,
                    "    EmbeddedShader {{ file: {file:?}, stage: ShaderStage::{stage:?}, words: {ident}, source: {ident}_GLSL }},"
                )
                .unwrap();
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    if !failures.is_empty() {
        for f in &failures {
            println!("cargo:warning={f}");
        }
        panic!("GLSL compilation failed:\n{}", failures.join("\n"));
    }
    writeln!(out, "/// Every embedded shader, in file-name order.").unwrap();
    writeln!(out, "pub static ALL: &[EmbeddedShader] = &[\n{all}];").unwrap();
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("shaders.rs");
    std::fs::write(dest, out).expect("writable OUT_DIR");
}

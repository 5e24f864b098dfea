//! Compiles GLSL files with Lanterna's options (SPIR-V 1.3, no Y flip,
//! names kept) and reports errors as `file:line:column: ...`.
//!
//! `cargo run -p lanterna-shaders --example glslc -- FILE.{vert,frag,comp}... [--out DIR]`
//! writes FILE.spv beside each file, or into DIR.

use std::path::{Path, PathBuf};

fn main() -> std::process::ExitCode {
    let mut files = Vec::new();
    let mut out_dir: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--out" {
            out_dir = args.next().map(PathBuf::from);
        } else {
            files.push(PathBuf::from(a));
        }
    }
    let mut failed = false;
    for f in files {
        match compile(&f, out_dir.as_deref()) {
            Ok(out) => println!("{} -> {}", f.display(), out.display()),
            Err(e) => {
                eprintln!("{e}");
                failed = true;
            }
        }
    }
    if failed {
        std::process::ExitCode::FAILURE
    } else {
        std::process::ExitCode::SUCCESS
    }
}

fn compile(path: &Path, out_dir: Option<&Path>) -> Result<PathBuf, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let stage = lanterna_shaders::ShaderStage::from_extension(ext).ok_or_else(|| {
        format!(
            "{}: the extension must be .vert, .frag or .comp",
            path.display()
        )
    })?;
    let source = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let words = lanterna_shaders::compile_glsl(&source, stage, &path.display().to_string())
        .map_err(|e| e.to_string())?;
    let name = format!(
        "{}.spv",
        path.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default()
    );
    let out = match out_dir {
        Some(d) => d.join(name),
        None => path.with_file_name(name),
    };
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&out, bytes).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(out)
}

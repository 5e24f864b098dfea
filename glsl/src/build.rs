//! Compiling a crate's GLSL at build time, from its `build.rs`:
//!
//! ```no_run
//! // The main() of a downstream crate's build.rs, with `lanterna-glsl` in
//! // [build-dependencies]:
//! lanterna_glsl::build::Shaders::new("shaders")
//!     .include_dir("shaders/include")
//!     .run();
//! ```
//!
//! and in the crate, `include!(concat!(env!("OUT_DIR"), "/shaders.rs"));`,
//! which defines one `pub static NAME_STAGE: &[u32]` a shader (`sky.frag`
//! → `SKY_FRAG`). A shader that does not compile fails the build with its
//! `file:line:column: message`, as rustc's own errors read, and cargo
//! rebuilds when any shader or included file changes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::compile::{compile_file_expanded, CompileError, GlslOptions, ShaderStage};

/// One shader compiled by [`Shaders::compile`].
#[derive(Debug, Clone)]
pub struct Compiled {
    /// Its file name (within the directory).
    pub file: String,
    /// Its stage, from the extension.
    pub stage: ShaderStage,
    /// The Rust identifier of its constant (`SKY_FRAG`).
    pub ident: String,
    /// The SPIR-V words.
    pub words: Vec<u32>,
    /// The source with its `#include`s expanded.
    pub source: String,
    /// Every file it read (itself and its includes).
    pub files: Vec<PathBuf>,
}

/// The shaders of one directory, compiled for a build script.
#[derive(Debug, Clone)]
pub struct Shaders {
    dir: PathBuf,
    options: GlslOptions,
    output: String,
    embed_sources: bool,
}

impl Shaders {
    /// Every `.vert`, `.frag` and `.comp` file of `dir` (relative to the
    /// crate's root, where build scripts run).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Shaders {
            dir: dir.into(),
            options: GlslOptions::default(),
            output: "shaders.rs".to_string(),
            embed_sources: false,
        }
    }

    /// Adds a directory for `#include` (the shader's own directory is
    /// always searched first for `#include "file"`).
    pub fn include_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.options.include_path.push(dir.into());
        self
    }

    /// Defines a macro for every shader.
    pub fn define(mut self, name: &str, value: &str) -> Self {
        self.options.defines.push((name.into(), value.into()));
        self
    }

    /// The file written in `OUT_DIR` (`shaders.rs` by default).
    pub fn output(mut self, name: &str) -> Self {
        self.output = name.to_string();
        self
    }

    /// Also embeds each shader's expanded source as `NAME_GLSL: &str`.
    pub fn embed_sources(mut self, yes: bool) -> Self {
        self.embed_sources = yes;
        self
    }

    /// Compiles every shader, in file-name order; every error, not just the
    /// first.
    pub fn compile(&self) -> Result<Vec<Compiled>, Vec<CompileError>> {
        let mut files: Vec<PathBuf> = match std::fs::read_dir(&self.dir) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| ShaderStage::of_path(p).is_some())
                .collect(),
            Err(e) => {
                return Err(vec![CompileError {
                    name: self.dir.display().to_string(),
                    stage: ShaderStage::Vertex,
                    phase: crate::CompilePhase::Include,
                    line: None,
                    column: None,
                    message: format!("cannot list the shader directory: {e}"),
                }])
            }
        };
        files.sort();
        let mut out = Vec::new();
        let mut errors = Vec::new();
        for path in files {
            let file = path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            let stage = ShaderStage::of_path(&path).unwrap_or(ShaderStage::Vertex);
            match compile_file_expanded(&path, &self.options) {
                Ok((words, expanded)) => {
                    let mut files = vec![path.clone()];
                    files.extend(expanded.files);
                    out.push(Compiled {
                        ident: ident(&file),
                        file,
                        stage,
                        words,
                        source: expanded.text,
                        files,
                    })
                }
                Err(e) => errors.push(e),
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    /// The Rust source of the constants of `compiled`.
    pub fn rust_source(&self, compiled: &[Compiled]) -> String {
        let mut out = String::new();
        for c in compiled {
            let _ = writeln!(
                out,
                "/// `{}` compiled to SPIR-V {}.{} ({} words).",
                c.file,
                crate::SPIRV_VERSION.0,
                crate::SPIRV_VERSION.1,
                c.words.len()
            );
            let _ = write!(out, "pub static {}: &[u32] = &[", c.ident);
            for (i, w) in c.words.iter().enumerate() {
                if i % 8 == 0 {
                    out.push_str("\n    ");
                }
                let _ = write!(out, "{w:#010x}, ");
            }
            out.push_str("\n];\n\n");
            if self.embed_sources {
                let _ = writeln!(
                    out,
                    "/// The source of `{}`, `#include`s expanded.\npub static {}_GLSL: &str = {:?};\n",
                    c.file, c.ident, c.source
                );
            }
        }
        out
    }

    /// For `build.rs`: compiles, writes `OUT_DIR/<output>`, tells cargo
    /// what to watch, and returns what was compiled; on errors prints each
    /// as a cargo warning and panics with all of them (the build fails with
    /// `file:line:column: message` lines).
    pub fn run(&self) -> Vec<Compiled> {
        self.run_with(|_| String::new())
    }

    /// [`Shaders::run`], appending `extra(&compiled)` to the written file
    /// (an index of the shaders, say).
    pub fn run_with(&self, extra: impl FnOnce(&[Compiled]) -> String) -> Vec<Compiled> {
        println!("cargo:rerun-if-changed={}", self.dir.display());
        for d in &self.options.include_path {
            println!("cargo:rerun-if-changed={}", d.display());
        }
        let compiled = match self.compile() {
            Ok(c) => c,
            Err(errors) => {
                for e in &errors {
                    println!("cargo:warning={e}");
                }
                let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
                panic!("GLSL compilation failed:\n{}", list.join("\n"));
            }
        };
        for c in &compiled {
            for f in &c.files {
                println!("cargo:rerun-if-changed={}", f.display());
            }
        }
        let mut text = self.rust_source(&compiled);
        text.push_str(&extra(&compiled));
        let out_dir = std::env::var_os("OUT_DIR").expect("OUT_DIR is set for build scripts");
        let dest = Path::new(&out_dir).join(&self.output);
        if let Err(e) = std::fs::write(&dest, text) {
            panic!("cannot write {}: {e}", dest.display());
        }
        compiled
    }
}

/// `sky-box.frag` → `SKY_BOX_FRAG`.
fn ident(file: &str) -> String {
    file.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect()
}

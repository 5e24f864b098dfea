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
//! → `SKY_FRAG`), or a [`GlslSource`](crate::GlslSource) for a shader
//! with specialization constants. A shader that does not compile fails the build with its
//! `file:line:column: message`, as rustc's own errors read, and cargo
//! rebuilds when any shader or included file changes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::compile::{CompileError, GlslOptions, ShaderStage};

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
    /// Its specialization constants (`layout(constant_id = N)`). A shader
    /// with any is written as a `GlslSource`, not as words (`words` holds
    /// its defaults).
    pub constants: Vec<crate::Constant>,
    /// The macros it was compiled with.
    pub defines: Vec<(String, String)>,
}

/// The shaders of one directory, compiled for a build script.
///
/// A shader that declares specialization constants (`layout(constant_id =
/// N) const ...`) keeps them: naga cannot write `OpSpecConstant`, so such a
/// file becomes a `pub static NAME: lanterna::glsl::GlslSource` (checked
/// here, parsed again at run time by `ShaderModule::from_glsl_source`),
/// whose pipelines get words written for their values — `Draw::specialize`
/// and `ComputePipeline::specialized` work on it as on glslc's modules.
/// Every other file is `pub static NAME: &[u32]`.
#[derive(Debug, Clone)]
pub struct Shaders {
    dir: PathBuf,
    options: GlslOptions,
    output: String,
    embed_sources: bool,
    /// Files left out.
    excluded: Vec<String>,
    /// The path the generated code names `GlslSource` by.
    glsl_path: String,
    /// Per file: its stage (for a file whose extension names none) and
    /// defines of its own.
    files: Vec<FileOptions>,
}

/// One file's own options: its name, its stage, its defines.
type FileOptions = (String, Option<ShaderStage>, Vec<(String, String)>);

impl Shaders {
    /// Every `.vert`, `.frag` and `.comp` file of `dir` (and every
    /// `NAME.vert.wgsl`, `NAME.frag.wgsl`, `NAME.comp.wgsl`, compiled as
    /// WGSL by [`compile_wgsl`](crate::compile_wgsl)) (relative to the
    /// crate's root, where build scripts run).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Shaders {
            dir: dir.into(),
            options: GlslOptions::default(),
            output: "shaders.rs".to_string(),
            embed_sources: false,
            excluded: Vec::new(),
            files: Vec::new(),
            glsl_path: "lanterna::glsl".to_string(),
        }
    }

    /// The path the generated code reaches this crate by, for the
    /// `GlslSource` of shaders with specialization constants:
    /// `lanterna::glsl` (the default, for crates that depend on
    /// `lanterna`) or `lanterna_glsl` (for one that depends on this crate
    /// directly).
    pub fn glsl_path(mut self, path: &str) -> Self {
        self.glsl_path = path.to_string();
        self
    }

    /// Leaves `file` (a name within the directory) out: one another tool
    /// compiles, or one meant to be `#include`d only.
    pub fn exclude(mut self, file: &str) -> Self {
        self.excluded.push(file.to_string());
        self
    }

    /// Compiles `file` as `stage` whatever its extension (`sky.glsl` as a
    /// fragment shader, say), which also adds it when its extension names
    /// no stage.
    pub fn stage_of(mut self, file: &str, stage: ShaderStage) -> Self {
        self.file_entry(file).1 = Some(stage);
        self
    }

    /// Defines a macro for `file` alone (beside [`Shaders::define`]'s, which
    /// every shader gets; the file's wins).
    pub fn define_for(mut self, file: &str, name: &str, value: &str) -> Self {
        self.file_entry(file)
            .2
            .push((name.to_string(), value.to_string()));
        self
    }

    fn file_entry(
        &mut self,
        file: &str,
    ) -> &mut (String, Option<ShaderStage>, Vec<(String, String)>) {
        let at = match self.files.iter().position(|f| f.0 == file) {
            Some(i) => i,
            None => {
                self.files.push((file.to_string(), None, Vec::new()));
                self.files.len() - 1
            }
        };
        &mut self.files[at]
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
        let name_of = |p: &Path| {
            p.file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let staged = |p: &Path| self.files.iter().find(|f| f.0 == name_of(p));
        let mut files: Vec<PathBuf> = match std::fs::read_dir(&self.dir) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    ShaderStage::of_path(p).is_some()
                        || crate::wgsl_stage_of(&name_of(p)).is_some()
                        || staged(p).is_some_and(|f| f.1.is_some())
                })
                .filter(|p| !self.excluded.contains(&name_of(p)))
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
            let own = staged(&path);
            let wgsl = crate::wgsl_stage_of(&file);
            let stage = own
                .and_then(|f| f.1)
                .or(wgsl)
                .or_else(|| ShaderStage::of_path(&path))
                .unwrap_or(ShaderStage::Vertex);
            if wgsl.is_some() {
                match compile_wgsl_file(&path, &file, stage) {
                    Ok(c) => out.push(c),
                    Err(e) => errors.push(e),
                }
                continue;
            }
            let mut options = self.options.clone();
            if let Some(f) = own {
                for (k, v) in &f.2 {
                    options.defines.retain(|(name, _)| name != k);
                    options.defines.push((k.clone(), v.clone()));
                }
            }
            let compiled = crate::GlslModule::parse_file(&path, stage, &options)
                .and_then(|m| m.spirv(&[]).map(|w| (w, m)).map_err(|e| vec![e]));
            match compiled {
                Ok((words, module)) => {
                    let mut files = vec![path.clone()];
                    files.extend(module.expanded().files.iter().cloned());
                    out.push(Compiled {
                        ident: ident(&file),
                        file,
                        stage,
                        words,
                        source: module.expanded().text.clone(),
                        files,
                        constants: module.constants().to_vec(),
                        defines: options.defines.clone(),
                    })
                }
                Err(e) => errors.extend(e),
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
            if !c.constants.is_empty() {
                let names: Vec<String> = c
                    .constants
                    .iter()
                    .map(|k| format!("{} (id {})", k.name.as_deref().unwrap_or("?"), k.id))
                    .collect();
                let _ = writeln!(
                    out,
                    "/// `{}`, its specialization constants kept: {}. Create it with\n\
                     /// `ShaderModule::from_glsl_source`.",
                    c.file,
                    names.join(", ")
                );
                let _ = writeln!(
                    out,
                    "pub static {}: {path}::GlslSource = {path}::GlslSource {{\n    name: {:?},\n    \
                     stage: {path}::ShaderStage::{:?},\n    text: {:?},\n    defines: &{:?},\n}};\n",
                    c.ident,
                    c.file,
                    c.stage,
                    c.source,
                    c.defines
                        .iter()
                        .map(|(k, v)| (k.as_str(), v.as_str()))
                        .collect::<Vec<_>>(),
                    path = self.glsl_path,
                );
                continue;
            }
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
    /// what to watch, and returns what was compiled. On errors it reports
    /// every one, of every file, as a `file:line:column: message` line
    /// through cargo's error channel (`cargo::error=`), and ends the build
    /// script with exit code 1: no panic, no backtrace.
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
                for line in report(&errors) {
                    println!("cargo::error={line}");
                }
                std::process::exit(1);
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
            println!("cargo::error=cannot write {}: {e}", dest.display());
            std::process::exit(1);
        }
        compiled
    }
}

/// One line an error, as [`Shaders::run`] reports them: `file:line:column:
/// message`, a multi-line message (naga's source excerpt) folded onto it.
pub fn report(errors: &[CompileError]) -> Vec<String> {
    errors
        .iter()
        .map(|e| {
            e.to_string()
                .lines()
                .map(str::trim_end)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect()
}

/// `sky-box.frag` → `SKY_BOX_FRAG`.
/// A WGSL file compiled (it has no includes, defines or constants).
fn compile_wgsl_file(
    path: &Path,
    file: &str,
    stage: ShaderStage,
) -> Result<Compiled, CompileError> {
    let source = std::fs::read_to_string(path).map_err(|e| CompileError {
        name: path.display().to_string(),
        stage,
        phase: crate::CompilePhase::Include,
        line: None,
        column: None,
        message: format!("cannot read the shader: {e}"),
    })?;
    let words = crate::compile_wgsl(&source, stage, file)?;
    Ok(Compiled {
        file: file.to_string(),
        stage,
        ident: ident(file),
        words,
        source,
        files: vec![path.to_path_buf()],
        constants: Vec::new(),
        defines: Vec::new(),
    })
}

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

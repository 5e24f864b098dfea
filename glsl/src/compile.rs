//! GLSL → SPIR-V through naga, with `#include` expanded first and error
//! positions mapped back to the file they are in.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::include::{expand, Expanded};

/// A shader stage GLSL can be compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaderStage {
    /// Vertex shader (`.vert`).
    Vertex,
    /// Fragment shader (`.frag`).
    Fragment,
    /// Compute shader (`.comp`).
    Compute,
    /// Ray-generation shader of a ray-tracing pipeline (`.rgen.wgsl`; WGSL
    /// only: naga's GLSL front end has no ray-tracing stages).
    RayGeneration,
    /// Miss shader of a ray-tracing pipeline (`.rmiss.wgsl`).
    Miss,
    /// Closest-hit shader of a ray-tracing pipeline (`.rchit.wgsl`).
    ClosestHit,
    /// Any-hit shader of a ray-tracing pipeline (`.rahit.wgsl`).
    AnyHit,
}

impl ShaderStage {
    /// The stage of a file, from its extension (`.vert`, `.frag`, `.comp`).
    pub fn of_path(path: &Path) -> Option<Self> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Self::from_extension)
    }

    /// [`ShaderStage::of_path`], or the error naming the file that says
    /// which extensions name a stage.
    pub fn of_file(path: &Path) -> Result<Self, CompileError> {
        Self::of_path(path).ok_or_else(|| CompileError {
            name: path.display().to_string(),
            stage: ShaderStage::Vertex,
            phase: CompilePhase::Include,
            line: None,
            column: None,
            message: "the file's extension names no stage: use .vert, .frag or .comp (or .rgen, .rmiss, .rchit, .rahit for WGSL)".into(),
        })
    }

    /// The stage a file extension names: `vert`, `frag` or `comp`, and
    /// glslang's `rgen`, `rmiss`, `rchit` and `rahit` for the ray-tracing
    /// stages (WGSL only).
    pub fn from_extension(ext: &str) -> Option<Self> {
        match ext {
            "vert" => Some(ShaderStage::Vertex),
            "frag" => Some(ShaderStage::Fragment),
            "comp" => Some(ShaderStage::Compute),
            "rgen" => Some(ShaderStage::RayGeneration),
            "rmiss" => Some(ShaderStage::Miss),
            "rchit" => Some(ShaderStage::ClosestHit),
            "rahit" => Some(ShaderStage::AnyHit),
            _ => None,
        }
    }

    /// The file extension that names it (`vert`, ..., `rahit`).
    pub fn extension(self) -> &'static str {
        match self {
            ShaderStage::Vertex => "vert",
            ShaderStage::Fragment => "frag",
            ShaderStage::Compute => "comp",
            ShaderStage::RayGeneration => "rgen",
            ShaderStage::Miss => "rmiss",
            ShaderStage::ClosestHit => "rchit",
            ShaderStage::AnyHit => "rahit",
        }
    }

    /// Whether it is a stage of a ray-tracing pipeline.
    pub fn is_ray_tracing(self) -> bool {
        matches!(
            self,
            ShaderStage::RayGeneration
                | ShaderStage::Miss
                | ShaderStage::ClosestHit
                | ShaderStage::AnyHit
        )
    }

    pub(crate) fn to_naga(self) -> naga::ShaderStage {
        match self {
            ShaderStage::Vertex => naga::ShaderStage::Vertex,
            ShaderStage::Fragment => naga::ShaderStage::Fragment,
            ShaderStage::Compute => naga::ShaderStage::Compute,
            ShaderStage::RayGeneration => naga::ShaderStage::RayGeneration,
            ShaderStage::Miss => naga::ShaderStage::Miss,
            ShaderStage::ClosestHit => naga::ShaderStage::ClosestHit,
            ShaderStage::AnyHit => naga::ShaderStage::AnyHit,
        }
    }
}

/// Which step of the compilation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompilePhase {
    /// Reading the file or expanding an `#include`.
    Include,
    /// Parsing the GLSL (syntax, unknown names, unsupported constructs).
    Parse,
    /// naga's validation of the parsed module (types, uniformity, limits).
    Validate,
    /// Writing SPIR-V.
    Write,
}

/// A GLSL shader that did not compile, with the file and position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompileError {
    /// The file the error is in: the name given to the shader (usually
    /// its file name), or the included file where the error lies.
    pub name: String,
    /// The stage it was compiled for.
    pub stage: ShaderStage,
    /// Which step failed.
    pub phase: CompilePhase,
    /// 1-based line of the first error, when naga gave one.
    pub line: Option<u32>,
    /// 1-based column of the first error, when naga gave one.
    pub column: Option<u32>,
    /// naga's message, with the source excerpt it points at.
    pub message: String,
}

impl fmt::Display for CompileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        write!(
            f,
            ": {:?} shader failed to {}: {}",
            self.stage,
            match self.phase {
                CompilePhase::Include => "include a file",
                CompilePhase::Parse => "parse",
                CompilePhase::Validate => "validate",
                CompilePhase::Write => "write as SPIR-V",
            },
            self.message.trim_end()
        )
    }
}

impl std::error::Error for CompileError {}

impl CompileError {
    /// Several errors as one: the first's place, every message joined with
    /// "; " (what the one-error functions report).
    pub fn join(errors: Vec<CompileError>) -> CompileError {
        merge(errors)
    }
}

/// The SPIR-V version Lanterna's shaders are written as.
pub const SPIRV_VERSION: (u8, u8) = (1, 3);

/// Compiles GLSL 450 `source` for `stage` to SPIR-V 1.3 words. `name` (a file
/// name, usually) appears in errors with the line and column.
///
/// The options suit Vulkan GLSL: no Y flip (naga's default
/// `ADJUST_COORDINATE_SPACE` is off), and debug names (`OpName`) are always
/// written, so reflection sees every variable and block by name.
pub fn compile_glsl(
    source: &str,
    stage: ShaderStage,
    name: &str,
) -> Result<Vec<u32>, CompileError> {
    compile_glsl_with(source, stage, name, &[])
}

/// [`compile_glsl`] with preprocessor macros defined before the source's
/// first line, as `#define NAME VALUE` would (`VALUE` may be empty).
pub fn compile_glsl_with(
    source: &str,
    stage: ShaderStage,
    name: &str,
    defines: &[(&str, &str)],
) -> Result<Vec<u32>, CompileError> {
    let options = GlslOptions {
        defines: defines
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        ..GlslOptions::default()
    };
    compile(source, stage, name, &options)
}

/// How GLSL is compiled: where `#include`s are looked for, and macros.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GlslOptions {
    /// Directories `#include "file"` (after the including file's own
    /// directory) and `#include <file>` look in, in order.
    pub include_path: Vec<PathBuf>,
    /// The directory of the source, for `#include "file"` relative to it
    /// (set by [`compile_file`](crate::compile_file)); `None`: the current directory.
    pub dir: Option<PathBuf>,
    /// Macros defined before the first line, as `#define NAME VALUE`.
    pub defines: Vec<(String, String)>,
}

impl GlslOptions {
    /// Adds a directory to the include path.
    pub fn include_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.include_path.push(dir.into());
        self
    }

    /// Defines a macro.
    pub fn define(mut self, name: &str, value: &str) -> Self {
        self.defines.push((name.to_string(), value.to_string()));
        self
    }
}

/// Compiles GLSL 450 `source` (named `name` in errors) for `stage`, its
/// `#include`s expanded against `options.include_path`; an error names the
/// file (the included one, where the error is there) with line and column.
pub fn compile(
    source: &str,
    stage: ShaderStage,
    name: &str,
    options: &GlslOptions,
) -> Result<Vec<u32>, CompileError> {
    compile_expanded(
        &expand_source(source, stage, name, options)?,
        stage,
        name,
        options,
    )
}

/// The error of a plain compile of a shader with specialization constants.
pub(crate) fn with_constants(name: &str, stage: ShaderStage, what: &str) -> CompileError {
    CompileError {
        name: name.to_string(),
        stage,
        phase: CompilePhase::Write,
        line: None,
        column: None,
        message: format!(
            "it declares specialization constants ({what}, layout(constant_id)), which plain \
             SPIR-V words cannot keep: compile it with GlslModule (lanterna's \
             ShaderModule::from_glsl does), which writes the words for each pipeline's values"
        ),
    }
}

pub(crate) fn expand_source(
    source: &str,
    stage: ShaderStage,
    name: &str,
    options: &GlslOptions,
) -> Result<Expanded, CompileError> {
    expand(source, name, options.dir.as_deref(), &options.include_path).map_err(|e| CompileError {
        name: e.file,
        stage,
        phase: CompilePhase::Include,
        line: Some(e.line),
        column: None,
        message: e.message,
    })
}

fn compile_expanded(
    expanded: &Expanded,
    stage: ShaderStage,
    name: &str,
    options: &GlslOptions,
) -> Result<Vec<u32>, CompileError> {
    compile_expanded_all(expanded, stage, name, options).map_err(merge)
}

/// Errors as one: the first's place, every message (what the one-error
/// functions report).
pub(crate) fn merge(mut errors: Vec<CompileError>) -> CompileError {
    if errors.is_empty() {
        return CompileError {
            name: String::new(),
            stage: ShaderStage::Vertex,
            phase: CompilePhase::Parse,
            line: None,
            column: None,
            message: "no error was given".into(),
        };
    }
    let messages: Vec<String> = errors.iter().map(|e| e.message.clone()).collect();
    let mut first = errors.remove(0);
    first.message = messages.join("; ");
    first
}

fn compile_expanded_all(
    expanded: &Expanded,
    stage: ShaderStage,
    name: &str,
    options: &GlslOptions,
) -> Result<Vec<u32>, Vec<CompileError>> {
    let (module, info) = parse_validate(expanded, stage, name, options)?;
    if let Some((_, o)) = module.overrides.iter().next() {
        let what = o.name.as_deref().unwrap_or("a constant");
        return Err(vec![with_constants(name, stage, what)]);
    }
    write_spirv(&module, &info, stage).map_err(|e| {
        vec![fail_at(expanded, stage, name)(
            CompilePhase::Write,
            None,
            None,
            e,
        )]
    })
}

/// A closure that makes an error at a position of the expanded text, as
/// the file and line it came from.
pub(crate) fn fail_at<'a>(
    expanded: &'a Expanded,
    stage: ShaderStage,
    name: &'a str,
) -> impl Fn(CompilePhase, Option<u32>, Option<u32>, String) -> CompileError + 'a {
    move |phase, line: Option<u32>, column: Option<u32>, message: String| {
        let (file, line) = match line.and_then(|l| expanded.origin(l)) {
            Some((f, l)) => (f.to_string(), Some(l)),
            None => (name.to_string(), line),
        };
        CompileError {
            name: file,
            stage,
            phase,
            line,
            column,
            message,
        }
    }
}

/// Parses and validates the expanded source: naga's module and its
/// validation info.
pub(crate) fn parse_validate(
    expanded: &Expanded,
    stage: ShaderStage,
    name: &str,
    options: &GlslOptions,
) -> Result<(naga::Module, naga::valid::ModuleInfo), Vec<CompileError>> {
    let source = expanded.text.as_str();
    let fail = fail_at(expanded, stage, name);
    if stage.is_ray_tracing() {
        return Err(vec![CompileError {
            name: name.to_string(),
            stage,
            phase: CompilePhase::Parse,
            line: None,
            column: None,
            message: format!(
                "naga's GLSL front end has no {stage:?} stage: write the shader in WGSL \
                 (NAME.{}.wgsl) or compile it with glslc",
                stage.extension()
            ),
        }]);
    }
    let plain = crate::binding_arrays::drop_nonuniform(source);
    let parsed = plain.as_deref().unwrap_or(source);
    let mut frontend = naga::front::glsl::Frontend::default();
    let mut naga_options = naga::front::glsl::Options::from(stage.to_naga());
    for (k, v) in &options.defines {
        naga_options.defines.insert(k.clone(), v.clone());
    }
    let mut module = frontend.parse(&naga_options, parsed).map_err(|errors| {
        // Every error, each at its own place.
        errors
            .errors
            .iter()
            .map(|e| {
                let span = e.meta;
                // Spans that fall outside the source carry no position.
                let loc = span
                    .to_range()
                    .filter(|r| r.start <= source.len() && source.is_char_boundary(r.start))
                    .map(|_| span.location(source));
                fail(
                    CompilePhase::Parse,
                    loc.map(|l| l.line_number),
                    loc.map(|l| l.line_position),
                    e.kind.to_string(),
                )
            })
            .collect::<Vec<_>>()
    })?;
    crate::binding_arrays::retype(&mut module);
    let info = validator().validate(&module).map_err(|e| {
        let loc = e
            .spans()
            .next()
            .map(|(span, _)| *span)
            .filter(|s| {
                s.to_range()
                    .is_some_and(|r| r.start <= source.len() && source.is_char_boundary(r.start))
            })
            .map(|s| s.location(source));
        vec![fail(
            CompilePhase::Validate,
            loc.map(|l| l.line_number),
            loc.map(|l| l.line_position),
            error_chain(&e),
        )]
    })?;
    Ok((module, info))
}

pub(crate) fn validator() -> naga::valid::Validator {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
}

/// Writes a module without overrides as SPIR-V 1.3 words.
pub(crate) fn write_spirv(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    stage: ShaderStage,
) -> Result<Vec<u32>, String> {
    let mut spv_options = naga::back::spv::Options {
        // VK_KHR_ray_tracing_pipeline's modules are SPIR-V 1.4 (its
        // VK_KHR_spirv_1_4 dependency); every other stage stays at 1.3.
        lang_version: if stage.is_ray_tracing() {
            (1, 4)
        } else {
            SPIRV_VERSION
        },
        ..Default::default()
    };
    spv_options
        .flags
        .remove(naga::back::spv::WriterFlags::ADJUST_COORDINATE_SPACE);
    spv_options
        .flags
        .insert(naga::back::spv::WriterFlags::DEBUG);
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: stage.to_naga(),
        entry_point: "main".to_string(),
    };
    let mut words = naga::back::spv::write_vec(module, info, &spv_options, Some(&pipeline))
        .map_err(|e| e.to_string())?;
    crate::binding_arrays::declare_capabilities(module, &mut words);
    Ok(words)
}

/// The error and its sources, joined with ": ".
pub(crate) fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut source = e.source();
    while let Some(inner) = source {
        s.push_str(": ");
        s.push_str(&inner.to_string());
        source = inner.source();
    }
    s
}

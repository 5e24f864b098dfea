//! Compiling GLSL files: read with their `#include`s expanded, parsed
//! into a [`GlslModule`] and written as SPIR-V words (a file with
//! specialization constants is refused here: it needs a `GlslModule`).

use std::path::Path;

use crate::compile::{merge, with_constants, CompileError, GlslOptions, ShaderStage};
use crate::include::Expanded;
use crate::module::GlslModule;

/// Reads and compiles the GLSL file at `path`, its stage from its
/// extension (`.vert`, `.frag`, `.comp`), includes relative to it first.
pub fn compile_file(path: &Path, options: &GlslOptions) -> Result<Vec<u32>, CompileError> {
    Ok(compile_file_expanded(path, options)?.0)
}

/// [`compile_file`], also giving the expanded source (with the files it
/// read).
pub fn compile_file_expanded(
    path: &Path,
    options: &GlslOptions,
) -> Result<(Vec<u32>, Expanded), CompileError> {
    let stage = ShaderStage::of_file(path)?;
    compile_file_as(path, stage, options).map_err(merge)
}

/// Compiles the GLSL file at `path` as `stage` (whatever its extension),
/// its `#include`s expanded; every error, each with its own file, line and
/// column (naga reports several parse errors at once).
pub fn compile_file_as(
    path: &Path,
    stage: ShaderStage,
    options: &GlslOptions,
) -> Result<(Vec<u32>, Expanded), Vec<CompileError>> {
    let module = GlslModule::parse_file(path, stage, options)?;
    if let Some(c) = module.constants().first() {
        return Err(vec![with_constants(
            &path.display().to_string(),
            stage,
            c.name.as_deref().unwrap_or("a constant"),
        )]);
    }
    let words = module.spirv(&[]).map_err(|e| vec![e])?;
    Ok((words, module.expanded().clone()))
}

//! WGSL → SPIR-V 1.3 (naga's WGSL front end), for the shaders naga's GLSL
//! front end cannot express: atomics above all (a culling pass that
//! compacts the surviving draws with `atomicAdd`). The entry point is
//! `main`; errors carry the file, line and column as GLSL errors do.

use crate::compile::{
    error_chain, validator, write_spirv, CompileError, CompilePhase, ShaderStage,
};

/// Compiles WGSL `source`, whose entry point `main` is a `stage` shader,
/// to SPIR-V 1.3 words (debug names kept, no Y flip). `name` appears in
/// errors with the line and column.
///
/// ```
/// let words = lanterna_glsl::compile_wgsl(
///     "@compute @workgroup_size(1) fn main() {}",
///     lanterna_glsl::ShaderStage::Compute,
///     "empty.comp.wgsl",
/// )
/// .unwrap();
/// assert_eq!(words[0], 0x0723_0203);
/// ```
pub fn compile_wgsl(
    source: &str,
    stage: ShaderStage,
    name: &str,
) -> Result<Vec<u32>, CompileError> {
    let fail = |phase, at: Option<naga::SourceLocation>, message: String| CompileError {
        name: name.to_string(),
        stage,
        phase,
        line: at.map(|l| l.line_number),
        column: at.map(|l| l.line_position),
        message,
    };
    let module = naga::front::wgsl::parse_str(source).map_err(|e| {
        let at = e.location(source);
        fail(CompilePhase::Parse, at, e.message().to_string())
    })?;
    let entry = module.entry_points.iter().find(|e| e.name == "main");
    match entry {
        Some(e) if e.stage == stage.to_naga() => {}
        Some(e) => {
            return Err(fail(
                CompilePhase::Validate,
                None,
                format!(
                    "its entry point main is a {:?} shader, not a {stage:?} one: name the file for its stage (.vert.wgsl, .frag.wgsl, .comp.wgsl, .rgen.wgsl, .rmiss.wgsl, .rchit.wgsl, .rahit.wgsl)",
                    e.stage
                ),
            ))
        }
        None => {
            return Err(fail(
                CompilePhase::Validate,
                None,
                "it has no entry point named main: name the shader's entry point main".into(),
            ))
        }
    }
    let info = validator().validate(&module).map_err(|e| {
        let at = e.spans().next().map(|(span, _)| span.location(source));
        fail(CompilePhase::Validate, at, error_chain(&e))
    })?;
    write_spirv(&module, &info, stage).map_err(|m| fail(CompilePhase::Write, None, m))
}

/// The stage a WGSL file's name gives: `cull.comp.wgsl` is a compute
/// shader (`None` when the name before `.wgsl` names no stage).
pub fn wgsl_stage_of(file: &str) -> Option<ShaderStage> {
    let stem = file.strip_suffix(".wgsl")?;
    let ext = stem.rsplit_once('.')?.1;
    ShaderStage::from_extension(ext)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomics_compile_and_errors_name_the_place() {
        let ok = "@group(0) @binding(0) var<storage, read_write> count: atomic<u32>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    atomicAdd(&count, 1u);
}";
        let words = compile_wgsl(ok, ShaderStage::Compute, "count.comp.wgsl").unwrap();
        assert_eq!(words[0], 0x0723_0203);
        let err = compile_wgsl(
            "fn main() {\n  let x = ;\n}",
            ShaderStage::Compute,
            "bad.comp.wgsl",
        )
        .unwrap_err();
        assert!(err.to_string().starts_with("bad.comp.wgsl:2:"), "{err}");
        let err = compile_wgsl(ok, ShaderStage::Fragment, "count.frag.wgsl").unwrap_err();
        assert!(err.message.contains("not a Fragment"), "{err}");
        assert_eq!(wgsl_stage_of("cull.comp.wgsl"), Some(ShaderStage::Compute));
        assert_eq!(wgsl_stage_of("cull.wgsl"), None);
    }
}

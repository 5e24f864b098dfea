//! A GLSL module kept as naga's IR, so that its specialization constants
//! (`layout(constant_id = N) const ...`) survive: naga's SPIR-V writer
//! cannot write `OpSpecConstant`, so the words are written for each set of
//! values instead, with naga's override processing (what wgpu does for
//! WGSL `override`s).

use std::path::Path;

use crate::compile::{
    expand_source, fail_at, parse_validate, write_spirv, CompileError, CompilePhase, GlslOptions,
    ShaderStage,
};
use crate::include::Expanded;

/// The scalar type of a specialization constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstantType {
    /// `bool`.
    Bool,
    /// `int`.
    I32,
    /// `uint`.
    U32,
    /// `float`.
    F32,
    /// `double`.
    F64,
}

/// One specialization constant of a [`GlslModule`].
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// Its GLSL name.
    pub name: Option<String>,
    /// Its `constant_id`.
    pub id: u32,
    /// Its type.
    pub ty: ConstantType,
    /// Its default (the initializer), as a number (a bool is 0 or 1).
    pub default: Option<f64>,
}

/// A GLSL shader parsed and validated by naga, its `#include`s expanded
/// and its specialization constants kept. [`GlslModule::spirv`] writes
/// SPIR-V 1.3 words with the constants set to given values (the others
/// keep their defaults).
///
/// ```
/// use lanterna_glsl::{GlslModule, GlslOptions, ShaderStage, ConstantType};
///
/// let module = GlslModule::parse(
///     "#version 450\n\
///      layout(constant_id = 3) const float LEVEL = 0.25;\n\
///      layout(location = 0) out vec4 c;\n\
///      void main() { c = vec4(LEVEL); }",
///     ShaderStage::Fragment,
///     "level.frag",
///     &GlslOptions::default(),
/// )
/// .unwrap();
/// let c = &module.constants()[0];
/// assert_eq!((c.name.as_deref(), c.id, c.ty, c.default), (Some("LEVEL"), 3, ConstantType::F32, Some(0.25)));
/// let defaults = module.spirv(&[]).unwrap();
/// let half = module.spirv(&[(3, 0.5)]).unwrap();
/// assert_ne!(defaults, half);
/// assert!(module.spirv(&[(9, 1.0)]).is_err()); // no constant 9
/// ```
#[derive(Debug, Clone)]
pub struct GlslModule {
    name: String,
    stage: ShaderStage,
    module: naga::Module,
    info: naga::valid::ModuleInfo,
    constants: Vec<Constant>,
    expanded: Expanded,
    /// The words with every constant at its default, written once.
    defaults: Vec<u32>,
}

impl GlslModule {
    /// Parses and validates `source` (named `name` in errors) for `stage`;
    /// errors name the file, line and column, every one naga reports.
    pub fn parse(
        source: &str,
        stage: ShaderStage,
        name: &str,
        options: &GlslOptions,
    ) -> Result<Self, Vec<CompileError>> {
        let expanded = expand_source(source, stage, name, options).map_err(|e| vec![e])?;
        Self::from_expanded(expanded, stage, name, options)
    }

    /// Reads and parses the file at `path` as `stage`, `#include "file"`
    /// looked for beside it first.
    pub fn parse_file(
        path: &Path,
        stage: ShaderStage,
        options: &GlslOptions,
    ) -> Result<Self, Vec<CompileError>> {
        let name = path.display().to_string();
        let source = crate::include::read_source(path).map_err(|e| {
            vec![CompileError {
                name: name.clone(),
                stage,
                phase: CompilePhase::Include,
                line: None,
                column: None,
                message: format!("cannot read it: {e}"),
            }]
        })?;
        let mut options = options.clone();
        options.dir = path.parent().map(Path::to_path_buf);
        let expanded = expand_source(&source, stage, &name, &options).map_err(|e| vec![e])?;
        Self::from_expanded(expanded, stage, &name, &options)
    }

    fn from_expanded(
        expanded: Expanded,
        stage: ShaderStage,
        name: &str,
        options: &GlslOptions,
    ) -> Result<Self, Vec<CompileError>> {
        let (module, info) = parse_validate(&expanded, stage, name, options)?;
        let fail = fail_at(&expanded, stage, name);
        let mut constants = Vec::new();
        for (_, o) in module.overrides.iter() {
            let what = o.name.clone().unwrap_or_else(|| "(unnamed)".to_string());
            let Some(id) = o.id else {
                return Err(vec![fail(
                    CompilePhase::Validate,
                    None,
                    None,
                    format!("specialization constant {what} has no constant_id"),
                )]);
            };
            let ty = match module.types[o.ty].inner {
                naga::TypeInner::Scalar(s) => match (s.kind, s.width) {
                    (naga::ScalarKind::Bool, _) => Some(ConstantType::Bool),
                    (naga::ScalarKind::Sint, 4) => Some(ConstantType::I32),
                    (naga::ScalarKind::Uint, 4) => Some(ConstantType::U32),
                    (naga::ScalarKind::Float, 4) => Some(ConstantType::F32),
                    (naga::ScalarKind::Float, 8) => Some(ConstantType::F64),
                    _ => None,
                },
                _ => None,
            };
            let Some(ty) = ty else {
                return Err(vec![fail(
                    CompilePhase::Validate,
                    None,
                    None,
                    format!(
                        "specialization constant {what} (constant_id {id}) is not a bool, int, \
                         uint, float or double"
                    ),
                )]);
            };
            let default = o.init.and_then(|e| match module.global_expressions[e] {
                naga::Expression::Literal(l) => literal_value(l),
                _ => None,
            });
            constants.push(Constant {
                name: o.name.clone(),
                id: u32::from(id),
                ty,
                default,
            });
        }
        constants.sort_by_key(|c| c.id);
        drop(fail);
        let mut out = GlslModule {
            name: name.to_string(),
            stage,
            module,
            info,
            constants,
            expanded,
            defaults: Vec::new(),
        };
        // Written once with the defaults, so that a module that cannot be
        // written fails here, where the file is named, not at a pipeline.
        out.defaults = out.write(&[]).map_err(|e| vec![e])?;
        Ok(out)
    }

    /// The name errors give.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The stage it was parsed for.
    pub fn stage(&self) -> ShaderStage {
        self.stage
    }

    /// Its specialization constants, by `constant_id`.
    pub fn constants(&self) -> &[Constant] {
        &self.constants
    }

    /// The source with its `#include`s expanded, and the files it read.
    pub fn expanded(&self) -> &Expanded {
        &self.expanded
    }

    /// SPIR-V 1.3 words with the constants `values` names (by
    /// `constant_id`) set, the others at their defaults. A value given as a
    /// number: a bool is nonzero for true; an integer must be whole and in
    /// range. An id the module lacks, or a value that does not fit, is a
    /// [`CompilePhase::Write`] error naming the file.
    pub fn spirv(&self, values: &[(u32, f64)]) -> Result<Vec<u32>, CompileError> {
        if values.is_empty() {
            return Ok(self.defaults.clone());
        }
        self.write(values)
    }

    fn write(&self, values: &[(u32, f64)]) -> Result<Vec<u32>, CompileError> {
        let fail = |message: String| CompileError {
            name: self.name.clone(),
            stage: self.stage,
            phase: CompilePhase::Write,
            line: None,
            column: None,
            message,
        };
        if self.module.overrides.is_empty() && values.is_empty() {
            return write_spirv(&self.module, &self.info, self.stage).map_err(fail);
        }
        let mut constants = naga::back::PipelineConstants::default();
        for &(id, v) in values {
            let Some(c) = self.constants.iter().find(|c| c.id == id) else {
                return Err(fail(format!("it has no specialization constant {id}")));
            };
            let v = match c.ty {
                ConstantType::Bool => f64::from(u8::from(v != 0.0)),
                _ => v,
            };
            constants.insert(id.to_string(), v);
        }
        let (module, info) = naga::back::pipeline_constants::process_overrides(
            &self.module,
            &self.info,
            Some((self.stage.to_naga(), "main")),
            &constants,
        )
        .map_err(|e| fail(format!("cannot set its specialization constants: {e}")))?;
        write_spirv(&module, &info, self.stage).map_err(fail)
    }
}

/// A shader whose specialization constants a build script kept: its
/// source with `#include`s expanded, and its macros. `build::Shaders`
/// writes one of these (instead of SPIR-V words) for each file that
/// declares `layout(constant_id = N)` constants; it was parsed and
/// validated at build time, and [`GlslSource::module`] parses it again
/// where it is used (0.25–0.9 ms for Lanterna's compute shaders of 21–101
/// lines, release build; each specialized variant then costs 0.05–0.2 ms,
/// a tenth of creating its pipeline on lavapipe: `ci/bench spec`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GlslSource {
    /// The file it came from, for errors.
    pub name: &'static str,
    /// Its stage.
    pub stage: ShaderStage,
    /// The source, `#include`s expanded.
    pub text: &'static str,
    /// The macros it was compiled with.
    pub defines: &'static [(&'static str, &'static str)],
}

impl GlslSource {
    /// Parses and validates it again: the module whose words
    /// [`GlslModule::spirv`] writes for each set of values.
    pub fn module(&self) -> Result<GlslModule, Vec<CompileError>> {
        let options = GlslOptions {
            defines: self
                .defines
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            ..GlslOptions::default()
        };
        GlslModule::parse(self.text, self.stage, self.name, &options)
    }
}

fn literal_value(l: naga::Literal) -> Option<f64> {
    Some(match l {
        naga::Literal::Bool(b) => f64::from(u8::from(b)),
        naga::Literal::I32(v) => f64::from(v),
        naga::Literal::U32(v) => f64::from(v),
        naga::Literal::F32(v) => f64::from(v),
        naga::Literal::F64(v) => v,
        _ => return None,
    })
}

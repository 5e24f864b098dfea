//! Shader modules from GLSL (the `glsl` feature): compiled by naga
//! through lanterna-glsl, and for a module with specialization constants
//! the variants written for each set of values a pipeline asks for.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use ash::vk;
use lanterna_glsl::{GlslOptions, ShaderStage};

use super::{ShaderModule, Stage};
use crate::context::{Context, Shared};
use crate::error::{Result, VkContext};
use crate::reflect::{Scalar, ScalarKind, ShaderType, SpecConstant, SpecValue};

/// The GLSL stage of `stage`; naga compiles vertex, fragment and compute.
fn glsl_stage(stage: Stage, name: &str) -> Result<ShaderStage> {
    match stage {
        Stage::Vertex => Ok(ShaderStage::Vertex),
        Stage::Fragment => Ok(ShaderStage::Fragment),
        Stage::Compute => Ok(ShaderStage::Compute),
        other => Err(crate::Error::InvalidInput {
            what: format!("GLSL stage of '{name}'"),
            why: format!(
                "naga compiles vertex, fragment and compute shaders, not {other:?}; compile it \
                 with glslc and use ShaderModule::new"
            ),
        }),
    }
}

/// A specializable module's source and the `VkShaderModule`s written from
/// it, by values (`raw` holds the defaults).
pub(crate) struct Variants {
    glsl: lanterna_glsl::GlslModule,
    written: std::sync::Mutex<Vec<Written>>,
}

/// One variant: the (constant_id, value) pairs it was written for.
type Written = (Vec<(u32, SpecValue)>, vk::ShaderModule);

impl Variants {
    /// The `VkShaderModule` for `values` (written now the first time),
    /// `raw` (the defaults') for none; never through a
    /// `VkSpecializationInfo`.
    pub(crate) fn raw_for(
        &self,
        shared: &Arc<Shared>,
        raw: vk::ShaderModule,
        values: &[(u32, SpecValue)],
    ) -> Result<(vk::ShaderModule, bool)> {
        if values.is_empty() {
            return Ok((raw, false));
        }
        let mut written = self.written.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, raw)) = written.iter().find(|(k, _)| k == values) {
            return Ok((*raw, false));
        }
        let numbers: Vec<(u32, f64)> = values.iter().map(|&(id, x)| (id, as_number(x))).collect();
        let words = self.glsl.spirv(&numbers)?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: naga wrote and validated these words from a module that
        // already passed reflection with its defaults; the device copies
        // them before returning.
        let raw = unsafe { shared.device().create_shader_module(&info, None) }
            .vk("vkCreateShaderModule")?;
        written.push((values.to_vec(), raw));
        Ok((raw, false))
    }

    /// How many variants were written.
    pub(crate) fn count(&self) -> usize {
        self.written.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// Destroys the variants written (their module is being dropped).
    pub(crate) fn destroy(&self, shared: &Shared) {
        let written = self.written.lock().unwrap_or_else(|e| e.into_inner());
        for &(_, raw) in written.iter() {
            // SAFETY: pipelines keep no reference to their modules after
            // creation; each variant was made by this device.
            unsafe { shared.device().destroy_shader_module(raw, None) };
        }
    }
}

impl ShaderModule {
    /// Creates a module from a parsed GLSL module. Without specialization
    /// constants it is [`ShaderModule::new`] on its words. With them, the
    /// module keeps naga's IR: reflection lists the constants (name, id,
    /// type, default), and each pipeline that sets values gets words
    /// written for them, once per set of values (naga cannot write
    /// `OpSpecConstant`, so the values are applied before SPIR-V is
    /// written, as wgpu does for WGSL overrides).
    pub fn from_glsl_module(ctx: &Context, glsl: lanterna_glsl::GlslModule) -> Result<Self> {
        let words = glsl.spirv(&[])?;
        let mut module = Self::new(ctx, glsl.name(), &words)?;
        if glsl.constants().is_empty() {
            return Ok(module);
        }
        module.reflection.spec_constants = glsl.constants().iter().map(spec_constant).collect();
        let mut h = DefaultHasher::new();
        module.content_hash.hash(&mut h);
        glsl.expanded().text.hash(&mut h);
        module.content_hash = h.finish();
        module.variants = Some(Box::new(Variants {
            glsl,
            written: std::sync::Mutex::new(Vec::new()),
        }));
        Ok(module)
    }

    /// Creates a module from a [`GlslSource`](lanterna_glsl::GlslSource)
    /// that a build script wrote (`build::Shaders` writes one for each
    /// shader with specialization constants): parsed again here, its
    /// constants kept for [`Draw::specialize`](crate::graph::Draw::specialize)
    /// and [`ComputePipeline::specialized`](crate::ComputePipeline::specialized).
    pub fn from_glsl_source(ctx: &Context, source: &lanterna_glsl::GlslSource) -> Result<Self> {
        let glsl = source.module().map_err(lanterna_glsl::CompileError::join)?;
        Self::from_glsl_module(ctx, glsl)
    }

    /// Compiles GLSL 450 `source` for `stage` (vertex, fragment or compute)
    /// with naga and creates the module; `name` (a file name, usually)
    /// appears in errors. A compile error is an [`Error::Compile`](crate::Error::Compile) with
    /// the file, line and column.
    ///
    /// ```no_run
    /// # fn f(ctx: &lanterna::Context) -> lanterna::Result<()> {
    /// let fs = lanterna::ShaderModule::from_glsl(
    ///     ctx,
    ///     "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }",
    ///     lanterna::Stage::Fragment,
    ///     "white.frag",
    /// )?;
    /// # Ok(()) }
    /// ```
    pub fn from_glsl(ctx: &Context, source: &str, stage: Stage, name: &str) -> Result<Self> {
        Self::from_glsl_with(ctx, source, stage, name, &GlslOptions::default())
    }

    /// [`ShaderModule::from_glsl`] with options: the `#include` search path
    /// and macros ([`GlslOptions`]).
    pub fn from_glsl_with(
        ctx: &Context,
        source: &str,
        stage: Stage,
        name: &str,
        options: &GlslOptions,
    ) -> Result<Self> {
        let glsl =
            lanterna_glsl::GlslModule::parse(source, glsl_stage(stage, name)?, name, options)
                .map_err(lanterna_glsl::CompileError::join)?;
        Self::from_glsl_module(ctx, glsl)
    }

    /// Reads and compiles a GLSL file (its stage from the extension:
    /// `.vert`, `.frag`, `.comp`); `#include "file"` looks beside it first,
    /// then along `options.include_path`.
    pub fn from_glsl_file(
        ctx: &Context,
        path: &std::path::Path,
        options: &GlslOptions,
    ) -> Result<Self> {
        let stage = ShaderStage::of_file(path)?;
        let glsl = lanterna_glsl::GlslModule::parse_file(path, stage, options)
            .map_err(lanterna_glsl::CompileError::join)?;
        Self::from_glsl_module(ctx, glsl)
    }
}

/// A specialization value as the number naga's override processing takes.
fn as_number(v: SpecValue) -> f64 {
    match v {
        SpecValue::Bool(b) => f64::from(u8::from(b)),
        SpecValue::I32(x) => f64::from(x),
        SpecValue::U32(x) => f64::from(x),
        SpecValue::F32(x) => f64::from(x),
        SpecValue::I64(x) => x as f64,
        SpecValue::U64(x) => x as f64,
        SpecValue::F64(x) => x,
    }
}

/// A GLSL module's constant as reflection describes one.
fn spec_constant(c: &lanterna_glsl::Constant) -> SpecConstant {
    use lanterna_glsl::ConstantType as T;
    let (kind, bits) = match c.ty {
        T::Bool => (ScalarKind::Bool, 32),
        T::I32 => (ScalarKind::SInt, 32),
        T::U32 => (ScalarKind::UInt, 32),
        T::F32 => (ScalarKind::Float, 32),
        T::F64 => (ScalarKind::Float, 64),
    };
    let default = c.default.map(|d| match c.ty {
        T::Bool => SpecValue::Bool(d != 0.0),
        T::I32 => SpecValue::I32(d as i32),
        T::U32 => SpecValue::U32(d as u32),
        T::F32 => SpecValue::F32(d as f32),
        T::F64 => SpecValue::F64(d),
    });
    SpecConstant {
        id: c.id,
        name: c.name.clone(),
        ty: ShaderType::Scalar(Scalar { kind, bits }),
        default,
    }
}

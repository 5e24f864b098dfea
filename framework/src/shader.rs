//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use crate::error::{Result, VkContext};
use crate::reflect::{self, Reflection, Scalar, ScalarKind, ShaderType, SpecConstant, SpecValue};

pub use crate::reflect::Stage;
use lanterna_glsl::{GlslOptions, ShaderStage};

/// SPIR-V's `ShaderRecordBufferKHR` storage class.
const SHADER_RECORD_BUFFER: u32 = 5343;

/// Whether a module that passed the structural scan declares an
/// `OpVariable` of storage class `class`.
fn declares_storage_class(words: &[u32], class: u32) -> bool {
    let mut at = 5;
    while at < words.len() {
        let (len, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if len == 0 || at + len > words.len() {
            return false;
        }
        // OpVariable: result type, result id, storage class.
        if opcode == 59 && len >= 4 && words[at + 3] == class {
            return true;
        }
        at += len;
    }
    false
}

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

/// The SPIR-V magic number, first word of every module.
pub const SPIRV_MAGIC: u32 = 0x0723_0203;

/// The most bytes a `.spv` file may hold for [`ShaderModule::from_spv_file`]
/// and `lanterna reflect` (64 MiB; the largest real module measured is
/// under 2 MiB).
pub const SPIRV_FILE_LIMIT: u64 = 64 << 20;

/// A `VkShaderModule` with the name it is known by in error messages.
pub struct ShaderModule {
    shared: Arc<Shared>,
    raw: vk::ShaderModule,
    name: String,
    reflection: Reflection,
    content_hash: u64,
    /// It declares shader-record data (`shaderRecordEXT`, a
    /// `ShaderRecordBufferKHR` variable).
    shader_record: bool,
    /// For GLSL with specialization constants: naga's module, and the
    /// modules written for each set of values pipelines asked for.
    variants: Option<Box<Variants>>,
}

/// A specializable module's source and the `VkShaderModule`s written from
/// it, by values (`raw` holds the defaults).
struct Variants {
    glsl: lanterna_glsl::GlslModule,
    written: std::sync::Mutex<Vec<Written>>,
}

/// One variant: the (constant_id, value) pairs it was written for.
type Written = (Vec<(u32, SpecValue)>, vk::ShaderModule);

impl std::fmt::Debug for ShaderModule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShaderModule")
            .field("name", &self.name)
            .field("stage", &self.reflection.stage)
            .finish()
    }
}

impl ShaderModule {
    /// Creates a module from SPIR-V words and reflects it. A malformed,
    /// truncated or unsupported module is an [`Error::Reflect`](crate::Error::Reflect) naming
    /// `name`; a module whose capabilities need a feature the context lacks
    /// (a runtime descriptor array without descriptor indexing, say) is an
    /// [`Error::ShaderNeedsFeature`](crate::Error::ShaderNeedsFeature); one
    /// whose capabilities need a feature Lanterna never enables (64-bit
    /// floats, say) is an [`Error::UnsupportedCapability`](crate::Error::UnsupportedCapability).
    /// Nothing reaches the driver then.
    pub fn new(ctx: &Context, name: &str, words: &[u32]) -> Result<Self> {
        let reflection = reflect::reflect_entry(words, name)?;
        if let Some((capability, needs)) = reflect::capabilities(words)
            .into_iter()
            .find_map(crate::Feature::never_enabled)
        {
            return Err(crate::Error::UnsupportedCapability {
                module: name.to_string(),
                capability,
                needs,
            });
        }
        if let Some((capability, feature)) = reflect::needed_features(words)
            .into_iter()
            .find(|(_, f)| !ctx.features().contains(*f))
        {
            return Err(crate::Error::ShaderNeedsFeature {
                module: name.to_string(),
                capability,
                feature,
                device: ctx.device_info().name.clone(),
            });
        }
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        let shared = ctx.shared.clone();
        // SAFETY: `words` passed the structural scan and reflection; the
        // device copies them before returning.
        let raw = unsafe { shared.device().create_shader_module(&info, None) }
            .vk("vkCreateShaderModule")?;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        words.hash(&mut h);
        Ok(ShaderModule {
            shared,
            raw,
            name: name.to_string(),
            reflection,
            content_hash: h.finish(),
            shader_record: declares_storage_class(words, SHADER_RECORD_BUFFER),
            variants: None,
        })
    }

    /// Whether it declares shader-record data (`shaderRecordEXT`).
    pub(crate) fn declares_shader_record(&self) -> bool {
        self.shader_record
    }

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

    /// The `VkShaderModule` for a stage specialized with `values`, and
    /// whether the values still go in a `VkSpecializationInfo` (false for
    /// a GLSL module whose words were written with them).
    pub(crate) fn raw_for(&self, values: &[(u32, SpecValue)]) -> Result<(vk::ShaderModule, bool)> {
        let Some(v) = &self.variants else {
            return Ok((self.raw, true));
        };
        if values.is_empty() {
            return Ok((self.raw, false));
        }
        let mut written = v.written.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, raw)) = written.iter().find(|(k, _)| k == values) {
            return Ok((*raw, false));
        }
        let numbers: Vec<(u32, f64)> = values.iter().map(|&(id, x)| (id, as_number(x))).collect();
        let words = v.glsl.spirv(&numbers)?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: naga wrote and validated these words from a module that
        // already passed reflection with its defaults; the device copies
        // them before returning.
        let raw = unsafe { self.shared.device().create_shader_module(&info, None) }
            .vk("vkCreateShaderModule")?;
        written.push((values.to_vec(), raw));
        Ok((raw, false))
    }

    /// How many specialized variants of a GLSL module with specialization
    /// constants have been written so far (0 for any other module).
    pub fn variant_count(&self) -> usize {
        self.variants.as_ref().map_or(0, |v| {
            v.written.lock().unwrap_or_else(|e| e.into_inner()).len()
        })
    }

    /// Creates a module from the bytes of a `.spv` file (either byte
    /// order, as SPIR-V allows) and reflects it; a length that is not whole
    /// words, or a malformed module, is an
    /// [`Error::Reflect`](crate::Error::Reflect) naming `name`.
    ///
    /// ```
    /// # fn main() -> lanterna::Result<()> {
    /// let ctx = lanterna::Context::new()?;
    /// let bytes: Vec<u8> = lanterna_shaders::TRIANGLE_VERT.iter().flat_map(|w| w.to_le_bytes()).collect();
    /// let module = lanterna::ShaderModule::from_spv(&ctx, "triangle.vert.spv", &bytes)?;
    /// assert_eq!(module.reflection().stage, lanterna::Stage::Vertex);
    /// # Ok(())
    /// # }
    /// ```
    pub fn from_spv(ctx: &Context, name: &str, bytes: &[u8]) -> Result<Self> {
        let words = reflect::words_from_bytes(bytes, name)?;
        Self::new(ctx, name, &words)
    }

    /// Reads a `.spv` file as hostile input (a regular file of at most
    /// [`SPIRV_FILE_LIMIT`] bytes: a FIFO, a device or a directory is an
    /// [`Error::File`](crate::Error::File) with its path) and creates the
    /// module, named by the path.
    pub fn from_spv_file(ctx: &Context, path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = crate::files::read_bounded(path, SPIRV_FILE_LIMIT)?;
        Self::from_spv(ctx, &path.display().to_string(), &bytes)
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

    /// What reflection found in the module (its first entry point).
    pub fn reflection(&self) -> &Reflection {
        &self.reflection
    }

    /// A hash of the SPIR-V words, for caches.
    pub fn content_hash(&self) -> u64 {
        self.content_hash
    }

    /// The name used in error messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The stage the module runs in.
    pub fn stage(&self) -> Stage {
        self.reflection.stage
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: pipelines keep no reference to their modules after creation.
        unsafe { self.shared.device().destroy_shader_module(self.raw, None) };
        if let Some(v) = &self.variants {
            let written = v.written.lock().unwrap_or_else(|e| e.into_inner());
            for &(_, raw) in written.iter() {
                // SAFETY: as above; each variant was made by this device.
                unsafe { self.shared.device().destroy_shader_module(raw, None) };
            }
        }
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

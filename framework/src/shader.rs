//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use std::hash::{Hash, Hasher};

use crate::error::{Result, VkContext};
use crate::reflect::{self, Reflection};

pub use crate::reflect::Stage;
use lanterna_glsl::{GlslOptions, ShaderStage};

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
}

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
    /// `name`; nothing reaches the driver then.
    pub fn new(ctx: &Context, name: &str, words: &[u32]) -> Result<Self> {
        let reflection = reflect::reflect_entry(words, name)?;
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
        let words = lanterna_glsl::compile(source, glsl_stage(stage, name)?, name, options)?;
        Self::new(ctx, name, &words)
    }

    /// Reads and compiles a GLSL file (its stage from the extension:
    /// `.vert`, `.frag`, `.comp`); `#include "file"` looks beside it first,
    /// then along `options.include_path`.
    pub fn from_glsl_file(
        ctx: &Context,
        path: &std::path::Path,
        options: &GlslOptions,
    ) -> Result<Self> {
        let words = lanterna_glsl::compile_file(path, options)?;
        Self::new(ctx, &path.display().to_string(), &words)
    }

    /// What reflection found in the module (its first entry point).
    pub fn reflection(&self) -> &Reflection {
        &self.reflection
    }

    /// A hash of the SPIR-V words, for caches.
    pub fn content_hash(&self) -> u64 {
        self.content_hash
    }

    pub(crate) fn raw(&self) -> vk::ShaderModule {
        self.raw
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
    }
}

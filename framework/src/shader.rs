//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use std::hash::{Hash, Hasher};

use crate::error::{Result, VkContext};
use crate::reflect::{self, Reflection, SpecValue};

pub use crate::reflect::Stage;

#[cfg(feature = "glsl")]
mod glsl;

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
    #[cfg(feature = "glsl")]
    variants: Option<Box<glsl::Variants>>,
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
            #[cfg(feature = "glsl")]
            variants: None,
        })
    }

    /// Whether it declares shader-record data (`shaderRecordEXT`).
    pub(crate) fn declares_shader_record(&self) -> bool {
        self.shader_record
    }

    /// The `VkShaderModule` for a stage specialized with `values`, and
    /// whether the values still go in a `VkSpecializationInfo` (false for
    /// a GLSL module whose words were written with them).
    pub(crate) fn raw_for(&self, values: &[(u32, SpecValue)]) -> Result<(vk::ShaderModule, bool)> {
        #[cfg(feature = "glsl")]
        if let Some(v) = &self.variants {
            return v.raw_for(&self.shared, self.raw, values);
        }
        let _ = values;
        Ok((self.raw, true))
    }

    /// How many specialized variants of a GLSL module with specialization
    /// constants have been written so far (0 for any other module).
    pub fn variant_count(&self) -> usize {
        #[cfg(feature = "glsl")]
        if let Some(v) = &self.variants {
            return v.count();
        }
        0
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
        #[cfg(feature = "glsl")]
        if let Some(v) = &self.variants {
            v.destroy(&self.shared);
        }
    }
}

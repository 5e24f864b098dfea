//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};

/// The SPIR-V magic number, first word of every module.
pub const SPIRV_MAGIC: u32 = 0x0723_0203;

/// A pipeline stage a shader runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Vertex shader.
    Vertex,
    /// Fragment shader.
    Fragment,
    /// Compute shader.
    Compute,
}

impl Stage {
    /// The Vulkan stage flag.
    pub fn to_vk(self) -> vk::ShaderStageFlags {
        match self {
            Stage::Vertex => vk::ShaderStageFlags::VERTEX,
            Stage::Fragment => vk::ShaderStageFlags::FRAGMENT,
            Stage::Compute => vk::ShaderStageFlags::COMPUTE,
        }
    }
}

/// A `VkShaderModule` with the name it is known by in error messages.
pub struct ShaderModule {
    shared: Arc<Shared>,
    raw: vk::ShaderModule,
    name: String,
    stage: Stage,
}

impl std::fmt::Debug for ShaderModule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShaderModule")
            .field("name", &self.name)
            .field("stage", &self.stage)
            .finish()
    }
}

impl ShaderModule {
    /// Creates a module from SPIR-V words. The words must start with the
    /// SPIR-V header (magic number and four more words).
    pub fn new(ctx: &Context, name: &str, stage: Stage, words: &[u32]) -> Result<Self> {
        if words.len() < 5 || words[0] != SPIRV_MAGIC {
            return Err(Error::InvalidInput {
                what: format!("SPIR-V module '{name}'"),
                why: format!(
                    "{} words, first word {:#010x}: a module starts with the magic \
                     number 0x07230203 and a five-word header",
                    words.len(),
                    words.first().copied().unwrap_or(0)
                ),
            });
        }
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        let shared = ctx.shared.clone();
        // SAFETY: `words` is a SPIR-V module with a valid header; the device
        // copies it before returning.
        let raw = unsafe { shared.device().create_shader_module(&info, None) }
            .vk("vkCreateShaderModule")?;
        Ok(ShaderModule {
            shared,
            raw,
            name: name.to_string(),
            stage,
        })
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
        self.stage
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: pipelines keep no reference to their modules after creation.
        unsafe { self.shared.device().destroy_shader_module(self.raw, None) };
    }
}

//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};

/// The SPIR-V magic number, first word of every module.
pub const SPIRV_MAGIC: u32 = 0x0723_0203;

/// A pipeline stage a shader runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// Vertex shader.
    Vertex,
    /// Tessellation control shader.
    TessellationControl,
    /// Tessellation evaluation shader.
    TessellationEvaluation,
    /// Geometry shader.
    Geometry,
    /// Fragment shader.
    Fragment,
    /// Compute shader.
    Compute,
    /// Task (amplification) shader.
    Task,
    /// Mesh shader.
    Mesh,
    /// Ray generation shader.
    RayGeneration,
    /// Ray intersection shader.
    Intersection,
    /// Any-hit shader.
    AnyHit,
    /// Closest-hit shader.
    ClosestHit,
    /// Miss shader.
    Miss,
    /// Callable shader.
    Callable,
}

impl Stage {
    /// The Vulkan stage flag.
    pub fn to_vk(self) -> vk::ShaderStageFlags {
        use vk::ShaderStageFlags as F;
        match self {
            Stage::Vertex => F::VERTEX,
            Stage::TessellationControl => F::TESSELLATION_CONTROL,
            Stage::TessellationEvaluation => F::TESSELLATION_EVALUATION,
            Stage::Geometry => F::GEOMETRY,
            Stage::Fragment => F::FRAGMENT,
            Stage::Compute => F::COMPUTE,
            Stage::Task => F::TASK_EXT,
            Stage::Mesh => F::MESH_EXT,
            Stage::RayGeneration => F::RAYGEN_KHR,
            Stage::Intersection => F::INTERSECTION_KHR,
            Stage::AnyHit => F::ANY_HIT_KHR,
            Stage::ClosestHit => F::CLOSEST_HIT_KHR,
            Stage::Miss => F::MISS_KHR,
            Stage::Callable => F::CALLABLE_KHR,
        }
    }

    /// The lower-case name used in messages and JSON (`vertex`, `fragment`,
    /// `tessellation_control`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::TessellationControl => "tessellation_control",
            Stage::TessellationEvaluation => "tessellation_evaluation",
            Stage::Geometry => "geometry",
            Stage::Fragment => "fragment",
            Stage::Compute => "compute",
            Stage::Task => "task",
            Stage::Mesh => "mesh",
            Stage::RayGeneration => "ray_generation",
            Stage::Intersection => "intersection",
            Stage::AnyHit => "any_hit",
            Stage::ClosestHit => "closest_hit",
            Stage::Miss => "miss",
            Stage::Callable => "callable",
        }
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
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

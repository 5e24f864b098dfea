//! Shader modules: SPIR-V words handed to the device.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use std::hash::{Hash, Hasher};

use crate::error::{Result, VkContext};
use crate::reflect::{self, Reflection};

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
    /// truncated or unsupported module is an [`Error::Reflect`] naming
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

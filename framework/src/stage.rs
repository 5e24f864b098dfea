//! The pipeline stages a shader runs in: below both reflection (which
//! finds a module's stage) and the errors (which name stages), so neither
//! imports the other for it.

use ash::vk;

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

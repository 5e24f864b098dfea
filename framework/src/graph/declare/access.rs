//! How a pass uses a resource, and what that means for synchronization:
//! pipeline stage, access mask, image layout, read or write.

use ash::vk;

/// What a color attachment starts with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadOp {
    /// Cleared to this color.
    Clear([f32; 4]),
    /// The previous contents, kept.
    Load,
    /// Undefined: every pixel will be overwritten.
    DontCare,
}

/// What a depth attachment starts with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DepthLoad {
    /// Cleared to this depth.
    Clear(f32),
    /// The previous contents, kept.
    Load,
    /// Undefined.
    DontCare,
}

/// The shader stage that reads or writes a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaderUse {
    /// The vertex shader.
    Vertex,
    /// The fragment shader.
    Fragment,
    /// A compute shader.
    Compute,
    /// The shaders of a ray-tracing pipeline.
    RayTracing,
}

impl ShaderUse {
    fn stage(self) -> vk::PipelineStageFlags2 {
        match self {
            ShaderUse::Vertex => vk::PipelineStageFlags2::VERTEX_SHADER,
            ShaderUse::Fragment => vk::PipelineStageFlags2::FRAGMENT_SHADER,
            ShaderUse::Compute => vk::PipelineStageFlags2::COMPUTE_SHADER,
            ShaderUse::RayTracing => vk::PipelineStageFlags2::RAY_TRACING_SHADER_KHR,
        }
    }
}

/// One use of a resource by a pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Access {
    /// Rendered to as a color attachment.
    ColorAttachment(LoadOp),
    /// Written by resolving the multisampled color attachment declared
    /// just before it (its previous contents are discarded).
    ResolveTarget,
    /// Depth-tested and written.
    DepthAttachment(DepthLoad),
    /// Depth-tested, not written.
    DepthRead,
    /// Sampled (a texture).
    Sampled(ShaderUse),
    /// A storage image or buffer, read.
    StorageRead(ShaderUse),
    /// A storage image or buffer, written.
    StorageWrite(ShaderUse),
    /// A storage image or buffer, read and written.
    StorageReadWrite(ShaderUse),
    /// A uniform buffer.
    Uniform(ShaderUse),
    /// A vertex buffer.
    VertexBuffer,
    /// An index buffer.
    IndexBuffer,
    /// Indirect draw or dispatch commands (and counts), read by the device.
    IndirectRead,
    /// Source of a copy or blit.
    TransferSrc,
    /// Destination of a copy, blit or clear.
    TransferDst,
    /// An acceleration structure built or refitted (its storage buffer:
    /// a refit reads the old tree and writes the new).
    AccelerationBuild,
    /// What a build reads: instances or geometry, by device address.
    AccelerationBuildInput,
    /// An acceleration structure a build or copy reads: a bottom level a
    /// top-level build instances, a compaction's source.
    AccelerationBuildRead,
    /// A build's or refit's scratch memory, written and read by it alone
    /// (a transient: the graph aliases it like any other).
    AccelerationScratch,
    /// An acceleration structure traced by a shader's ray queries.
    AccelerationRead(ShaderUse),
}

impl std::hash::Hash for Access {
    /// Hashes the variant and its values (clear values by their bits), as a
    /// plan's shape needs them, without formatting.
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        std::mem::discriminant(self).hash(state);
        match *self {
            Access::ColorAttachment(load) => match load {
                LoadOp::Clear(c) => (0u8, c.map(f32::to_bits)).hash(state),
                LoadOp::Load => 1u8.hash(state),
                LoadOp::DontCare => 2u8.hash(state),
            },
            Access::DepthAttachment(load) => match load {
                DepthLoad::Clear(d) => (0u8, d.to_bits()).hash(state),
                DepthLoad::Load => 1u8.hash(state),
                DepthLoad::DontCare => 2u8.hash(state),
            },
            Access::Sampled(u)
            | Access::StorageRead(u)
            | Access::StorageWrite(u)
            | Access::StorageReadWrite(u)
            | Access::Uniform(u)
            | Access::AccelerationRead(u) => u.hash(state),
            Access::DepthRead
            | Access::ResolveTarget
            | Access::VertexBuffer
            | Access::IndexBuffer
            | Access::IndirectRead
            | Access::TransferSrc
            | Access::TransferDst
            | Access::AccelerationBuild
            | Access::AccelerationBuildInput
            | Access::AccelerationBuildRead
            | Access::AccelerationScratch => {}
        }
    }
}

const DEPTH_STAGES: vk::PipelineStageFlags2 = vk::PipelineStageFlags2::from_raw(
    vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
        | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
);

impl Access {
    /// Whether the use reads the previous contents.
    pub fn reads(self) -> bool {
        !matches!(
            self,
            Access::ColorAttachment(LoadOp::Clear(_) | LoadOp::DontCare)
                | Access::ResolveTarget
                | Access::DepthAttachment(DepthLoad::Clear(_) | DepthLoad::DontCare)
                | Access::StorageWrite(_)
                | Access::TransferDst
                | Access::AccelerationScratch
        )
    }

    /// Whether the use writes.
    pub fn writes(self) -> bool {
        matches!(
            self,
            Access::ColorAttachment(_)
                | Access::ResolveTarget
                | Access::DepthAttachment(_)
                | Access::StorageWrite(_)
                | Access::StorageReadWrite(_)
                | Access::TransferDst
                | Access::AccelerationBuild
                | Access::AccelerationScratch
        )
    }

    /// Whether the use replaces every texel of its range without reading
    /// (so earlier writes to it are dead).
    pub fn overwrites(self) -> bool {
        matches!(
            self,
            Access::ColorAttachment(LoadOp::Clear(_) | LoadOp::DontCare)
                | Access::ResolveTarget
                | Access::DepthAttachment(DepthLoad::Clear(_) | DepthLoad::DontCare)
                | Access::AccelerationScratch
        )
    }

    /// The pipeline stages of the use.
    pub fn stage(self) -> vk::PipelineStageFlags2 {
        use vk::PipelineStageFlags2 as S;
        match self {
            Access::ColorAttachment(_) | Access::ResolveTarget => S::COLOR_ATTACHMENT_OUTPUT,
            Access::DepthAttachment(_) | Access::DepthRead => DEPTH_STAGES,
            Access::Sampled(s)
            | Access::StorageRead(s)
            | Access::StorageWrite(s)
            | Access::StorageReadWrite(s)
            | Access::Uniform(s) => s.stage(),
            Access::VertexBuffer => S::VERTEX_ATTRIBUTE_INPUT,
            Access::IndexBuffer => S::INDEX_INPUT,
            Access::IndirectRead => S::DRAW_INDIRECT,
            Access::TransferSrc | Access::TransferDst => S::ALL_TRANSFER,
            Access::AccelerationBuild
            | Access::AccelerationBuildInput
            | Access::AccelerationBuildRead
            | Access::AccelerationScratch => S::ACCELERATION_STRUCTURE_BUILD_KHR,
            Access::AccelerationRead(s) => s.stage(),
        }
    }

    /// The access mask of the use.
    pub fn access(self) -> vk::AccessFlags2 {
        use vk::AccessFlags2 as A;
        match self {
            Access::ColorAttachment(LoadOp::Load) => {
                A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE
            }
            Access::ColorAttachment(_) | Access::ResolveTarget => A::COLOR_ATTACHMENT_WRITE,
            Access::DepthAttachment(_) => {
                A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE
            }
            Access::DepthRead => A::DEPTH_STENCIL_ATTACHMENT_READ,
            Access::Sampled(_) => A::SHADER_SAMPLED_READ,
            Access::StorageRead(_) => A::SHADER_STORAGE_READ,
            Access::StorageWrite(_) => A::SHADER_STORAGE_WRITE,
            Access::StorageReadWrite(_) => A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
            Access::Uniform(_) => A::UNIFORM_READ,
            Access::VertexBuffer => A::VERTEX_ATTRIBUTE_READ,
            Access::IndexBuffer => A::INDEX_READ,
            Access::IndirectRead => A::INDIRECT_COMMAND_READ,
            Access::TransferSrc => A::TRANSFER_READ,
            Access::TransferDst => A::TRANSFER_WRITE,
            Access::AccelerationBuild | Access::AccelerationScratch => {
                A::ACCELERATION_STRUCTURE_READ_KHR | A::ACCELERATION_STRUCTURE_WRITE_KHR
            }
            Access::AccelerationBuildInput => A::SHADER_READ,
            Access::AccelerationBuildRead | Access::AccelerationRead(_) => {
                A::ACCELERATION_STRUCTURE_READ_KHR
            }
        }
    }

    /// The image layout the use needs.
    pub fn layout(self) -> vk::ImageLayout {
        use vk::ImageLayout as L;
        match self {
            Access::ColorAttachment(_) | Access::ResolveTarget => L::COLOR_ATTACHMENT_OPTIMAL,
            Access::DepthAttachment(_) => L::DEPTH_ATTACHMENT_OPTIMAL,
            Access::DepthRead => L::DEPTH_READ_ONLY_OPTIMAL,
            Access::Sampled(_) => L::SHADER_READ_ONLY_OPTIMAL,
            Access::StorageRead(_) | Access::StorageWrite(_) | Access::StorageReadWrite(_) => {
                L::GENERAL
            }
            Access::TransferSrc => L::TRANSFER_SRC_OPTIMAL,
            Access::TransferDst => L::TRANSFER_DST_OPTIMAL,
            Access::Uniform(_)
            | Access::VertexBuffer
            | Access::IndexBuffer
            | Access::IndirectRead
            | Access::AccelerationBuild
            | Access::AccelerationBuildInput
            | Access::AccelerationBuildRead
            | Access::AccelerationScratch
            | Access::AccelerationRead(_) => L::UNDEFINED,
        }
    }

    /// The image usage flag the use needs.
    pub fn image_usage(self) -> vk::ImageUsageFlags {
        use vk::ImageUsageFlags as U;
        match self {
            Access::ColorAttachment(_) | Access::ResolveTarget => U::COLOR_ATTACHMENT,
            Access::DepthAttachment(_) | Access::DepthRead => U::DEPTH_STENCIL_ATTACHMENT,
            Access::Sampled(_) => U::SAMPLED,
            Access::StorageRead(_) | Access::StorageWrite(_) | Access::StorageReadWrite(_) => {
                U::STORAGE
            }
            Access::TransferSrc => U::TRANSFER_SRC,
            Access::TransferDst => U::TRANSFER_DST,
            _ => U::empty(),
        }
    }

    /// The buffer usage flag the use needs.
    pub fn buffer_usage(self) -> vk::BufferUsageFlags {
        use vk::BufferUsageFlags as U;
        match self {
            Access::StorageRead(_) | Access::StorageWrite(_) | Access::StorageReadWrite(_) => {
                U::STORAGE_BUFFER
            }
            Access::Uniform(_) => U::UNIFORM_BUFFER,
            Access::VertexBuffer => U::VERTEX_BUFFER,
            Access::IndexBuffer => U::INDEX_BUFFER,
            Access::IndirectRead => U::INDIRECT_BUFFER,
            Access::AccelerationBuild
            | Access::AccelerationBuildRead
            | Access::AccelerationRead(_) => {
                U::ACCELERATION_STRUCTURE_STORAGE_KHR | U::SHADER_DEVICE_ADDRESS
            }
            Access::AccelerationBuildInput => {
                U::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR | U::SHADER_DEVICE_ADDRESS
            }
            Access::AccelerationScratch => U::STORAGE_BUFFER | U::SHADER_DEVICE_ADDRESS,
            Access::TransferSrc => U::TRANSFER_SRC,
            Access::TransferDst => U::TRANSFER_DST,
            _ => U::empty(),
        }
    }

    /// Whether the use makes sense on an image.
    pub fn fits_image(self) -> bool {
        !matches!(
            self,
            Access::Uniform(_)
                | Access::VertexBuffer
                | Access::IndexBuffer
                | Access::IndirectRead
                | Access::AccelerationBuild
                | Access::AccelerationBuildInput
                | Access::AccelerationBuildRead
                | Access::AccelerationScratch
                | Access::AccelerationRead(_)
        )
    }

    /// Whether the use makes sense on a buffer.
    pub fn fits_buffer(self) -> bool {
        !matches!(
            self,
            Access::ColorAttachment(_)
                | Access::ResolveTarget
                | Access::DepthAttachment(_)
                | Access::DepthRead
                | Access::Sampled(_)
        )
    }
}

//! What an application uses first, in one `use lanterna::prelude::*;`.

pub use crate::context::{Context, ContextDesc, Validation};
pub use crate::error::{Error, Result};
pub use crate::graph::{
    BufferHandle, DepthLoad, Dispatch, Draw, FrameOutput, GraphRunner, ImageHandle, ImageInfo,
    LoadOp, Output, RenderGraph,
};
pub use crate::memory::{Buffer, Image, Sampler, SamplerDesc};
pub use crate::mesh::{Indices, Mesh, Topology};
pub use crate::pipeline::ComputePipeline;
pub use crate::pipeline::Specialization;
#[cfg(feature = "window")]
pub use crate::present::{Surface, Swapchain, SwapchainDesc};
pub use crate::shader::{ShaderModule, Stage};
pub use crate::vertex::Vertex;
pub use ash::vk;

//! The render graph: declare passes and resources, compile them to a plan
//! (order, culling, lifetimes, aliased memory, barriers — plain data), and
//! execute the plan.
//!
//! ```
//! use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
//! use lanterna::{vk, Context};
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let mut runner = GraphRunner::new(&ctx)?;
//! let mut graph = RenderGraph::new();
//! let color = graph.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 16, 16));
//! graph.add_pass("clear").write_color(color, LoadOp::Clear([0.0, 1.0, 0.0, 1.0]));
//! graph.output(color, Output::Readback);
//! let frame = runner.run(graph)?;
//! assert_eq!(frame.rgba8(color)?.get_pixel(3, 3).0, [0, 255, 0, 255]);
//! # Ok(())
//! # }
//! ```
//!
//! The compiler is a pipeline of small stages, each a function from one
//! plain value to the next: [`order`] (dependencies, topological order,
//! cycles), [`cull`], [`memory`] (lifetimes, placement), [`barriers`]; the
//! [`Plan`] is compared whole in tests without a device.

pub mod access;
pub mod barriers;
mod bind;
mod builder;
pub mod cull;
pub mod declare;
mod descriptor_cache;
mod dispatch;
mod dot;
mod draw;
mod draw_list;
mod execute;
pub mod memory;
pub mod order;
mod parallel;
mod pass_context;
pub mod plan;
mod profile;
mod record;
mod transients;

pub use access::{Access, DepthLoad, LoadOp, ShaderUse};
pub use barriers::Barrier;
pub use bind::Bound;
pub use builder::{Handle, PassBuilder, RenderGraph};
pub use declare::{
    BufferHandle, GraphDesc, ImageHandle, ImageInfo, ImageRange, Origin, Output, PassDesc, PassId,
    PassKind, ResourceDesc, ResourceId, ResourceKind, ResourceState, Use,
};
pub use descriptor_cache::{DescriptorStats, EVICT_AFTER};
pub use dispatch::{Dispatch, Groups};
pub use dot::to_dot;
pub use draw::Draw;
pub use draw_list::{MAX_DRAW_SETS, MAX_DRAW_VERTEX_BUFFERS};
pub use execute::{GraphRunner, DEFAULT_PLAN_LIMIT, MAX_RECORDING_THREADS, PARALLEL_DRAWS};
pub use memory::{Lifetime, MemoryNeed, MemoryReport, Placement};
pub use pass_context::{FrameOutput, PassContext};
pub use plan::{compile, compile_with, shape_hash, Plan};
pub use profile::{format_pass_times, PassTime};

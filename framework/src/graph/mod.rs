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
//! Declared draws ([`PassBuilder::draw`]) cost what hand-written Vulkan
//! costs. Before recording, a frame's draws are compiled into plain
//! bind-and-draw commands: one pipeline lookup a run of draws that share a
//! pipeline; the pass's shared bindings ([`PassBuilder::bind`]: the camera,
//! the lights) written into a set once; a draw's own sets found in a cache
//! that persists across frames (keyed by layout and the identities of the
//! resources bound, so a static scene allocates no set after its first
//! frames: [`GraphRunner::descriptor_stats`]); per-draw data as push
//! constants or, larger, in one uniform arena a frame slot bound with a
//! dynamic offset ([`Draw::uniform_data`]); opaque draws that write depth
//! ordered by pipeline, sets and mesh unless the pass keeps their order
//! ([`PassBuilder::draw_in_order`]; blended draws always keep it). The
//! recorder skips every bind that changes nothing
//! ([`GraphRunner::command_counts`]), and a frame of at least
//! [`PARALLEL_DRAWS`] draws is recorded on several threads into secondary
//! command buffers ([`GraphRunner::set_recording_threads`]).
//!
//! ```
//! use lanterna::graph::{DepthLoad, Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
//! use lanterna::{vk, Buffer, BufferDesc, Context, MemoryLocation, Mesh, ShaderModule, Topology, Vertex};
//!
//! #[derive(Clone, Copy, Vertex)]
//! #[repr(C)]
//! struct P {
//!     position: [f32; 3],
//!     normal: [f32; 3],
//! }
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let vs = ShaderModule::new(&ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
//! let fs = ShaderModule::new(&ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
//! let corner = |x, y| P { position: [x, y, 0.0], normal: [0.0, 0.0, 1.0] };
//! let triangle = [corner(0.0, 0.0), corner(0.1, 0.0), corner(0.0, 0.1)];
//! let mesh = Mesh::new(&ctx, "triangle", &triangle, None, Topology::TRIANGLE_LIST)?;
//! let mut camera = Buffer::new(&ctx, &BufferDesc {
//!     name: "camera", size: 64,
//!     usage: vk::BufferUsageFlags::UNIFORM_BUFFER, location: MemoryLocation::CpuToGpu,
//! })?;
//! camera.write(0, &[0u8; 64])?;
//! let mut runner = GraphRunner::new(&ctx)?;
//! let mut g = RenderGraph::new();
//! let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 32, 32));
//! let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, 32, 32));
//! let mut pass = g
//!     .add_pass("objects")
//!     .write_color(color, LoadOp::Clear([0.0; 4]))
//!     .depth(depth, DepthLoad::Clear(1.0))
//!     .bind("camera", &camera); // every draw's, written once
//! for i in 0..1000 {
//!     let object = [i as f32; 20]; // mat4 model; vec4 color
//!     let bytes: Vec<u8> = object.iter().flat_map(|f| f.to_le_bytes()).collect();
//!     pass = pass.draw(Draw::new(&vs, &fs, &mesh).push_constants(&bytes));
//! }
//! let _ = pass;
//! g.output(color, Output::Readback);
//! runner.run(g)?;
//! let counts = runner.command_counts();
//! assert_eq!((counts.draws, counts.pipeline_binds, counts.descriptor_set_binds), (1000, 1, 1));
//! # Ok(())
//! # }
//! ```
//!
//! The compiler is a pipeline of small stages, each a function from one
//! plain value to the next: [`order`] (dependencies, topological order,
//! cycles), [`cull`], [`memory`] (lifetimes, placement), [`barriers`]; the
//! [`Plan`] is compared whole in tests without a device.

mod compile;
pub mod declare;
mod run;

pub use compile::{barriers, cull, history, memory, order, overlap, plan, queues, verify};
pub use declare::access;

pub use compile::barriers::Barrier;
pub use compile::compiler::{compile, compile_with, CompileOptions};
pub use compile::dot::to_dot;
pub use compile::memory::{Lifetime, MemoryNeed, MemoryReport, Placement};
pub use compile::order::Order;
pub use compile::overlap::Overlap;
pub use compile::plan::{shape_hash, Plan};
pub use compile::queues::{Lane, Queues, Submission};
pub use declare::acceleration::GraphTriangles;
pub use declare::access::{Access, DepthLoad, LoadOp, ShaderUse};
pub use declare::bound::Bound;
pub use declare::builder::{History, RenderGraph};
pub use declare::desc::{
    BufferHandle, GraphDesc, Handle, HistoryDesc, HistoryInit, HistoryRole, ImageHandle, ImageInfo,
    ImageRange, Origin, Output, PassDesc, PassId, PassKind, ResourceDesc, ResourceId, ResourceKind,
    ResourceState, Use,
};
pub use declare::dispatch::{Dispatch, Groups};
pub use declare::draw::Draw;
pub use declare::pass_builder::PassBuilder;
pub use declare::pass_context::{FrameOutput, PassContext};
pub use run::descriptor_cache::{DescriptorStats, EVICT_AFTER};
pub use run::draw_inputs::{MAX_DRAW_SETS, MAX_DRAW_VERTEX_BUFFERS};
pub use run::execute::{GraphRunner, DEFAULT_PLAN_LIMIT, MAX_RECORDING_THREADS};
pub use run::parallel::PARALLEL_DRAWS;
#[cfg(feature = "testing")]
pub(crate) use run::plans::set_plan_observer;
pub use run::profile::{format_pass_times, PassTime};

//! Presenting to a window: a [`Surface`] on a window, a [`Swapchain`] of
//! images on it (recreated when the window changes size, or when the
//! driver says it is out of date), and the [`SwapchainFrame`] a
//! [`GraphRunner`](crate::graph::GraphRunner) acquires, renders through a
//! graph and presents.
//!
//! ```no_run
//! # use std::sync::Arc;
//! # fn run<W>(window: Arc<W>) -> lanterna::Result<()>
//! # where W: raw_window_handle::HasWindowHandle + raw_window_handle::HasDisplayHandle
//! #     + Send + Sync + 'static {
//! use lanterna::graph::{GraphRunner, LoadOp, RenderGraph};
//! use lanterna::present::{Surface, Swapchain, SwapchainDesc};
//! use lanterna::{Context, ContextDesc};
//!
//! let ctx = Context::with_desc(ContextDesc::default().presenting_to(&*window)?)?;
//! let surface = Surface::new(&ctx, window.clone())?;
//! let mut swapchain = Swapchain::new(&ctx, surface, SwapchainDesc::new(640, 480))?;
//! let mut runner = GraphRunner::new(&ctx)?;
//! // Each frame (after a resize event: swapchain.resize(w, h)):
//! if let Some(frame) = runner.acquire(&mut swapchain)? {
//!     let mut g = RenderGraph::new();
//!     let target = g.import_swapchain(&frame);
//!     g.add_pass("clear").write_color(target, LoadOp::Clear([0.1, 0.2, 0.3, 1.0]));
//!     runner.present(g, &frame, &mut swapchain)?;
//! }
//! # Ok(()) }
//! ```

mod surface;
mod swapchain;

pub use surface::{Surface, WindowSource};
pub use swapchain::{PresentMode, Swapchain, SwapchainDesc, SwapchainFrame};

//! Declare: what a frame is made of, as the application says it. The
//! graph being declared ([`RenderGraph`](builder::RenderGraph)), its passes, draws and
//! dispatches, what they bind, the context a pass records through, and the
//! plain description ([`GraphDesc`]) the compiler reads. Imports nothing of
//! compile/ or run/.

pub(crate) mod acceleration;
pub mod access;
pub(crate) mod bound;
pub(crate) mod builder;
pub(crate) mod desc;
pub(crate) mod dispatch;
pub(crate) mod draw;
pub(crate) mod draw_storage;
pub(crate) mod pass_builder;
pub(crate) mod pass_context;

pub use desc::*;

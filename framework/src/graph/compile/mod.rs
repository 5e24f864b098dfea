//! Compile: a graph's description to a [`Plan`](plan::Plan), plain data: dependencies and
//! order, culling, lifetimes and memory placement, barriers, queues and
//! submissions, history states, the overlap bound, and the verifier that
//! proves each plan. Imports declare/ only.

pub(crate) mod barrier;
pub mod barriers;
pub(crate) mod compiler;
pub mod cull;
pub(crate) mod dot;
pub mod history;
pub mod memory;
pub(crate) mod needs;
pub mod order;
pub mod overlap;
pub mod plan;
pub mod queues;
pub mod verify;

//! Run: executing plans on the device. The runner and its settings, the
//! plans it caches, the frame's steps (transients, history images,
//! readbacks, draw compilation, recording on threads, submission,
//! presenting) and the profiler. Imports compile/ and declare/.

pub(crate) mod batch;
pub(crate) mod bind;
pub(crate) mod descriptor_cache;
pub(crate) mod dispatch;
pub(crate) mod draw_inputs;
pub(crate) mod draw_list;
pub(crate) mod draw_record;
pub(crate) mod execute;
pub(crate) mod frame;
pub(crate) mod frame_slot;
pub(crate) mod history;
pub(crate) mod lifecycle;
pub(crate) mod parallel;
pub(crate) mod plans;
#[cfg(feature = "window")]
pub(crate) mod present;
pub(crate) mod profile;
pub(crate) mod readback;
pub(crate) mod record;
pub(crate) mod settings;
pub(crate) mod submissions;
pub(crate) mod transients;

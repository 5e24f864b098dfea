//! Lanterna's test harness: a validation-checked Vulkan context for every
//! test that touches the device, golden-image comparison with pictures of
//! the difference, and per-pixel checks against a CPU evaluation.
//!
//! ```
//! use lanterna_tests::{assert_pixels, with_context, Tolerance};
//!
//! let image = with_context(|ctx| {
//!     let mut target = lanterna::RenderTarget::new(ctx, 8, 8)?;
//!     target.render(ctx, [0.0, 1.0, 0.0, 1.0], |_| Ok(()))?;
//!     target.read_color(ctx)
//! });
//! // Every pixel is the clear color, exactly.
//! assert_pixels(&image, |_, _| Some([0, 255, 0, 255]), Tolerance::EXACT);
//! ```

#![warn(missing_docs)]

pub mod compare;
pub mod compute;
pub mod glslc;
pub mod golden;
pub mod harness;
pub mod mutation;
pub mod raster;
pub mod raycast;
pub mod report;
pub mod sphere;
pub mod textures;
pub mod window;

pub use compare::{Comparison, Tolerance};
pub use golden::{assert_golden, assert_pixels, save_for_inspection, GoldenFailure, Goldens};
pub use harness::{
    try_with_context, try_with_desc, with_context, with_context_sync, HarnessFailure,
};

//! Lanterna's passes, built on the safe API of the `lanterna` crate.
//!
//! For now this holds the debug triangle, the first thing every new device
//! and every new test harness draws; the lighting, IBL-filtering and post
//! passes join it as they are built.
//!
//! ```
//! use lanterna::{Context, RenderTarget};
//! use lanterna_passes::TrianglePass;
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let triangle = TrianglePass::new(&ctx)?;
//! let mut target = RenderTarget::new(&ctx, 64, 64)?;
//! target.render(&ctx, [0.0, 0.0, 0.0, 1.0], |r| triangle.draw(r))?;
//! let image = target.read_color(&ctx)?;
//! assert_eq!(image.get_pixel(0, 0).0, [0, 0, 0, 255]); // outside: clear color
//! assert_ne!(image.get_pixel(32, 40).0, [0, 0, 0, 255]); // inside: lit
//! # Ok(())
//! # }
//! ```

#![warn(missing_docs)]

pub mod deferred;
pub mod ibl;
pub mod lighting;
pub mod lit_spheres;
pub mod shapes;
pub mod triangle;

pub use deferred::Deferred;
pub use triangle::{ColorVertex, TrianglePass, TRIANGLE_VERTICES};

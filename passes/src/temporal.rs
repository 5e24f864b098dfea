//! Temporal accumulation: a history image that averages frames rendered
//! with a sub-pixel jitter (a Halton sequence), converging to an
//! anti-aliased image — TAA's accumulation without reprojection, for a
//! still camera.
//!
//! ```
//! use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
//! use lanterna::{vk, Context};
//! use lanterna_passes::temporal::Accumulation;
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let accumulation = Accumulation::new(&ctx)?;
//! let mut runner = GraphRunner::new(&ctx)?;
//! for frame in 0..4 {
//!     let mut g = RenderGraph::new();
//!     let lit = g.image("lit", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
//!     let v = frame as f32 / 3.0; // a different picture every frame
//!     g.add_pass("draw").write_color(lit, LoadOp::Clear([v, v, v, 1.0]));
//!     let average = accumulation.declare(&mut g, "taa", lit, frame);
//!     let shown = accumulation.resolve(&mut g, average, vk::Format::R8G8B8A8_UNORM);
//!     g.output(shown, Output::Readback);
//!     let pixel = runner.run(g)?.rgba8(shown)?.get_pixel(0, 0).0;
//!     // The mean of 0, 1/3, 2/3 … so far.
//!     let mean = (0..=frame).map(|k| k as f32 / 3.0).sum::<f32>() / (frame + 1) as f32;
//!     assert!((pixel[0] as f32 / 255.0 - mean).abs() < 2.0 / 255.0);
//! }
//! # Ok(())
//! # }
//! ```

use lanterna::glam::Mat4;
use lanterna::graph::{Dispatch, History, HistoryInit, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{vk, ComputePipeline, Context, Result, ShaderModule};

/// The accumulation pass: one compute dispatch a frame.
#[derive(Debug)]
pub struct Accumulation {
    pipeline: ComputePipeline,
}

/// The format of the running average (half floats: enough for 256 frames
/// of 8-bit input).
pub const HISTORY_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

impl Accumulation {
    /// The pipeline (shaders/glsl/accumulate.comp).
    pub fn new(ctx: &Context) -> Result<Self> {
        let module = ShaderModule::new(ctx, "accumulate.comp", lanterna_shaders::ACCUMULATE_COMP)?;
        Ok(Accumulation {
            pipeline: ComputePipeline::new(ctx, "temporal accumulation", &module)?,
        })
    }

    /// Declares the history `name` (the size of `frame_image`) and a
    /// compute pass that blends `frame_image` into it as the `frame`-th
    /// sample of a running mean: weight `1 / (frame + 1)`, so frame 0
    /// restarts it (and last frame's contents, undefined then, are not
    /// read). Returns the history; its `current` holds the mean.
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        name: &str,
        frame_image: ImageHandle,
        frame: u32,
    ) -> History {
        let (width, height) = g.image_extent(frame_image);
        let info = ImageInfo::new_2d(HISTORY_FORMAT, width, height);
        let history = g.history_image(name, info, HistoryInit::Invalid);
        let weight = 1.0 / (frame as f32 + 1.0);
        g.add_compute_pass(&format!("{name}: accumulate")).dispatch(
            Dispatch::new(&self.pipeline)
                .texture("frame_image", frame_image)
                .storage_image_read("previous", history.previous)
                .storage_image("current", history.current)
                .push_constants(&weight.to_le_bytes())
                .groups_for(width, height),
        );
        history
    }

    /// Copies the running mean into a new image of `format` (a transfer
    /// pass): something to show, read back or tone-map, since the history
    /// itself cannot be an output.
    pub fn resolve(
        &self,
        g: &mut RenderGraph<'_>,
        history: History,
        format: vk::Format,
    ) -> ImageHandle {
        let (width, height) = g.image_extent(history.current);
        let shown = g.image("accumulated", ImageInfo::new_2d(format, width, height));
        let current = history.current;
        g.add_transfer_pass("accumulated: resolve")
            .copy_src(current)
            .copy_dst(shown)
            .record(move |cx| {
                let (src, dst) = (cx.image(current)?, cx.image(shown)?);
                cx.commands()?.blit_image(src, dst)
            });
        shown
    }
}

/// Element `index` of the Halton sequence of `base`, in [0, 1).
pub fn halton(mut index: u32, base: u32) -> f32 {
    let mut f = 1.0f32;
    let mut r = 0.0f32;
    while index > 0 {
        f /= base as f32;
        r += f * (index % base) as f32;
        index /= base;
    }
    r
}

/// Frame `frame`'s sub-pixel offset in pixels, in [-0.5, 0.5)²: Halton
/// (2, 3) from its first element, so any 2^k·3^m frames cover the pixel
/// evenly.
pub fn jitter(frame: u32) -> (f32, f32) {
    (halton(frame + 1, 2) - 0.5, halton(frame + 1, 3) - 0.5)
}

/// `view_proj` moved by `offset` pixels on a `width`×`height` target: the
/// clip-space translation `2·offset / size`, applied after the projection.
pub fn jittered(view_proj: Mat4, offset: (f32, f32), (width, height): (u32, u32)) -> Mat4 {
    let shift = Mat4::from_translation(lanterna::glam::Vec3::new(
        2.0 * offset.0 / width as f32,
        2.0 * offset.1 / height as f32,
        0.0,
    ));
    shift * view_proj
}

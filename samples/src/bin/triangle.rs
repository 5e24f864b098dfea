//! Lesson 1: a colored triangle, rendered offscreen and saved as PNG.
//!
//! `cargo run -p lanterna-samples --bin triangle -- --out out/triangle.png`
//! (or `-- --window` to see it in a window)

use clap::Parser;
use lanterna::RenderTarget;
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::TrianglePass;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("triangle: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = SampleArgs::parse();
    // The context: instance, validation layer, device, queue, allocator.
    let ctx = start(&args)?;
    // The pass owns its pipeline and its vertex buffer (uploaded through a
    // staging buffer); the target owns a color and a depth image.
    let triangle = TrianglePass::new(&ctx)?;
    let mut target = RenderTarget::new(&ctx, args.width, args.height)?;
    // One frame: clear to dark grey, draw, submit and wait.
    target.render(&ctx, [0.05, 0.05, 0.05, 1.0], |r| triangle.draw(r))?;
    // Copy the color image back to the host.
    let image = target.read_color(&ctx)?;
    // Write the PNG; with --window, show the image in a window instead.
    finish_sample(&ctx, &image, None, &args, "triangle")
}

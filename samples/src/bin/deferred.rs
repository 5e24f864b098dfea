//! Lesson: a frame as a render graph. A G-buffer pass draws albedo, normals
//! and depth; a lighting pass shades them into an HDR target; a tonemap pass
//! maps that to 8 bits, which is read back. The graph orders the passes,
//! places every barrier, and lets transients whose lifetimes do not overlap
//! share memory.
//!
//! `cargo run -p lanterna-samples --bin deferred -- --out out/deferred.png`
//! also writes out/deferred.dot (and out/deferred.svg when Graphviz's `dot`
//! is installed).

use clap::Parser;
use lanterna::graph::{GraphRunner, ImageHandle, RenderGraph};
use lanterna::Context;
use lanterna_app::window::{blit_to_window, WindowScene};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::Deferred;

/// In a window, every frame is the same graph at the window's size, its
/// tonemapped result blitted onto the swapchain image.
struct InWindow<'s> {
    deferred: &'s Deferred,
    ctx: &'s Context,
}

impl WindowScene for InWindow<'_> {
    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, _slot: usize, target: ImageHandle) {
        let (w, h) = g.image_extent(target);
        let ldr = self.deferred.declare(self.ctx, g, w, h);
        blit_to_window(g, ldr, target);
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("deferred: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = SampleArgs::parse();
    let ctx = start(&args)?;
    // Pipelines and the mesh are made once; each frame is a fresh graph.
    let deferred = Deferred::new(&ctx)?;
    let mut runner = GraphRunner::new(&ctx)?;
    let (mut graph, ldr) = deferred.frame(&ctx, args.width, args.height);

    // Compiling is plain data: look at the plan before running it.
    let plan = runner.plan(&mut graph)?;
    let m = &plan.memory;
    println!(
        "transient memory: {} KiB aliased, {} KiB without aliasing ({:.0} % saved)",
        m.aliased_bytes / 1024,
        m.unaliased_bytes / 1024,
        100.0 * (1.0 - m.aliased_bytes as f64 / m.unaliased_bytes.max(1) as f64)
    );
    let dot_path = args.out_or("deferred.png").with_extension("dot");
    lanterna_app::write_dot(&graph.to_dot(&plan), &dot_path)?;

    let frame = runner.run(graph)?;
    let image = frame.rgba8(ldr)?;
    drop(runner);
    let window = InWindow {
        deferred: &deferred,
        ctx: &ctx,
    };
    finish_sample(&ctx, &image, Some(&window), &args, "deferred")
}

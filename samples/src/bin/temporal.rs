//! Lesson: history images. Each frame renders the lit-spheres grid with
//! the camera moved by a sub-pixel jitter (a Halton sequence), and a
//! compute pass blends it into a history image — last frame's average is
//! read, this frame's written, and the runner keeps and swaps the two —
//! so the average converges to an anti-aliased picture: temporal
//! accumulation, TAA's core for a still camera.
//!
//! The sample measures it: against the same scene rendered at 4×4 the
//! size and box-filtered, the error on edge pixels of frame 1 (aliased)
//! and of the last frame.
//!
//! `cargo run -p lanterna-samples --bin temporal -- --out out/temporal.png`
//! (also writes out/temporal-frame1.png).

use clap::Parser;
use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{vk, Context, Mesh};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};
use lanterna_passes::lighting::{ForwardInputs, ForwardLighting, ForwardObject, SceneUniform};
use lanterna_passes::lit_spheres::{ambient, grid_mesh, light, material, view_proj, EYE};
use lanterna_passes::temporal::{jitter, jittered, Accumulation};

/// The sample's options.
#[derive(Parser)]
#[command(
    about = "History images: jittered frames averaged into a history image (temporal accumulation)"
)]
struct Args {
    #[command(flatten)]
    sample: SampleArgs,
    /// Frames to accumulate.
    #[arg(long, default_value_t = 16)]
    frames: u32,
}

/// The grid, lit, made once.
struct Grid {
    forward: ForwardLighting,
    mesh: Mesh,
    material: lanterna::Buffer,
}

impl Grid {
    fn new(ctx: &Context) -> Result<Self, AppError> {
        let forward = ForwardLighting::new(ctx)?;
        let mesh = grid_mesh(ctx, 32)?;
        let material = forward.material_buffer(ctx, &material())?;
        Ok(Grid {
            forward,
            mesh,
            material,
        })
    }

    /// The forward pass at `size` with `scene` (its camera), declared
    /// into `g`; returns the colour image.
    fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        scene: &'a lanterna::Buffer,
        size: (u32, u32),
    ) -> Result<lanterna::graph::ImageHandle, AppError> {
        let color = g.image(
            "color",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, size.0, size.1),
        );
        self.forward.declare(
            g,
            ForwardInputs {
                color,
                clear: [0.0, 0.0, 0.0, 1.0],
                scene,
                irradiance: None,
                objects: vec![ForwardObject::new(&self.mesh, &self.material)],
            },
        );
        Ok(color)
    }

    /// The scene uniform of a frame at `size`, the camera moved by
    /// `offset` pixels.
    fn scene(
        &self,
        ctx: &Context,
        size: (u32, u32),
        offset: (f32, f32),
    ) -> Result<lanterna::Buffer, AppError> {
        let vp = jittered(view_proj(size.0, size.1), offset, size);
        let uniform = SceneUniform::new(vp, EYE, &[light()], &ambient())?;
        Ok(self.forward.scene_buffer(ctx, &uniform)?)
    }
}

/// Mean absolute difference (0..1) over the pixels where the reference's
/// 4×4 block is not uniform (silhouettes and sharp shading).
fn edge_error(image: &image::RgbaImage, big: &image::RgbaImage) -> (f64, usize) {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for y in 0..image.height() {
        for x in 0..image.width() {
            let mut mean = [0.0f64; 3];
            let (mut lo, mut hi) = ([255u8; 3], [0u8; 3]);
            for dy in 0..4 {
                for dx in 0..4 {
                    let p = big.get_pixel(4 * x + dx, 4 * y + dy).0;
                    for c in 0..3 {
                        mean[c] += p[c] as f64 / 16.0;
                        lo[c] = lo[c].min(p[c]);
                        hi[c] = hi[c].max(p[c]);
                    }
                }
            }
            if (0..3).all(|c| hi[c] - lo[c] < 24) {
                continue;
            }
            let p = image.get_pixel(x, y).0;
            sum += (0..3)
                .map(|c| (p[c] as f64 - mean[c]).abs() / 255.0)
                .sum::<f64>()
                / 3.0;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("temporal: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = Args::parse();
    let size = (args.sample.width, args.sample.height);
    let ctx = start(&args.sample)?;
    let grid = Grid::new(&ctx)?;
    let accumulation = Accumulation::new(&ctx)?;
    let frames = args.frames.max(1);
    // A scene uniform a frame (the runner's graphs borrow them), and the
    // reference's: the same scene at 4×4 the size, not jittered.
    let scenes = (0..frames)
        .map(|frame| grid.scene(&ctx, size, jitter(frame)))
        .collect::<Result<Vec<_>, _>>()?;
    let big_size = (4 * size.0, 4 * size.1);
    let big_scene = grid.scene(&ctx, big_size, (0.0, 0.0))?;
    let mut runner = GraphRunner::new(&ctx)?;
    let (mut first, mut last) = (None, None);
    for (frame, scene) in (0..frames).zip(&scenes) {
        let mut g = RenderGraph::new();
        let color = grid.declare(&mut g, scene, size)?;
        let average = accumulation.declare(&mut g, "taa", color, frame);
        let shown = accumulation.resolve(&mut g, average, vk::Format::R8G8B8A8_UNORM);
        g.output(shown, Output::Readback);
        let image = runner.run(g)?.rgba8(shown)?;
        if frame == 0 {
            first = Some(image.clone());
        }
        last = Some(image);
    }
    let mut g = RenderGraph::new();
    let big = grid.declare(&mut g, &big_scene, big_size)?;
    g.output(big, Output::Readback);
    let reference = runner.run(g)?.rgba8(big)?;
    drop(runner);
    let (first, last) = (first.expect("one frame"), last.expect("one frame"));
    let (e1, edges) = edge_error(&first, &reference);
    let (en, _) = edge_error(&last, &reference);
    println!(
        "edge error against a 4×4-supersampled reference on {edges} edge pixels: frame 1 {e1:.4}, frame {frames} {en:.4} ({:.0} % of frame 1's)",
        100.0 * en / e1.max(1e-12)
    );
    let out = args.sample.out_or("temporal.png");
    if !args.sample.window.window {
        let stem = out
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("temporal");
        lanterna_app::save_png(&first, &out.with_file_name(format!("{stem}-frame1.png")))?;
    }
    finish_sample(&ctx, &last, None, &args.sample, "temporal")
}

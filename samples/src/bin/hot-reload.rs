//! Lesson: shaders reloaded while the program runs. The fragment shader is
//! a file, `samples/shaders/hot-reload.frag` (with `rings.glsl` included),
//! compiled when the program starts by a `lanterna::reload::WatchedShader`.
//! With `--window --watch`, every frame first asks it whether the file (or
//! its include) changed; a good save is drawn at the next frame, a broken
//! one is printed once (file:line:column) while the last good shader keeps
//! drawing.
//!
//! `cargo run -p lanterna-samples --bin hot-reload -- --window --watch`
//! (headless: `-- --out out/hot-reload.png`; `--shader FILE` for another
//! fragment shader with the same `Params` block).

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use lanterna::graph::{Draw, GraphRunner, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::reload::{Reload, WatchedShader};
use lanterna::{vk, Context, Mesh, ShaderModule, Topology};
use lanterna_app::window::{self, WindowScene};
use lanterna_app::{finish, start, AppError, SampleArgs};

#[derive(Parser)]
#[command(about = "A shader that reloads while the program runs: edit it and watch")]
struct Args {
    #[command(flatten)]
    sample: SampleArgs,
    /// The fragment shader.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/hot-reload.frag"))]
    shader: PathBuf,
    /// With --window: reload the shader when it or an include changes.
    #[arg(long, requires = "window")]
    watch: bool,
}

/// The fullscreen draw of the watched shader.
struct Rings {
    vertex: ShaderModule,
    fragment: WatchedShader,
    mesh: Mesh,
    started: Instant,
    watch: bool,
}

impl Rings {
    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, target: ImageHandle, seconds: f32) {
        let (w, h) = g.image_extent(target);
        let params: Vec<u8> = [seconds, 0.0, w as f32, h as f32]
            .iter()
            .flat_map(|v| v.to_ne_bytes())
            .collect();
        g.add_pass("rings")
            .write_color(target, LoadOp::DontCare)
            .draw(
                Draw::new(&self.vertex, self.fragment.module(), &self.mesh)
                    .uniform_data("params", &params),
            );
    }
}

impl WindowScene for Rings {
    fn poll(&mut self, ctx: &Context) -> lanterna::Result<()> {
        if self.watch {
            match self.fragment.poll(ctx) {
                Reload::Unchanged => {}
                Reload::Reloaded => eprintln!(
                    "hot-reload: reloaded (generation {})",
                    self.fragment.generation()
                ),
                Reload::Failed(e) => eprintln!("hot-reload: {e} (the last good shader stays)"),
            }
        }
        Ok(())
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, _slot: usize, target: ImageHandle) {
        let t = self.started.elapsed().as_secs_f32();
        Rings::declare(self, g, target, t);
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One line; 2 for a shader file that is missing, not a regular
            // file, too large or does not compile.
            eprintln!("hot-reload: {e}");
            std::process::ExitCode::from(e.exit_code())
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = Args::parse();
    let ctx = start(&args.sample)?;
    let mut rings = Rings {
        vertex: ShaderModule::new(&ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?,
        fragment: WatchedShader::new(&ctx, &args.shader, &Default::default())?,
        mesh: Mesh::procedural(3, Topology::TRIANGLE_LIST),
        started: Instant::now(),
        watch: args.watch,
    };
    if args.sample.window.window {
        let event_loop = lanterna_app::take_event_loop()?;
        let options =
            args.sample
                .window
                .options("hot-reload", args.sample.width, args.sample.height);
        if args.watch {
            let files: Vec<String> = rings
                .fragment
                .files()
                .map(|f| f.display().to_string())
                .collect();
            eprintln!("hot-reload: watching {}", files.join(", "));
        }
        let report = window::run(&ctx, event_loop, &mut rings, &options)?;
        println!("{}", report.summary());
        return Ok(());
    }
    // Headless: one frame at t = 0.
    let mut runner = GraphRunner::new(&ctx)?;
    let mut g = RenderGraph::new();
    let (w, h) = (args.sample.width, args.sample.height);
    let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
    rings.declare(&mut g, color, 0.0);
    g.output(color, Output::Readback);
    let image = runner.run(g)?.rgba8(color)?;
    drop(runner);
    finish(&ctx, &image, &args.sample.out_or("hot-reload.png"))
}

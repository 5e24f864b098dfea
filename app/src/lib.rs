//! `lanterna-app`: what a program around Lanterna needs besides rendering —
//! the window loop (a winit window, its swapchain, an orbit camera), the
//! command-line options the programs share (`--window`, `--out`,
//! `--no-pipeline-cache`, ...), logging set-up, and the end of a headless run
//! (saving the PNG and checking the validation log).
//!
//! ```no_run
//! use lanterna_app::{SampleArgs, finish_sample};
//! use lanterna_app::clap::Parser; // the argument parser, re-exported
//!
//! let args = SampleArgs::parse();
//! // With --window, a context that can present to the display.
//! let ctx = lanterna_app::start(&args).unwrap();
//! // ... render into `image` ...
//! # let image = lanterna::image::RgbaImage::new(1, 1);
//! // Writes the PNG, or shows the image in a window; checks validation.
//! finish_sample(&ctx, &image, None, &args, "my-sample").unwrap();
//! ```

#![warn(missing_docs)]

/// clap, whose `Parser` the programs' argument types derive: re-exported so
/// that a program needs no clap dependency of its own to parse them.
pub use clap;

mod error;
mod model_limits;
mod output;
pub mod reference;
mod setup;
pub mod window;

pub use error::AppError;
pub use model_limits::ModelLimitArgs;
pub use output::{check_output_path, finish, save_png, write_dot};
pub use setup::{init_logging, program_context_desc, quiet_library_backtraces, CacheArgs};

use std::path::{Path, PathBuf};

use lanterna::Context;

/// Options every sample takes.
#[derive(Debug, Clone, clap::Parser)]
// Each sample is its own program: this doc is no about text of theirs.
#[command(about = None, long_about = None)]
pub struct SampleArgs {
    /// Where to write the rendered image (PNG); required without --window.
    #[arg(long, short = 'o', required_unless_present = "window")]
    pub out: Option<PathBuf>,
    /// Width of the image, in pixels.
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    /// Height of the image, in pixels.
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// The window options (--window and what goes with it).
    #[command(flatten)]
    pub window: window::WindowArgs,
    /// The pipeline cache.
    #[command(flatten)]
    pub cache: CacheArgs,
}

impl SampleArgs {
    /// Where files that go with the image are written: next to `--out`, or
    /// under `out/` in a window run.
    pub fn out_or(&self, default: &str) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| Path::new("out").join(default))
    }
}

thread_local! {
    /// The event loop of a `--window` run, made by [`start`] (before the
    /// context, which must know the display) and run by [`finish_sample`].
    static EVENT_LOOP: std::cell::RefCell<Option<winit::event_loop::EventLoop<()>>> =
        const { std::cell::RefCell::new(None) };
}

/// Starts logging (`RUST_LOG`, warnings by default) and creates the context
/// from the environment (validation on in debug builds); with `--window`,
/// one that can present to the display.
pub fn start(args: &SampleArgs) -> Result<Context, AppError> {
    quiet_library_backtraces();
    args.cache.apply();
    init_logging();
    let ctx = if args.window.window {
        let event_loop = window::event_loop()?;
        let ctx = window::context(&event_loop)?;
        EVENT_LOOP.with(|e| *e.borrow_mut() = Some(event_loop));
        ctx
    } else {
        Context::with_desc(program_context_desc())?
    };
    log::info!("rendering on {}", ctx.device_info().name);
    Ok(ctx)
}

/// Options of the scene samples: the output, and an optional size that
/// overrides the scene file's.
#[derive(Debug, Clone, clap::Parser)]
// Each sample is its own program: this doc is no about text of theirs.
#[command(about = None, long_about = None)]
pub struct SceneSampleArgs {
    /// Where to write the rendered image (PNG); required without --window.
    #[arg(long, short = 'o', required_unless_present = "window")]
    pub out: Option<PathBuf>,
    /// Width, instead of the scene's.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: Option<u32>,
    /// Height, instead of the scene's.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: Option<u32>,
    /// With --window: load the scene file again whenever it (or a file
    /// beside it) changes; edit it and watch.
    #[arg(long, requires = "window")]
    pub watch: bool,
    /// The window options.
    #[command(flatten)]
    pub window: window::WindowArgs,
    /// The pipeline cache.
    #[command(flatten)]
    pub cache: CacheArgs,
}

/// The whole of a scene sample: load `scene`, render it headless with
/// validation, write the PNG. Exit status 1 with a message on failure.
pub fn run_scene_sample(scene: &str) -> std::process::ExitCode {
    use clap::Parser;
    quiet_library_backtraces();
    let args = SceneSampleArgs::parse();
    args.cache.apply();
    init_logging();
    let run = || -> Result<(), String> {
        if let Some(out) = &args.out {
            check_output_path(out).map_err(|e| e.to_string())?;
        }
        let path = Path::new(scene);
        let s =
            lanterna_scene::load_sized(path, args.width, args.height).map_err(|e| e.to_string())?;
        for w in s.warnings() {
            eprintln!("{w}");
        }
        if args.window.window {
            // The same scene in a window, orbited with the mouse.
            let title = path.file_stem().unwrap_or_default().to_string_lossy();
            let options = args.window.options(&title, s.size.0, s.size.1);
            if args.watch {
                window::show_scene_watched(path, (args.width, args.height), &s, &options)
                    .map_err(|e| e.to_string())?;
            } else {
                window::show_scene(&s, &options).map_err(|e| e.to_string())?;
            }
            return Ok(());
        }
        let ctx = Context::with_desc(program_context_desc()).map_err(|e| e.to_string())?;
        let image = lanterna_scene::render(&ctx, &s).map_err(|e| e.to_string())?;
        finish(&ctx, &image, &args.out.clone().unwrap_or_default()).map_err(|e| e.to_string())
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The event loop [`start`] opened for a `--window` run, for a sample that
/// runs its own window loop ([`window::run`]) instead of
/// [`finish_sample`].
pub fn take_event_loop() -> Result<winit::event_loop::EventLoop<()>, AppError> {
    EVENT_LOOP
        .with(|e| e.borrow_mut().take())
        .ok_or_else(|| AppError::Window {
            reason: "start() did not open the display (run with --window)".to_string(),
        })
}

/// The end of a sample: with `--window`, shows `scene` in a window until it
/// is closed; otherwise writes `image` (the headless render) to `--out`.
/// Either way, fails if the validation layer reported anything.
pub fn finish_sample(
    ctx: &Context,
    image: &image::RgbaImage,
    scene: Option<&mut dyn window::WindowScene>,
    args: &SampleArgs,
    title: &str,
) -> Result<(), AppError> {
    if !args.window.window {
        return finish(ctx, image, &args.out_or(&format!("{title}.png")));
    }
    let event_loop = take_event_loop()?;
    let options = args.window.options(title, args.width, args.height);
    let report = match scene {
        Some(scene) => window::run(ctx, event_loop, scene, &options)?,
        None => window::run(
            ctx,
            event_loop,
            &mut window::ShowImage::new(ctx, image)?,
            &options,
        )?,
    };
    println!("{}", report.summary());
    Ok(())
}

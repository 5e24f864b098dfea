//! What the samples share: command-line options, logging, and the end of a
//! headless run (saving the PNG and checking the validation log).
//!
//! ```no_run
//! use lanterna_samples::{SampleArgs, finish_sample};
//! use clap::Parser;
//!
//! let args = SampleArgs::parse();
//! // With --window, a context that can present to the display.
//! let ctx = lanterna_samples::start(&args).unwrap();
//! // ... render into `image` ...
//! # let image = image::RgbaImage::new(1, 1);
//! // Writes the PNG, or shows the image in a window; checks validation.
//! finish_sample(&ctx, &image, None, &args, "my-sample").unwrap();
//! ```

#![warn(missing_docs)]

pub mod bench_graph;
pub mod bench_lit;
pub mod gltf_model;
pub mod reflect_cmd;
pub mod scene;
pub mod window;

use std::path::{Path, PathBuf};

use lanterna::{Context, ValidationFailure};

/// Options every sample takes.
#[derive(Debug, Clone, clap::Parser)]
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
    /// The window options (`--window` and what goes with it).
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

/// Why a sample failed.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    /// Lanterna refused or failed.
    #[error(transparent)]
    Lanterna(#[from] lanterna::Error),
    /// The validation layer complained: a sample must run clean.
    #[error(transparent)]
    Validation(#[from] ValidationFailure),
    /// A file could not be written.
    #[error("could not write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The window could not be opened or run.
    #[error("window: {reason}")]
    Window {
        /// What failed, and what to do.
        reason: String,
    },
    /// The image could not be written.
    #[error("could not write {path}: {source}")]
    Save {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: image::ImageError,
    },
}

static NO_PIPELINE_CACHE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `--no-pipeline-cache`: the programs keep their pipeline cache in
/// [`lanterna::context::default_pipeline_cache_dir`] unless given this.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct CacheArgs {
    /// Do not read or write the pipeline cache file (under
    /// $XDG_CACHE_HOME/lanterna or ~/.cache/lanterna).
    #[arg(long, global = true)]
    pub no_pipeline_cache: bool,
}

impl CacheArgs {
    /// Makes [`program_context_desc`] follow these options.
    pub fn apply(self) {
        NO_PIPELINE_CACHE.store(self.no_pipeline_cache, std::sync::atomic::Ordering::Relaxed);
    }
}

/// How the programs create their context: from the environment, with the
/// pipeline cache in its file unless `--no-pipeline-cache` was given.
pub fn program_context_desc() -> lanterna::ContextDesc {
    let off = NO_PIPELINE_CACHE.load(std::sync::atomic::Ordering::Relaxed);
    lanterna::ContextDesc::default().pipeline_cache_dir(if off {
        None
    } else {
        lanterna::context::default_pipeline_cache_dir()
    })
}

/// Keeps library errors from capturing backtraces unless asked for with
/// `RUST_LIB_BACKTRACE`: spirq (reflection) builds an `anyhow` error for
/// every string it reads, even when the read succeeds, and with
/// `RUST_BACKTRACE=1` each one captures a backtrace — about 20 M
/// instructions a shader module. Panics still print backtraces as
/// `RUST_BACKTRACE` says. Call first thing in `main`, before any thread
/// starts (the programs here do).
pub fn quiet_library_backtraces() {
    if std::env::var_os("RUST_LIB_BACKTRACE").is_none() {
        std::env::set_var("RUST_LIB_BACKTRACE", "0");
    }
}

/// Starts logging (`RUST_LOG`, warnings by default) and creates the context
/// from the environment (validation on in debug builds); with `--window`,
/// one that can present to the display.
pub fn start(args: &SampleArgs) -> Result<Context, SampleError> {
    quiet_library_backtraces();
    args.cache.apply();
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .try_init();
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
pub struct SceneSampleArgs {
    /// Where to write the rendered image (PNG); required without --window.
    #[arg(long, short = 'o', required_unless_present = "window")]
    pub out: Option<PathBuf>,
    /// Width, instead of the scene's.
    #[arg(long)]
    pub width: Option<u32>,
    /// Height, instead of the scene's.
    #[arg(long)]
    pub height: Option<u32>,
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
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .try_init();
    let run = || -> Result<(), String> {
        let path = Path::new(scene);
        let s = scene::load_sized(path, args.width, args.height).map_err(|e| e.to_string())?;
        if args.window.window {
            // The same scene in a window, orbited with the mouse.
            let title = path.file_stem().unwrap_or_default().to_string_lossy();
            let options = args.window.options(&title, s.size.0, s.size.1);
            window::show_scene(&s, &options).map_err(|e| e.to_string())?;
            return Ok(());
        }
        let ctx = Context::with_desc(program_context_desc()).map_err(|e| e.to_string())?;
        let image = scene::render(&ctx, &s).map_err(|e| e.to_string())?;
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

/// The end of a sample: with `--window`, shows `scene` in a window until it
/// is closed; otherwise writes `image` (the headless render) to `--out`.
/// Either way, fails if the validation layer reported anything.
pub fn finish_sample(
    ctx: &Context,
    image: &image::RgbaImage,
    scene: Option<&dyn window::WindowScene>,
    args: &SampleArgs,
    title: &str,
) -> Result<(), SampleError> {
    if !args.window.window {
        return finish(ctx, image, &args.out_or(&format!("{title}.png")));
    }
    let event_loop =
        EVENT_LOOP
            .with(|e| e.borrow_mut().take())
            .ok_or_else(|| SampleError::Window {
                reason: "start() did not open the display".to_string(),
            })?;
    let options = args.window.options(title, args.width, args.height);
    let report = match scene {
        Some(scene) => window::run(ctx, event_loop, scene, &options)?,
        None => window::run(
            ctx,
            event_loop,
            &window::ShowImage::new(ctx, image)?,
            &options,
        )?,
    };
    println!("{}", report.summary());
    Ok(())
}

/// Writes a graph's dot source to `path`, and an SVG beside it when
/// Graphviz's `dot` is installed.
pub fn write_dot(dot: &str, path: &Path) -> Result<(), SampleError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| SampleError::Io {
            path: dir.to_path_buf(),
            source: e,
        })?;
    }
    std::fs::write(path, dot).map_err(|e| SampleError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    println!("wrote {}", path.display());
    let svg = path.with_extension("svg");
    match std::process::Command::new("dot")
        .arg("-Tsvg")
        .arg(path)
        .arg("-o")
        .arg(&svg)
        .status()
    {
        Ok(s) if s.success() => println!("wrote {}", svg.display()),
        Ok(s) => log::warn!("dot failed ({s}); {} not written", svg.display()),
        Err(_) => log::info!("Graphviz's dot is not installed; no SVG"),
    }
    Ok(())
}

/// Saves `image` to `out` (creating its folder) and fails if the validation
/// layer reported anything.
pub fn finish(ctx: &Context, image: &image::RgbaImage, out: &Path) -> Result<(), SampleError> {
    save_png(image, out)?;
    ctx.validation_log().check_clean()?;
    println!("wrote {}", out.display());
    Ok(())
}

/// Saves `image` as a PNG at `out`, creating its folder.
pub fn save_png(image: &image::RgbaImage, out: &Path) -> Result<(), SampleError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| SampleError::Save {
            path: out.to_path_buf(),
            source: image::ImageError::IoError(e),
        })?;
    }
    image.save(out).map_err(|source| SampleError::Save {
        path: out.to_path_buf(),
        source,
    })
}

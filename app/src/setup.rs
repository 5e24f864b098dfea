//! Setting a program up: logging, library backtraces, and how its context
//! is made (the pipeline cache and `--no-pipeline-cache`).

static NO_PIPELINE_CACHE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `--no-pipeline-cache`: the programs keep their pipeline cache in
/// [`lanterna::context::default_pipeline_cache_dir`] unless given this.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
// Flattened into every program: its doc is not the program's about text.
#[command(about = None, long_about = None)]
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

/// Starts logging to stderr: `RUST_LOG` if set, warnings otherwise. Safe to
/// call more than once.
pub fn init_logging() {
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .try_init();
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

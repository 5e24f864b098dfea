//! What the samples share: command-line options, logging, and the end of a
//! headless run (saving the PNG and checking the validation log).
//!
//! ```no_run
//! use lanterna_samples::{SampleArgs, finish};
//! use clap::Parser;
//!
//! let args = SampleArgs::parse();
//! let ctx = lanterna_samples::start(&args).unwrap();
//! // ... render into `image` ...
//! # let image = image::RgbaImage::new(1, 1);
//! finish(&ctx, &image, &args.out).unwrap();
//! ```

#![warn(missing_docs)]

pub mod bench_graph;
pub mod bench_lit;
pub mod reflect_cmd;

use std::path::{Path, PathBuf};

use lanterna::{Context, ValidationFailure};

/// Options every sample takes.
#[derive(Debug, Clone, clap::Parser)]
pub struct SampleArgs {
    /// Where to write the rendered image (PNG).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Width of the image, in pixels.
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    /// Height of the image, in pixels.
    #[arg(long, default_value_t = 512)]
    pub height: u32,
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

/// Starts logging (`RUST_LOG`, warnings by default) and creates the context
/// from the environment (validation on in debug builds).
pub fn start(_args: &SampleArgs) -> Result<Context, SampleError> {
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .try_init();
    let ctx = Context::new()?;
    log::info!("rendering on {}", ctx.device_info().name);
    Ok(ctx)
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
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| SampleError::Save {
            path: out.to_path_buf(),
            source: image::ImageError::IoError(e),
        })?;
    }
    image.save(out).map_err(|source| SampleError::Save {
        path: out.to_path_buf(),
        source,
    })?;
    ctx.validation_log().check_clean()?;
    println!("wrote {}", out.display());
    Ok(())
}

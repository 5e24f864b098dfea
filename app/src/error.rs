//! Why a program around Lanterna failed.

use std::path::PathBuf;

use lanterna::ValidationFailure;

/// Why a program (a sample, the lanterna command) failed.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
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
    /// An output path whose extension names no format this program writes.
    #[error("cannot write {path}: {reason}")]
    OutputFormat {
        /// The path given.
        path: PathBuf,
        /// Which formats are written.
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

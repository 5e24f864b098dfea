//! The one error of glTF loading: the file, what is wrong, and the required
//! extension that refused it, if that is why.

use std::path::{Path, PathBuf};

/// A glTF file that cannot be used.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", self.describe())]
pub struct GltfError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong.
    pub message: String,
    /// The required extension that refused the file, if that is why.
    pub extension: Option<String>,
}

impl GltfError {
    /// An error about `file`.
    pub fn new(file: &Path, message: String) -> Self {
        GltfError {
            file: file.to_path_buf(),
            message,
            extension: None,
        }
    }

    /// The file requires `extension`, which is not supported; `message`
    /// starts with the extension's name.
    pub fn extension(file: &Path, extension: &str, message: String) -> Self {
        GltfError {
            file: file.to_path_buf(),
            message,
            extension: Some(extension.to_string()),
        }
    }

    fn describe(&self) -> String {
        match &self.extension {
            Some(_) => format!("{} ({})", self.message, self.file.display()),
            None => format!("{}: {}", self.file.display(), self.message),
        }
    }
}

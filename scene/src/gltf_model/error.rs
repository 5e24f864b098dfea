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
            message: super::names::shorten_runs(&message),
            extension: None,
        }
    }

    /// The file requires `extension`, which is not supported; `message`
    /// starts with the extension's name.
    pub fn extension(file: &Path, extension: &str, message: String) -> Self {
        GltfError {
            file: file.to_path_buf(),
            message: super::names::shorten_runs(&message),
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

/// A glTF error where a program works in [`lanterna::Result`]: an
/// [`Error::InvalidInput`](lanterna::Error::InvalidInput) naming the file
/// (and the extension that refused it), its message unchanged, so that `?`
/// works in a function that also builds pipelines and runs graphs.
impl From<GltfError> for lanterna::Error {
    fn from(e: GltfError) -> Self {
        lanterna::Error::InvalidInput {
            what: match &e.extension {
                Some(x) => format!("glTF file {} (extension {x})", e.file.display()),
                None => format!("glTF file {}", e.file.display()),
            },
            why: e.message,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gltf_error_converts_into_lanterna_error_keeping_the_file_and_message() {
        fn load() -> lanterna::Result<()> {
            Err(GltfError::new(
                Path::new("models/box.gltf"),
                "meshes[0]: no primitives".into(),
            ))?
        }
        let e = load().unwrap_err().to_string();
        assert!(
            e.contains("models/box.gltf") && e.contains("meshes[0]: no primitives"),
            "{e}"
        );
    }
}

//! Why a program around Lanterna failed.

use std::path::PathBuf;

use lanterna::ValidationFailure;

/// Why a program (a sample, the lanterna command) failed: every error of
/// the crates below converts into it with `?`. [`AppError::exit_code`] is
/// 2 for bad input (a glTF, a scene file, a file Lanterna refused to read),
/// 1 for anything else.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// Lanterna refused or failed.
    #[error(transparent)]
    Lanterna(#[from] lanterna::Error),
    /// A glTF file that cannot be used.
    #[error(transparent)]
    Gltf(#[from] lanterna_scene::gltf_model::GltfError),
    /// A scene file that cannot be used.
    #[error(transparent)]
    Scene(#[from] lanterna_scene::SceneError),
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

impl AppError {
    /// The process exit code for it: 2 when the input was bad (one line
    /// naming the file and the object), 1 when the device, the window or
    /// the output failed.
    pub fn exit_code(&self) -> u8 {
        match self {
            AppError::Gltf(_) | AppError::Scene(_) => 2,
            AppError::Lanterna(lanterna::Error::File(_) | lanterna::Error::Compile(_)) => 2,
            _ => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_gltf(path: &std::path::Path) -> Result<(), AppError> {
        lanterna_scene::gltf_model::load(path)?;
        Ok(())
    }

    fn load_scene(path: &std::path::Path) -> Result<(), AppError> {
        lanterna_scene::load(path)?;
        Ok(())
    }

    #[test]
    fn gltf_and_scene_errors_convert_with_their_exit_code() {
        let dir = std::env::temp_dir().join(format!("lanterna-app-error-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let gltf = dir.join("broken.gltf");
        std::fs::write(&gltf, "{ not json").unwrap();
        let e = load_gltf(&gltf).unwrap_err();
        assert!(matches!(e, AppError::Gltf(_)), "{e}");
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("broken.gltf"), "{e}");
        let scene = dir.join("broken.toml");
        std::fs::write(&scene, "[camera\n").unwrap();
        let e = load_scene(&scene).unwrap_err();
        assert!(matches!(e, AppError::Scene(_)), "{e}");
        assert_eq!(e.exit_code(), 2);
        let window = AppError::Window {
            reason: "no display".to_string(),
        };
        assert_eq!(window.exit_code(), 1);
    }
}

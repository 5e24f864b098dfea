//! What a program writes: PNGs, graph dot files, and the check of the
//! validation log at the end of a headless run.

use std::path::Path;

use lanterna::Context;

use crate::error::AppError;

/// Writes a graph's dot source to `path`, and an SVG beside it when
/// Graphviz's `dot` is installed.
pub fn write_dot(dot: &str, path: &Path) -> Result<(), AppError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| AppError::Io {
            path: dir.to_path_buf(),
            source: e,
        })?;
    }
    std::fs::write(path, dot).map_err(|e| AppError::Io {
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
pub fn finish(ctx: &Context, image: &image::RgbaImage, out: &Path) -> Result<(), AppError> {
    save_png(image, out)?;
    ctx.validation_log().check_clean()?;
    println!("wrote {}", out.display());
    Ok(())
}

/// Refuses, before anything is rendered, an output path whose extension
/// names no image format this program can write (PNG and Radiance HDR).
pub fn check_output_path(out: &Path) -> Result<(), AppError> {
    let refuse = |reason: String| AppError::OutputFormat {
        path: out.to_path_buf(),
        reason,
    };
    match image::ImageFormat::from_path(out) {
        Ok(f) if f.writing_enabled() && f == image::ImageFormat::Png => Ok(()),
        Ok(f) => Err(refuse(format!(
            "{f:?} images are not written here; give a .png path"
        ))),
        Err(_) => Err(refuse(
            "its extension names no image format; give a .png path".to_string(),
        )),
    }
}

/// Saves `image` as a PNG at `out`, creating its folder.
pub fn save_png(image: &image::RgbaImage, out: &Path) -> Result<(), AppError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| AppError::Save {
            path: out.to_path_buf(),
            source: image::ImageError::IoError(e),
        })?;
    }
    image.save(out).map_err(|source| AppError::Save {
        path: out.to_path_buf(),
        source,
    })
}

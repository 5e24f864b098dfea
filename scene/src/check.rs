//! Reading scene files: TOML parsed with positions, then every value
//! checked (ranges, names, required fields, which model takes which
//! field) before anything is built, each error with file:line:column. The
//! checks are the [`Checker`]'s, by part: `check_view.rs` (output, camera,
//! lights, ambient) and `check_objects.rs` (materials, meshes, instances).

use std::path::Path;

use crate::check_text::{first_non_finite_token, non_finite};
use crate::checker::{position, Checker};
use crate::format::SceneFile;
use crate::{Scene, SceneError};

/// Reads and checks a scene file.
pub fn load(file: &Path) -> Result<Scene, SceneError> {
    load_sized(file, None, None)
}

/// The most bytes a scene file may hold (16 MiB): scene files are short
/// text; a larger one is refused before it is read.
pub const SCENE_FILE_LIMIT: u64 = 16 << 20;

/// Like [`load`], with the output width and/or height replaced (the
/// camera's aspect follows): the file is read and checked once.
pub fn load_sized(
    file: &Path,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<Scene, SceneError> {
    let text =
        lanterna::files::read_text_bounded(file, SCENE_FILE_LIMIT).map_err(|e| SceneError {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot read the scene: {}", e.reason()),
        })?;
    parse_sized(file, &text, (width, height))
}

/// Checks a scene given as text; `file` names it in errors and anchors
/// relative paths.
pub fn parse(file: &Path, text: &str) -> Result<Scene, SceneError> {
    parse_sized(file, text, (None, None))
}

/// Parses and checks; `width` and `height`, when given, replace the file's.
fn parse_sized(
    file: &Path,
    text: &str,
    (new_width, new_height): (Option<u32>, Option<u32>),
) -> Result<Scene, SceneError> {
    let c = Checker { file, text };
    if let Some((at, value)) = toml::from_str::<toml::Value>(text)
        .ok()
        .and_then(|v| non_finite(&v, String::new()))
    {
        let start = first_non_finite_token(text).unwrap_or(0);
        return Err(c.error_at(
            start..start + 1,
            format!("{at} is {value}: every number in a scene file must be finite"),
        ));
    }
    let desc: SceneFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let (line, column) = position(text, span.start);
        SceneError {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })?;
    let (size, tone_mapping) = c.output(&desc.output, (new_width, new_height))?;
    let (width, height) = size;
    let (camera, eye, view_proj) = c.camera(&desc.camera, size)?;
    let lights = c.lights(&desc.lights)?;
    let ambient = c.ambient(&desc.ambient)?;
    let background = c.background(&desc.ambient, &ambient)?;
    let (materials, pbr_materials) = c.materials(&desc.materials)?;
    let meshes = c.meshes(&desc.meshes)?;
    let instances = c.instances(&desc.instances, &meshes, (&materials, &pbr_materials))?;
    let ray_tracing = c.ray_tracing(&desc.ray_tracing, &desc.lights)?;
    Ok(Scene {
        size: (width, height),
        camera,
        eye,
        view_proj,
        lights,
        ambient,
        materials,
        pbr_materials,
        meshes,
        instances,
        srgb: false,
        background,
        tone_mapping,
        msaa: 1,
        ray_tracing,
    })
}

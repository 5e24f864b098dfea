//! What Lanterna does with a file's extensions: the supported ones are
//! applied; a required one that is not supported refuses the file with the
//! extension's name as the first words; an optional one that is not is
//! named once as a warning with where the file uses it. Morph targets (not
//! applied) are warned about the same way: a file never renders silently
//! wrong.

use std::path::Path;

use serde_json::Value;

use super::GltfError;

/// The extensions whose effect Lanterna renders.
pub const SUPPORTED: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_diffuse_transmission",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// The file's JSON: a `.gltf` as it is, a `.glb`'s JSON chunk. `None`:
/// neither parses (the gltf crate reports why).
pub(super) fn raw_json(bytes: &[u8]) -> Option<Value> {
    if bytes.starts_with(b"glTF") && bytes.len() >= 20 {
        let len = u32::from_le_bytes(bytes[12..16].try_into().ok()?) as usize;
        let chunk = bytes.get(20..20usize.checked_add(len)?)?;
        return serde_json::from_slice(chunk).ok();
    }
    serde_json::from_slice(bytes).ok()
}

/// Refuses a file that requires an unsupported extension, or whose
/// extensions' numbers or texture indices are out of range; returns the
/// warnings for the rest (one line each, `warning: FILE uses ...`).
pub(super) fn check(path: &Path, raw: &Value) -> Result<Vec<String>, GltfError> {
    let file = path.file_name().map_or_else(
        || path.display().to_string(),
        |f| f.to_string_lossy().into(),
    );
    check_required(path, raw, &file)?;
    let mut warnings = unsupported_used(raw, &file);
    let high = raw.get("materials").map_or(0, high_sets);
    if high > 0 {
        warnings.push(format!(
            "warning: {file} reads TEXCOORD_2 or above ({}): read from TEXCOORD_1",
            plural(high, "texture")
        ));
    }
    for (k, m) in materials(raw).enumerate() {
        super::extension_numbers::check(path, k, m)?;
    }
    check_texture_indices(path, raw)?;
    let morphs = morph_primitives(raw);
    if morphs > 0 {
        warnings.push(format!(
            "warning: {file} has morph targets ({}): drawn without them",
            plural(morphs, "primitive")
        ));
    }
    Ok(warnings)
}

/// The strings of the array `key` of the file's root.
fn names(raw: &Value, key: &str) -> Vec<String> {
    raw.get(key)
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// The file's materials, as JSON.
fn materials(raw: &Value) -> impl Iterator<Item = &Value> {
    raw.get("materials")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
}

/// Every extension the file requires is supported.
fn check_required(path: &Path, raw: &Value, file: &str) -> Result<(), GltfError> {
    for name in names(raw, "extensionsRequired") {
        if !SUPPORTED.contains(&name.as_str()) {
            return Err(GltfError::extension(
                path,
                &name,
                format!(
                    "{name} is required by {file} and Lanterna does not support it \
                     (supported: {}); re-export the file without it",
                    SUPPORTED.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// A warning for each unsupported extension the file uses (and where).
fn unsupported_used(raw: &Value, file: &str) -> Vec<String> {
    let mut used = names(raw, "extensionsUsed");
    used.sort();
    used.dedup();
    used.iter()
        .filter(|n| !SUPPORTED.contains(&n.as_str()))
        .map(|name| {
            format!(
                "warning: {file} uses {name} ({}): ignored",
                where_used(raw, name)
            )
        })
        .collect()
}

/// Texture coordinate sets past TEXCOORD_1 (the vertex has two) that `v`
/// reads.
fn high_sets(v: &Value) -> usize {
    match v {
        Value::Object(m) => {
            let here = m
                .get("texCoord")
                .and_then(Value::as_u64)
                .is_some_and(|k| k > 1) as usize;
            here + m.values().map(high_sets).sum::<usize>()
        }
        Value::Array(a) => a.iter().map(high_sets).sum(),
        _ => 0,
    }
}

/// The extensions' texture infos name textures the file has.
fn check_texture_indices(path: &Path, raw: &Value) -> Result<(), GltfError> {
    let textures = raw
        .get("textures")
        .and_then(Value::as_array)
        .map_or(0, Vec::len);
    for (k, m) in materials(raw).enumerate() {
        for &(_, extension, key) in super::material::EXTENSION_TEXTURES {
            let Some(info) = m
                .get("extensions")
                .and_then(|e| e.get(extension))
                .and_then(|x| x.get(key))
            else {
                continue;
            };
            let index = info.get("index");
            if index
                .and_then(Value::as_u64)
                .is_none_or(|i| (i as usize) >= textures)
            {
                return Err(GltfError::new(
                    path,
                    format!(
                        "materials[{k}].extensions.{extension}.{key}.index is {}: the file has \
                         {textures} texture(s)",
                        index.unwrap_or(&Value::Null)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// How many primitives have morph targets.
fn morph_primitives(raw: &Value) -> usize {
    raw.get("meshes")
        .and_then(Value::as_array)
        .map_or(0, |meshes| {
            meshes
                .iter()
                .filter_map(|m| m.get("primitives").and_then(Value::as_array))
                .flatten()
                .filter(|p| p.get("targets").is_some())
                .count()
        })
}

fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// Where `name` appears in an `extensions` object: "2 materials, 1 node"
/// (top-level arrays by element), or "the file" for the root.
fn where_used(raw: &Value, name: &str) -> String {
    fn uses(v: &Value, name: &str) -> bool {
        match v {
            Value::Object(m) => {
                m.get("extensions").and_then(|e| e.get(name)).is_some()
                    || m.values().any(|x| uses(x, name))
            }
            Value::Array(a) => a.iter().any(|x| uses(x, name)),
            _ => false,
        }
    }
    let mut parts = Vec::new();
    if let Some(root) = raw.as_object() {
        if root.get("extensions").and_then(|e| e.get(name)).is_some() {
            parts.push("the file".to_string());
        }
        for (key, value) in root {
            if let Some(items) = value.as_array() {
                let n = items.iter().filter(|x| uses(x, name)).count();
                if n > 0 {
                    parts.push(plural(n, key.trim_end_matches('s')));
                }
            }
        }
    }
    if parts.is_empty() {
        "declared, not used".to_string()
    } else {
        parts.join(", ")
    }
}

//! KHR_materials_variants: the file's named material variants, the one
//! [`LoadOptions::variant`](super::LoadOptions::variant) chooses, and the
//! material each primitive draws with under it (its mapping for the
//! variant, else its own material, as the extension defines).

use std::path::Path;

use serde_json::Value;

use super::GltfError;

/// The extension's name.
pub const EXTENSION: &str = "KHR_materials_variants";

/// The variants' names, in the file's order.
pub(super) fn names(raw: &Value) -> Vec<String> {
    raw.get("extensions")
        .and_then(|e| e.get(EXTENSION))
        .and_then(|e| e.get("variants"))
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .enumerate()
                .map(|(k, v)| {
                    v.get("name")
                        .and_then(Value::as_str)
                        .map_or_else(|| format!("variant {k}"), str::to_string)
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The index of variant `name` among `names`: an unknown name is an error
/// that lists the file's variants.
pub(super) fn choose(path: &Path, names: &[String], name: &str) -> Result<usize, GltfError> {
    names.iter().position(|n| n == name).ok_or_else(|| {
        let have = if names.is_empty() {
            format!("the file has no material variants ({EXTENSION})")
        } else {
            format!(
                "its variants are {}",
                names
                    .iter()
                    .map(|n| format!("'{n}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        GltfError::new(
            path,
            format!("there is no material variant '{name}': {have}"),
        )
    })
}

/// The material `prim` draws with under `variant` (`None`: the default).
pub(super) fn material<'a>(
    prim: &gltf::Primitive<'a>,
    variant: Option<usize>,
) -> gltf::Material<'a> {
    variant
        .and_then(|v| {
            prim.mappings()
                .find(|m| m.variants().iter().any(|&x| x as usize == v))
        })
        .map_or_else(|| prim.material(), |m| m.material())
}

/// Refuses mappings that name a material or a variant the file does not
/// have (the gltf crate would draw the default material instead, or never
/// match), naming the primitive and the mapping.
pub(super) fn check(path: &Path, raw: &Value) -> Result<(), GltfError> {
    let variants = names(raw).len();
    let materials = raw
        .get("materials")
        .and_then(Value::as_array)
        .map_or(0, Vec::len);
    let meshes = raw.get("meshes").and_then(Value::as_array);
    for (m, mesh) in meshes.into_iter().flatten().enumerate() {
        let prims = mesh.get("primitives").and_then(Value::as_array);
        for (p, prim) in prims.into_iter().flatten().enumerate() {
            let Some(mappings) = prim
                .get("extensions")
                .and_then(|e| e.get(EXTENSION))
                .and_then(|e| e.get("mappings"))
                .and_then(Value::as_array)
            else {
                continue;
            };
            for (k, mapping) in mappings.iter().enumerate() {
                let at =
                    format!("meshes[{m}].primitives[{p}].extensions.{EXTENSION}.mappings[{k}]");
                let index = |v: Option<&Value>| v.and_then(Value::as_u64);
                match index(mapping.get("material")) {
                    Some(i) if (i as usize) < materials => {}
                    _ => {
                        return Err(GltfError::new(
                            path,
                            format!(
                                "{at}.material is {}: the file has {materials} material(s)",
                                mapping.get("material").unwrap_or(&Value::Null)
                            ),
                        ))
                    }
                }
                let listed = mapping.get("variants").and_then(Value::as_array);
                for v in listed.into_iter().flatten() {
                    if index(Some(v)).is_none_or(|i| (i as usize) >= variants) {
                        return Err(GltfError::new(
                            path,
                            format!(
                                "{at}.variants holds {v}: the file declares {variants} \
                                 variant(s)"
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

//! The numbers of the KHR_materials extensions, in the ranges their
//! specifications give: factors in [0, 1], thicknesses and distances of 0
//! or more (the attenuation distance: more than 0), angles and indices of
//! refraction within 32-bit floats, and colours of three numbers.

use std::path::Path;

use serde_json::Value;

use super::GltfError;

/// One material's JSON, with where it is for errors.
struct Material<'m> {
    path: &'m Path,
    index: usize,
    json: &'m Value,
}

impl Material<'_> {
    /// The value of `key` in the material's extension `name`.
    fn ext(&self, name: &str, key: &str) -> Option<&Value> {
        self.json
            .get("extensions")
            .and_then(|e| e.get(name))
            .and_then(|x| x.get(key))
    }

    /// The error for `what` of value `v`, which breaks `rule`.
    fn bad(&self, what: &str, v: &Value, rule: &str) -> GltfError {
        GltfError::new(
            self.path,
            format!("materials[{}].extensions.{what} is {v}: {rule}", self.index),
        )
    }
}

/// Checks material `index` (`json`) of the file at `path`.
pub(super) fn check(path: &Path, index: usize, json: &Value) -> Result<(), GltfError> {
    let m = Material { path, index, json };
    check_ior(&m)?;
    check_unit_factors(&m)?;
    check_non_negative(&m)?;
    check_angles_and_iors(&m)?;
    check_colors(&m)?;
    check_texture_transforms(path, index, json, "")
}

/// Every KHR_texture_transform of the material (on any texture info, in
/// the core material or an extension): offset, rotation and scale finite
/// as 32-bit floats (1e39 is a JSON number, but infinite as a float).
fn check_texture_transforms(
    path: &Path,
    index: usize,
    json: &Value,
    at: &str,
) -> Result<(), GltfError> {
    match json {
        Value::Object(map) => {
            for (key, v) in map {
                let here = if at.is_empty() {
                    key.clone()
                } else {
                    format!("{at}.{key}")
                };
                if key == "KHR_texture_transform" {
                    for field in ["offset", "rotation", "scale"] {
                        let Some(f) = v.get(field) else { continue };
                        let numbers: Vec<&Value> = match f {
                            Value::Array(a) => a.iter().collect(),
                            other => vec![other],
                        };
                        let ok = numbers
                            .iter()
                            .all(|n| n.as_f64().is_some_and(|x| (x as f32).is_finite()));
                        if !ok {
                            return Err(GltfError::new(
                                path,
                                format!(
                                    "materials[{index}].{here}.{field} is {f}: it must be numbers \
                                     within 32-bit floats"
                                ),
                            ));
                        }
                    }
                }
                check_texture_transforms(path, index, v, &here)?;
            }
        }
        Value::Array(items) => {
            for (k, v) in items.iter().enumerate() {
                check_texture_transforms(path, index, v, &format!("{at}[{k}]"))?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// KHR_materials_ior's ior: 0 (a mirror's f0 of 1), or at least 1.
fn check_ior(m: &Material<'_>) -> Result<(), GltfError> {
    if let Some(v) = m.ext("KHR_materials_ior", "ior") {
        let ok = v
            .as_f64()
            .is_some_and(|x| x == 0.0 || (x >= 1.0 && (x as f32).is_finite()));
        if !ok {
            return Err(m.bad(
                "KHR_materials_ior.ior",
                v,
                "it must be 0, or at least 1 and within 32-bit floats",
            ));
        }
    }
    Ok(())
}

/// Factors that must lie in [0, 1].
fn check_unit_factors(m: &Material<'_>) -> Result<(), GltfError> {
    for (extension, key) in [
        ("KHR_materials_clearcoat", "clearcoatFactor"),
        ("KHR_materials_clearcoat", "clearcoatRoughnessFactor"),
        ("KHR_materials_specular", "specularFactor"),
        ("KHR_materials_transmission", "transmissionFactor"),
        ("KHR_materials_iridescence", "iridescenceFactor"),
        ("KHR_materials_anisotropy", "anisotropyStrength"),
        (
            "KHR_materials_diffuse_transmission",
            "diffuseTransmissionFactor",
        ),
        ("KHR_materials_sheen", "sheenRoughnessFactor"),
    ] {
        if let Some(v) = m.ext(extension, key) {
            if !v.as_f64().is_some_and(|x| (0.0..=1.0).contains(&x)) {
                return Err(m.bad(&format!("{extension}.{key}"), v, "it must lie in [0, 1]"));
            }
        }
    }
    Ok(())
}

/// Numbers of 0 or more (the attenuation distance: more than 0).
fn check_non_negative(m: &Material<'_>) -> Result<(), GltfError> {
    // Numbers of 0 or more (the attenuation distance: more than 0).
    for (extension, key, zero) in [
        ("KHR_materials_volume", "thicknessFactor", true),
        ("KHR_materials_volume", "attenuationDistance", false),
        ("KHR_materials_dispersion", "dispersion", true),
        ("KHR_materials_emissive_strength", "emissiveStrength", true),
        (
            "KHR_materials_iridescence",
            "iridescenceThicknessMinimum",
            true,
        ),
        (
            "KHR_materials_iridescence",
            "iridescenceThicknessMaximum",
            true,
        ),
    ] {
        if let Some(v) = m.ext(extension, key) {
            let ok = v
                .as_f64()
                .is_some_and(|x| (x > 0.0 || zero && x == 0.0) && (x as f32).is_finite());
            if !ok {
                return Err(m.bad(
                    &format!("{extension}.{key}"),
                    v,
                    if zero {
                        "it must be 0 or more, within 32-bit floats"
                    } else {
                        "it must be more than 0, within 32-bit floats (leave it out for none)"
                    },
                ));
            }
        }
    }
    Ok(())
}

/// The anisotropy rotation (radians) and the iridescence ior (at least 1).
fn check_angles_and_iors(m: &Material<'_>) -> Result<(), GltfError> {
    if let Some(v) = m.ext("KHR_materials_anisotropy", "anisotropyRotation") {
        if !v.as_f64().is_some_and(|x| (x as f32).is_finite()) {
            return Err(m.bad(
                "KHR_materials_anisotropy.anisotropyRotation",
                v,
                "it must be a number of radians, within 32-bit floats",
            ));
        }
    }
    if let Some(v) = m.ext("KHR_materials_iridescence", "iridescenceIor") {
        if !v
            .as_f64()
            .is_some_and(|x| x >= 1.0 && (x as f32).is_finite())
        {
            return Err(m.bad(
                "KHR_materials_iridescence.iridescenceIor",
                v,
                "it must be at least 1, within 32-bit floats",
            ));
        }
    }
    Ok(())
}

/// Colours: three numbers in [0, 1] (the specular colour: of 0 or more).
fn check_colors(m: &Material<'_>) -> Result<(), GltfError> {
    for (extension, key) in [
        ("KHR_materials_volume", "attenuationColor"),
        (
            "KHR_materials_diffuse_transmission",
            "diffuseTransmissionColorFactor",
        ),
        ("KHR_materials_sheen", "sheenColorFactor"),
    ] {
        let Some(v) = m.ext(extension, key) else {
            continue;
        };
        let ok = v.as_array().is_some_and(|a| {
            a.len() == 3
                && a.iter()
                    .all(|x| x.as_f64().is_some_and(|x| (0.0..=1.0).contains(&x)))
        });
        if !ok {
            return Err(m.bad(
                &format!("{extension}.{key}"),
                v,
                "it must be three numbers in [0, 1]",
            ));
        }
    }
    if let Some(v) = m.ext("KHR_materials_specular", "specularColorFactor") {
        let ok = v.as_array().is_some_and(|a| {
            a.len() == 3
                && a.iter().all(|x| {
                    x.as_f64()
                        .is_some_and(|x| x >= 0.0 && (x as f32).is_finite())
                })
        });
        if !ok {
            return Err(m.bad(
                "KHR_materials_specular.specularColorFactor",
                v,
                "it must be three numbers of 0 or more, within 32-bit floats",
            ));
        }
    }
    Ok(())
}

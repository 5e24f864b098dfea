//! KHR_lights_punctual: the file's directional, point and spot lights,
//! placed by their nodes, in the units the lighting passes take, and the
//! ranges the extension gives its numbers.
//!
//! A light shines along its node's −Z (directional and spot) from its
//! node's origin (point and spot); node scale does not change it. Its
//! `intensity` (lux for a directional light, candela for a point or a spot)
//! times its `color` is what the metallic–roughness BRDF is multiplied by
//! in the Khronos renderer (`L = Σ I·c·f·cos θ`); Lanterna's lights carry
//! `π` apart from the BRDF (`L = Σ l·π·f·cos θ`), so a light's
//! [`Light`] colour is `I·c/π`. Without a `range` a point or spot light
//! falls off as `1/d²` forever (the range is `f32::MAX`).

use std::f32::consts::PI;
use std::path::Path;

use lanterna::glam::{Mat4, Vec3};
use lanterna_passes::lighting::{Light, MAX_LIGHTS};
use serde_json::Value;

use super::GltfError;

/// The extension's name.
pub const EXTENSION: &str = "KHR_lights_punctual";

/// `light` (the file's `KHR_lights_punctual.lights[k]`) on a node placed by
/// `world`.
pub(super) fn read(light: &gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
    let color = Vec3::from(light.color()) * light.intensity() / PI;
    let position = world.w_axis.truncate();
    // Along the node's −Z: normalized, so a scaled node shines the same.
    let along = world
        .transform_vector3(-Vec3::Z)
        .try_normalize()
        .unwrap_or(-Vec3::Z);
    let range = light.range().unwrap_or(f32::MAX);
    match light.kind() {
        gltf::khr_lights_punctual::Kind::Directional => Light::Directional {
            toward: -along,
            color,
        },
        gltf::khr_lights_punctual::Kind::Point => Light::Point {
            position,
            color,
            range,
        },
        gltf::khr_lights_punctual::Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => Light::Spot {
            position,
            direction: along,
            color,
            range,
            cos_inner: inner_cone_angle.cos(),
            cos_outer: outer_cone_angle.cos(),
        },
    }
}

/// The lights a scene placed, at most [`MAX_LIGHTS`] (the lighting passes'
/// limit): the rest are named in a warning.
pub(super) fn limit(path: &Path, lights: &mut Vec<Light>, warnings: &mut Vec<String>) {
    if lights.len() > MAX_LIGHTS {
        warnings.push(format!(
            "warning: {} places {} KHR_lights_punctual lights: the first {MAX_LIGHTS} in node \
             order are drawn (the lighting passes take {MAX_LIGHTS})",
            path.file_name().unwrap_or_default().to_string_lossy(),
            lights.len()
        ));
        lights.truncate(MAX_LIGHTS);
    }
}

/// Refuses a light whose numbers lie outside the ranges the extension
/// gives them (or past what a 32-bit float holds), naming the light.
pub(super) fn check(path: &Path, raw: &Value) -> Result<(), GltfError> {
    let Some(lights) = raw
        .get("extensions")
        .and_then(|e| e.get(EXTENSION))
        .and_then(|e| e.get("lights"))
        .and_then(Value::as_array)
    else {
        return Ok(());
    };
    for (k, light) in lights.iter().enumerate() {
        let bad = |field: &str, v: &Value, rule: &str| {
            GltfError::new(
                path,
                format!("extensions.{EXTENSION}.lights[{k}]{field} is {v}: {rule}"),
            )
        };
        let number = |v: &Value| v.as_f64().filter(|x| (*x as f32).is_finite());
        if let Some(v) = light.get("intensity") {
            if !number(v).is_some_and(|x| x >= 0.0) {
                return Err(bad(
                    ".intensity",
                    v,
                    "it must be 0 or more (lux or candela), within 32-bit floats",
                ));
            }
        }
        if let Some(v) = light.get("color") {
            let ok = v.as_array().is_some_and(|a| {
                a.len() == 3
                    && a.iter()
                        .all(|x| number(x).is_some_and(|x| (0.0..=1.0).contains(&x)))
            });
            if !ok {
                return Err(bad(
                    ".color",
                    v,
                    "it must be three numbers in [0, 1] (intensity scales the light)",
                ));
            }
        }
        if let Some(v) = light.get("range") {
            if !number(v).is_some_and(|x| x > 0.0) {
                return Err(bad(
                    ".range",
                    v,
                    "it must be more than 0 (leave it out for a light without one)",
                ));
            }
        }
        if let Some(spot) = light.get("spot") {
            let angle = |key: &str, default: f64| match spot.get(key) {
                None => Ok(default),
                Some(v) => number(v).ok_or_else(|| {
                    bad(&format!(".spot.{key}"), v, "it must be a number of radians")
                }),
            };
            let inner = angle("innerConeAngle", 0.0)?;
            let outer = angle("outerConeAngle", std::f64::consts::FRAC_PI_4)?;
            let half_pi = std::f64::consts::FRAC_PI_2;
            if !(outer > 0.0 && outer <= half_pi) {
                return Err(bad(
                    ".spot.outerConeAngle",
                    &Value::from(outer),
                    "it must be more than 0 and at most pi/2",
                ));
            }
            if !(inner >= 0.0 && inner < outer) {
                return Err(bad(
                    ".spot.innerConeAngle",
                    &Value::from(inner),
                    &format!("it must be at least 0 and less than outerConeAngle ({outer})"),
                ));
            }
        }
    }
    Ok(())
}

//! The glTF 2.0 specification's ranges for the numbers that reach the GPU,
//! checked on the JSON with the other rules (rules.rs): node transforms,
//! cameras and material factors.

use std::path::Path;

use super::GltfError;

/// The numbers the spec bounds, before they reach the GPU: node
/// transforms finite (a rotation a unit quaternion, not zero), cameras
/// within the spec's ranges, material factors within theirs.
pub(super) fn check_numbers(path: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    for (i, node) in root.nodes.iter().enumerate() {
        let parts: [(&str, Option<&[f32]>); 4] = [
            ("matrix", node.matrix.as_ref().map(|m| &m[..])),
            ("translation", node.translation.as_ref().map(|t| &t[..])),
            ("rotation", node.rotation.as_ref().map(|r| &r.0[..])),
            ("scale", node.scale.as_ref().map(|s| &s[..])),
        ];
        for (what, v) in parts {
            if let Some(v) = v.filter(|v| !finite(v)) {
                return Err(fail(format!(
                    "nodes[{i}].{what} is {v:?}: every number must be finite"
                )));
            }
        }
        if let Some(r) = &node.rotation {
            let len = r.0.iter().map(|x| x * x).sum::<f32>().sqrt();
            // Normalized where read; a zero quaternion has no direction.
            if len < 1e-6 {
                return Err(fail(format!(
                    "nodes[{i}].rotation is {:?}: a rotation is a unit quaternion, not zero",
                    r.0
                )));
            }
        }
    }
    for (c, camera) in root.cameras.iter().enumerate() {
        if let Some(p) = &camera.perspective {
            let at = format!("cameras[{c}].perspective");
            if !(p.yfov.is_finite() && p.yfov > 0.0 && p.yfov < std::f32::consts::PI) {
                return Err(fail(format!(
                    "{at}.yfov is {}: it must lie in (0, pi) radians",
                    p.yfov
                )));
            }
            if let Some(a) = p.aspect_ratio.filter(|a| !(a.is_finite() && *a > 0.0)) {
                return Err(fail(format!("{at}.aspectRatio is {a}: it must be above 0")));
            }
            if !(p.znear.is_finite() && p.znear > 0.0) {
                return Err(fail(format!(
                    "{at}.znear is {}: it must be above 0",
                    p.znear
                )));
            }
            if let Some(f) = p
                .zfar
                .filter(|f| f.partial_cmp(&p.znear) != Some(std::cmp::Ordering::Greater))
            {
                return Err(fail(format!(
                    "{at}.zfar is {f}: it must be greater than znear ({})",
                    p.znear
                )));
            }
        }
        if let Some(o) = &camera.orthographic {
            let at = format!("cameras[{c}].orthographic");
            for (what, v) in [("xmag", o.xmag), ("ymag", o.ymag)] {
                if !v.is_finite() || v == 0.0 {
                    return Err(fail(format!(
                        "{at}.{what} is {v}: it must be finite and not 0"
                    )));
                }
            }
            if !(o.znear.is_finite() && o.znear >= 0.0) {
                return Err(fail(format!(
                    "{at}.znear is {}: it must be 0 or more",
                    o.znear
                )));
            }
            if !(o.zfar.is_finite() && o.zfar > o.znear) {
                return Err(fail(format!(
                    "{at}.zfar is {}: it must be finite and greater than znear ({})",
                    o.zfar, o.znear
                )));
            }
        }
    }
    let unit = |v: f32| (0.0..=1.0).contains(&v);
    for (m, material) in root.materials.iter().enumerate() {
        let at = format!("materials[{m}]");
        let pbr = &material.pbr_metallic_roughness;
        let factors: [(&str, &[f32]); 4] = [
            (
                "pbrMetallicRoughness.baseColorFactor",
                &pbr.base_color_factor.0,
            ),
            (
                "pbrMetallicRoughness.metallicFactor",
                std::slice::from_ref(&pbr.metallic_factor.0),
            ),
            (
                "pbrMetallicRoughness.roughnessFactor",
                std::slice::from_ref(&pbr.roughness_factor.0),
            ),
            ("emissiveFactor", &material.emissive_factor.0),
        ];
        for (what, v) in factors {
            if !v.iter().all(|&x| unit(x)) {
                return Err(fail(format!(
                    "{at}.{what} is {v:?}: each must lie in [0, 1]"
                )));
            }
        }
        if let Some(o) = &material.occlusion_texture {
            if !unit(o.strength.0) {
                return Err(fail(format!(
                    "{at}.occlusionTexture.strength is {}: it must lie in [0, 1]",
                    o.strength.0
                )));
            }
        }
        if let Some(n) = &material.normal_texture {
            if !n.scale.is_finite() {
                return Err(fail(format!(
                    "{at}.normalTexture.scale is {}: it must be finite",
                    n.scale
                )));
            }
        }
        if let Some(c) = &material.alpha_cutoff {
            if !(c.0.is_finite() && c.0 >= 0.0) {
                return Err(fail(format!(
                    "{at}.alphaCutoff is {}: it must be 0 or more",
                    c.0
                )));
            }
        }
    }
    Ok(())
}

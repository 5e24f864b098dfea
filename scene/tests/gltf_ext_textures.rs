//! The KHR_materials extensions' textures: for each, a quad drawn with a
//! factor and a uniform texture renders as the same quad drawn with the
//! factor times the texel (decoded from sRGB for colour textures) and no
//! texture, so each texture is bound, read from its channel and applied as
//! its extension defines; a texture index past the file's textures is
//! refused.

use lanterna::glam::Vec3;
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::gltf_model::{base64, load};
use serde_json::{json, Value};

use crate::gltf_features::{draw_model, quad_doc, write, UNLIT, W};
use crate::support::view;

/// sRGB-encoded `v` (0..255) as linear.
fn linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A front quad with `material` (and, when given, `texel` as a 2 x 2 PNG
/// for texture 0) over an unlit red quad behind it.
fn doc(material: Value, texel: Option<[u8; 4]>) -> Value {
    let mut d = quad_doc(0.0, material);
    d["materials"].as_array_mut().unwrap().push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.0, 0.0, 1.0]},
        "extensions": {UNLIT: {}}
    }));
    let mut back = d["meshes"][0].clone();
    back["primitives"][0]["material"] = json!(1);
    d["meshes"].as_array_mut().unwrap().push(back);
    d["nodes"] = json!([{"mesh": 0}, {"mesh": 1, "translation": [0.0, 0.0, -0.5]}]);
    d["scenes"] = json!([{"nodes": [0, 1]}]);
    if let Some(t) = texel {
        let mut png = Vec::new();
        image::RgbaImage::from_pixel(2, 2, image::Rgba(t))
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
        d["textures"] = json!([{"source": 0}]);
    }
    d
}

fn draw(name: &str, d: &Value) -> image::RgbaImage {
    let model = load(&write(name, d)).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        model.warnings.iter().all(|w| !w.contains("texture")),
        "{name}: {:?}",
        model.warnings
    );
    let mut v = view();
    v.lights = vec![
        Light::Directional {
            toward: Vec3::new(0.4, 0.3, 0.85).normalize(),
            color: Vec3::splat(0.6),
        },
        Light::Directional {
            toward: Vec3::new(-0.2, 0.1, -1.0).normalize(),
            color: Vec3::splat(0.4),
        },
    ];
    v.ambient = Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.35, 0.4),
        down: Vec3::new(0.15, 0.1, 0.05),
        direction: Vec3::new(0.3, 1.0, 0.2).normalize(),
    };
    draw_model(&model, &v)
}

fn largest_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|k| p.0[k].abs_diff(q.0[k])).max().unwrap())
        .max()
        .unwrap()
}

/// A material of `extension` with `textured` (its texture info keys set to
/// texture 0) against `plain`, both over a base of `base`.
fn check(name: &str, extension: &str, textured: Value, plain: Value, texel: [u8; 4]) {
    let material = |ext: Value| {
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.5, 0.4, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5},
            "extensions": {extension: ext, "KHR_materials_ior": {"ior": 2.5}}
        })
    };
    let with = draw(
        &format!("{name}-textured.gltf"),
        &doc(material(textured.clone()), Some(texel)),
    );
    let without = draw(&format!("{name}-factor.gltf"), &doc(material(plain), None));
    let off = largest_difference(&with, &without);
    assert!(
        off <= 2,
        "{name}: the textured quad is {off} levels from the factor's"
    );
    // And the texture matters: the factors of `textured` without their
    // texture draw something else.
    let mut bare = textured;
    if let Some(o) = bare.as_object_mut() {
        o.retain(|k, _| !k.ends_with("Texture"));
    }
    let untextured = draw(
        &format!("{name}-untextured.gltf"),
        &doc(material(bare), None),
    );
    let change = largest_difference(&with, &untextured);
    assert!(change > 2, "{name}: the texture changes {change} levels");
}

#[test]
fn each_extension_texture_scales_its_factor_from_its_channel() {
    let t = json!({"index": 0});
    let half = 128.0 / 255.0;
    check(
        "specular-color",
        "KHR_materials_specular",
        json!({"specularColorFactor": [1.0, 1.0, 1.0], "specularColorTexture": t}),
        json!({"specularColorFactor": [linear(230), linear(100), linear(40)]}),
        [230, 100, 40, 255],
    );
    check(
        "specular",
        "KHR_materials_specular",
        json!({"specularFactor": 1.0, "specularTexture": t}),
        json!({"specularFactor": half}),
        [0, 0, 0, 128],
    );
    check(
        "clearcoat",
        "KHR_materials_clearcoat",
        json!({"clearcoatFactor": 1.0, "clearcoatTexture": t, "clearcoatRoughnessFactor": 0.8, "clearcoatRoughnessTexture": t}),
        json!({"clearcoatFactor": half, "clearcoatRoughnessFactor": 0.8 * (64.0 / 255.0)}),
        [128, 64, 0, 255],
    );
    check(
        "transmission",
        "KHR_materials_transmission",
        json!({"transmissionFactor": 1.0, "transmissionTexture": t}),
        json!({"transmissionFactor": half}),
        [128, 0, 0, 255],
    );
    check(
        "sheen",
        "KHR_materials_sheen",
        json!({"sheenColorFactor": [1.0, 1.0, 1.0], "sheenColorTexture": t, "sheenRoughnessFactor": 1.0, "sheenRoughnessTexture": t}),
        json!({"sheenColorFactor": [linear(200), linear(150), linear(60)], "sheenRoughnessFactor": half}),
        [200, 150, 60, 128],
    );
    check(
        "iridescence",
        "KHR_materials_iridescence",
        json!({"iridescenceFactor": 1.0, "iridescenceTexture": t, "iridescenceThicknessMinimum": 100.0, "iridescenceThicknessMaximum": 500.0, "iridescenceThicknessTexture": t}),
        json!({"iridescenceFactor": 200.0 / 255.0, "iridescenceThicknessMaximum": 100.0 + 400.0 * half}),
        [200, 128, 0, 255],
    );
    check(
        "diffuse-transmission",
        "KHR_materials_diffuse_transmission",
        json!({"diffuseTransmissionFactor": 1.0, "diffuseTransmissionTexture": t, "diffuseTransmissionColorFactor": [1.0, 1.0, 1.0], "diffuseTransmissionColorTexture": t}),
        json!({"diffuseTransmissionFactor": half, "diffuseTransmissionColorFactor": [linear(60), linear(220), linear(120)]}),
        [60, 220, 120, 128],
    );
}

#[test]
fn an_anisotropy_texture_turns_the_grain_and_scales_the_strength() {
    // Direction (cos 0.6, sin 0.6) encoded as (d + 1) / 2, strength 0.5.
    let (c, s) = (0.6f32.cos(), 0.6f32.sin());
    let enc = |x: f32| ((x + 1.0) / 2.0 * 255.0).round() as u8;
    let texel = [enc(c), enc(s), 128, 255];
    // The encoded direction is what the factor's rotation must match.
    let decoded = (
        texel[0] as f32 / 255.0 * 2.0 - 1.0,
        texel[1] as f32 / 255.0 * 2.0 - 1.0,
    );
    let rotation = decoded.1.atan2(decoded.0);
    let length = (decoded.0 * decoded.0 + decoded.1 * decoded.1).sqrt();
    assert!((length - 1.0).abs() < 0.02);
    let material = |ext: Value| {
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.5},
            "extensions": {"KHR_materials_anisotropy": ext}
        })
    };
    let with = draw(
        "anisotropy-textured.gltf",
        &doc(
            material(json!({"anisotropyStrength": 1.0, "anisotropyTexture": {"index": 0}})),
            Some(texel),
        ),
    );
    let without = draw(
        "anisotropy-factor.gltf",
        &doc(
            material(json!({"anisotropyStrength": 128.0 / 255.0, "anisotropyRotation": rotation})),
            None,
        ),
    );
    let off = largest_difference(&with, &without);
    assert!(off <= 2, "anisotropy: {off} levels");
}

#[test]
fn a_clearcoat_normal_texture_tilts_the_coat_alone() {
    // A flat normal texel changes nothing; a tilted one moves the coat's
    // highlight (the base, without a normal texture, stays).
    let material = |tex: bool| {
        let mut ext = json!({"clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.2});
        if tex {
            ext["clearcoatNormalTexture"] = json!({"index": 0, "scale": 1.0});
        }
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.3, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9},
            "extensions": {"KHR_materials_clearcoat": ext}
        })
    };
    let plain = draw("coat-normal-none.gltf", &doc(material(false), None));
    let flat = draw(
        "coat-normal-flat.gltf",
        &doc(material(true), Some([128, 128, 255, 255])),
    );
    // Tilted to the key light's half vector: the coat's sharp highlight
    // lights the quad.
    let h = (Vec3::new(0.4, 0.3, 0.85).normalize() + Vec3::Z).normalize();
    let enc = |x: f32| ((x + 1.0) / 2.0 * 255.0).round() as u8;
    let tilted = draw(
        "coat-normal-tilted.gltf",
        &doc(material(true), Some([enc(h.x), enc(h.y), enc(h.z), 255])),
    );
    assert!(largest_difference(&plain, &flat) <= 2);
    assert!(largest_difference(&plain, &tilted) > 8);
}

#[test]
fn an_extension_texture_index_past_the_files_textures_is_refused() {
    let d = doc(
        json!({"extensions": {"KHR_materials_sheen": {"sheenColorFactor": [1.0, 1.0, 1.0], "sheenColorTexture": {"index": 3}}}}),
        Some([255; 4]),
    );
    let e = load(&write("sheen-bad-texture.gltf", &d))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials[0].extensions.KHR_materials_sheen.sheenColorTexture.index is 3")
            && e.contains("1 texture(s)"),
        "{e}"
    );
    let _ = W;
}

//! KHR_materials_variants: a quad whose material changes with the variant
//! chosen by name, the default where a variant maps nothing, an unknown
//! name refused with the file's names, mappings that point nowhere
//! refused, and a variant's own textures decoded.

use lanterna_scene::gltf_model::{base64, load, load_with, LoadOptions, Model};
use serde_json::{json, Value};

use crate::gltf_features::{draw_model, quad_doc, write, UNLIT};
use crate::support::view;

const EXT: &str = "KHR_materials_variants";

fn unlit(rgb: [f32; 3]) -> Value {
    json!({"pbrMetallicRoughness": {"baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0]}, "extensions": {UNLIT: {}}})
}

/// A green quad (material 0) with materials red (1) and blue (2), and
/// variants "red", "blue" and "plain" (which maps nothing).
fn variant_quad() -> Value {
    let mut d = quad_doc(0.0, unlit([0.0, 1.0, 0.0]));
    d["materials"]
        .as_array_mut()
        .unwrap()
        .extend([unlit([1.0, 0.0, 0.0]), unlit([0.0, 0.0, 1.0])]);
    d["extensionsUsed"] = json!([UNLIT, EXT]);
    d["extensions"] =
        json!({EXT: {"variants": [{"name": "red"}, {"name": "blue"}, {"name": "plain"}]}});
    d["meshes"][0]["primitives"][0]["extensions"] = json!({EXT: {"mappings": [
        {"material": 1, "variants": [0]},
        {"material": 2, "variants": [1]}
    ]}});
    d
}

fn with_variant(name: &str, doc: &Value, variant: Option<&str>) -> Result<Model, String> {
    load_with(
        &write(name, doc),
        LoadOptions {
            variant: variant.map(str::to_string),
            ..LoadOptions::default()
        },
    )
    .map_err(|e| e.to_string())
}

#[test]
fn each_variant_draws_its_mapped_material_and_an_unmapped_one_the_default() {
    let doc = variant_quad();
    for (variant, want) in [
        (None, [0u8, 255, 0]),
        (Some("red"), [255, 0, 0]),
        (Some("blue"), [0, 0, 255]),
        (Some("plain"), [0, 255, 0]),
    ] {
        let model = with_variant("variants.gltf", &doc, variant).unwrap();
        assert_eq!(model.variants, ["red", "blue", "plain"]);
        let image = draw_model(&model, &view());
        let got = image.get_pixel(16, 16).0;
        assert_eq!(got[..3], want, "variant {variant:?}");
        // Without a choice a note names the variants.
        let noted = model
            .warnings
            .iter()
            .any(|w| w.contains("3 material variant(s)") && w.contains("'red', 'blue', 'plain'"));
        assert_eq!(noted, variant.is_none(), "{:?}", model.warnings);
    }
}

#[test]
fn an_unknown_variant_is_refused_with_the_names_the_file_has() {
    let e = with_variant("variants-unknown.gltf", &variant_quad(), Some("purple")).unwrap_err();
    assert!(
        e.contains("variants-unknown.gltf")
            && e.contains("no material variant 'purple'")
            && e.contains("'red', 'blue', 'plain'"),
        "{e}"
    );
    let plain = quad_doc(0.0, json!({}));
    let e = with_variant("no-variants.gltf", &plain, Some("red")).unwrap_err();
    assert!(e.contains("has no material variants"), "{e}");
}

#[test]
fn mappings_to_a_missing_material_or_variant_are_refused_naming_the_mapping() {
    for (k, (mapping, said)) in [
        (
            json!({"material": 7, "variants": [0]}),
            ".mappings[1].material is 7",
        ),
        (
            json!({"material": 1, "variants": [5]}),
            ".mappings[1].variants holds 5",
        ),
        (json!({"variants": [0]}), ".mappings[1].material is null"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut doc = variant_quad();
        doc["meshes"][0]["primitives"][0]["extensions"][EXT]["mappings"][1] = mapping;
        let name = format!("bad-mapping-{k}.gltf");
        let e = load(&write(&name, &doc)).unwrap_err().to_string();
        assert!(
            e.contains(&name)
                && e.contains(&format!("meshes[0].primitives[0].extensions.{EXT}"))
                && e.contains(said),
            "{e}"
        );
    }
}

#[test]
fn a_texture_only_a_variant_samples_is_decoded() {
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 128, 0, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut doc = variant_quad();
    doc["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    doc["textures"] = json!([{"source": 0}]);
    // The "blue" variant's material: white, textured orange.
    doc["materials"][2] = unlit([1.0, 1.0, 1.0]);
    doc["materials"][2]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
    let model = with_variant("variant-texture.gltf", &doc, Some("blue")).unwrap();
    assert!(model.images[0].is_some(), "the blue variant's texture");
    let p = draw_model(&model, &view()).get_pixel(16, 16).0;
    assert!(p[0] == 255 && p[1].abs_diff(128) <= 1 && p[2] == 0, "{p:?}");
}

//! The layered KHR_materials extensions: KHR_materials_clearcoat's white
//! GGX lobe over a sphere, every pixel checked against the CPU
//! evaluation of the extension's layering (pbr_spec), and a clearcoat in a
//! white furnace still returning the environment.

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_spec::{shade_pbr, Clearcoat, MetallicRoughness};
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::gltf_model::load;
use serde_json::{json, Value};

use crate::gltf_features::{doc, draw_model, encode, le, write, W};
use crate::support::view;

/// A unit sphere (48 × 24, positions and normals) as mesh 0 with
/// `material`.
fn sphere_doc(material: Value) -> Value {
    let (v, i) = lanterna_passes::shapes::uv_sphere(1.0, 96, 48);
    let positions: Vec<f32> = v.iter().flat_map(|q| q.position.to_array()).collect();
    let normals: Vec<f32> = v.iter().flat_map(|q| q.normal.to_array()).collect();
    let mut bin = le(&positions, |f: f32| f.to_le_bytes().to_vec());
    let a = bin.len();
    bin.extend(le(&normals, |f: f32| f.to_le_bytes().to_vec()));
    let b = bin.len();
    bin.extend(le(&i, |x: u32| x.to_le_bytes().to_vec()));
    let mut d = doc(&bin, &[(0, a), (a, b - a), (b, bin.len() - b)]);
    d["accessors"] = json!([
        {"bufferView": 0, "componentType": 5126, "count": v.len(), "type": "VEC3", "min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]},
        {"bufferView": 1, "componentType": 5126, "count": v.len(), "type": "VEC3"},
        {"bufferView": 2, "componentType": 5125, "count": i.len(), "type": "SCALAR"}
    ]);
    d["meshes"] = json!([{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}]);
    d["materials"] = json!([material]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    d
}

/// The largest difference, in levels, between the sphere `image` and
/// `m` shaded on the CPU, over the pixels well inside its outline (the
/// tessellated outline and its normals differ from a sphere's at the
/// rim).
fn worst(
    image: &image::RgbaImage,
    m: &MetallicRoughness,
    lights: &[Light],
    ambient: &Ambient,
) -> u8 {
    let eye = view().eye;
    let mut worst = 0;
    for j in 0..W {
        for i in 0..W {
            let x = (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0;
            let y = 1.0 - (j as f32 + 0.5) / (W as f32 / 2.0);
            let r2 = x * x + y * y;
            if r2 > 0.8 * 0.8 {
                continue;
            }
            let n = Vec3::new(x, y, (1.0 - r2).sqrt());
            let want = shade_pbr(n, n, eye, lights, m, ambient);
            let got = image.get_pixel(i, j).0;
            for k in 0..3 {
                worst = worst.max(got[k].abs_diff(encode(want[k])));
            }
        }
    }
    worst
}

#[test]
fn a_clearcoat_layers_a_white_lobe_over_the_material_by_its_fresnel() {
    let doc = sphere_doc(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.7},
        "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.3}}
    }));
    let mut d = doc.clone();
    d["extensionsUsed"] = json!(["KHR_materials_clearcoat"]);
    let model = load(&write("clearcoat.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "supported: {:?}", model.warnings);
    let mut v = view();
    let lights = vec![Light::Directional {
        toward: Vec3::new(0.4, 0.5, 0.8).normalize(),
        color: Vec3::splat(1.0),
    }];
    let ambient = Ambient::Constant(Vec3::splat(0.25));
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-clearcoat", &image);
    let mut m = MetallicRoughness::new(Vec3::new(0.2, 0.4, 0.8), 0.0, 0.7);
    m.clearcoat = Some(Clearcoat {
        factor: 1.0,
        roughness: 0.3,
        f0: 0.04,
    });
    let off = worst(&image, &m, &lights, &ambient);
    assert!(off <= 3, "clearcoat: {off} levels from the CPU");
    // Without the layer the CPU is far off: the test sees the coat.
    let bare = MetallicRoughness {
        clearcoat: None,
        ..m
    };
    assert!(worst(&image, &bare, &lights, &ambient) > 20);
}

#[test]
fn a_white_clearcoated_material_in_a_white_furnace_returns_it() {
    let c = 0.5;
    let model = load(&write(
        "clearcoat-furnace.gltf",
        &sphere_doc(json!({
            "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.5}}
        })),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let env = lanterna_passes::ibl::Environment::from_fn(64, 32, move |_| Vec3::splat(c));
    let mut v = view().with_environment(env);
    v.lights.clear();
    let image = draw_model(&model, &v);
    let want = encode(c);
    for j in 0..W {
        for i in 0..W {
            let x = (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0;
            let y = 1.0 - (j as f32 + 0.5) / (W as f32 / 2.0);
            if x * x + y * y < 0.9 * 0.9 {
                let got = image.get_pixel(i, j).0;
                assert!(
                    (0..3).all(|k| got[k].abs_diff(want) <= 2),
                    "({i}, {j}): {got:?} against {want}"
                );
            }
        }
    }
}

#[test]
fn clearcoat_factors_outside_zero_to_one_are_refused_and_its_textures_warned() {
    let bad = sphere_doc(json!({
        "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.5}}
    }));
    let e = load(&write("clearcoat-bad.gltf", &bad))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials[0].extensions.KHR_materials_clearcoat.clearcoatFactor is 1.5"),
        "{e}"
    );
    let textured = sphere_doc(json!({
        "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatTexture": {"index": 0}}}
    }));
    let mut textured = textured;
    textured["textures"] = json!([{"source": 0}]);
    let mut png = Vec::new();
    image::RgbaImage::new(1, 1)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    textured["images"] = json!([{"uri": format!(
        "data:image/png;base64,{}",
        lanterna_scene::gltf_model::base64(&png)
    )}]);
    let model =
        load(&write("clearcoat-textured.gltf", &textured)).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.contains("KHR_materials_clearcoat textures (1 material)")),
        "{:?}",
        model.warnings
    );
}

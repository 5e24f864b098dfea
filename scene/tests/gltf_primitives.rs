//! Points and lines as the Khronos glTF Sample Renderer draws them: one
//! pixel wide, and without normals unlit (base colour plus emission, since
//! there is no surface to light); with normals they are lit like triangles.

use lanterna::glam::Vec3;
use lanterna_scene::gltf_model::load;
use serde_json::{json, Value};

use crate::gltf_features::{doc, draw_model, encode, le, write, W};
use crate::support::view;

/// Pixel column or row `k`'s centre in the support view's [-1, 1] square.
fn centre(k: u32) -> f32 {
    (k as f32 + 0.5) / (W as f32 / 2.0) - 1.0
}

/// A primitive of `mode` over `positions` (and `normals` when given), with
/// a base colour of (0.8, 0.5, 0.3) and an emission of (0.1, 0.05, 0).
fn primitive_doc(mode: u32, positions: &[[f32; 3]], normals: Option<&[[f32; 3]]>) -> Value {
    let mut bin = le(&positions.concat(), |f: f32| f.to_le_bytes().to_vec());
    let p_len = bin.len();
    let mut views = vec![(0, p_len)];
    let mut attributes = json!({"POSITION": 0});
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(Vec3::from(*p)), hi.max(Vec3::from(*p))),
    );
    let mut accessors = vec![
        json!({"bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()}),
    ];
    if let Some(n) = normals {
        bin.extend(le(&n.concat(), |f: f32| f.to_le_bytes().to_vec()));
        views.push((p_len, bin.len() - p_len));
        attributes["NORMAL"] = json!(1);
        accessors.push(
            json!({"bufferView": 1, "componentType": 5126, "count": n.len(), "type": "VEC3"}),
        );
    }
    let mut d = doc(&bin, &views);
    d["accessors"] = json!(accessors);
    d["meshes"] =
        json!([{"primitives": [{"attributes": attributes, "mode": mode, "material": 0}]}]);
    d["materials"] = json!([{
        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.5, 0.3, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        "emissiveFactor": [0.1, 0.05, 0.0]
    }]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    d
}

fn drawn(name: &str, d: &Value) -> image::RgbaImage {
    let model = load(&write(name, d)).unwrap_or_else(|e| panic!("{e}"));
    let mut v = view();
    // Light from the side: a lit primitive facing +Z differs from its
    // unlit colour.
    v.lights = vec![lanterna_passes::lighting::Light::Directional {
        toward: Vec3::new(0.8, 0.0, 0.6),
        color: Vec3::splat(0.5),
    }];
    draw_model(&model, &v)
}

fn unlit() -> [u8; 3] {
    [encode(0.9), encode(0.55), encode(0.3)]
}

#[test]
fn points_without_normals_are_one_pixel_of_base_colour_and_emission() {
    let at = [(4u32, 5u32), (20, 9), (27, 30)];
    let positions: Vec<[f32; 3]> = at
        .iter()
        .map(|&(i, j)| [centre(i), -centre(j), 0.0])
        .collect();
    let image = drawn("points.gltf", &primitive_doc(0, &positions, None));
    for &(i, j) in &at {
        let got = image.get_pixel(i, j).0;
        assert!(
            (0..3).all(|k| got[k].abs_diff(unlit()[k]) <= 1),
            "point at ({i}, {j}): {got:?}, want {:?}",
            unlit()
        );
    }
    // One pixel each: nothing else is drawn.
    let lit = image.pixels().filter(|p| p.0[..3] != [0, 0, 0]).count();
    assert_eq!(lit, at.len());
}

#[test]
fn lines_without_normals_are_unlit_and_with_normals_are_lit() {
    // A horizontal line through row 10's pixels, across the image.
    let y = -centre(10) + 0.01;
    let line = [[-0.95, y, 0.0], [0.95, y, 0.0]];
    let image = drawn("lines.gltf", &primitive_doc(1, &line, None));
    let row: Vec<[u8; 4]> = (0..W).map(|i| image.get_pixel(i, 10).0).collect();
    let exact = row
        .iter()
        .filter(|p| (0..3).all(|k| p[k].abs_diff(unlit()[k]) <= 1))
        .count();
    assert!(exact >= W as usize - 4, "row 10: {row:?}");
    // One pixel wide: the rows beside it are empty.
    for j in [8, 12] {
        assert!((0..W).all(|i| image.get_pixel(i, j).0[..3] == [0, 0, 0]));
    }
    // The same line with normals facing +Z is lit by the side light: it
    // is the lit colour, not the unlit one.
    let normals = [[0.0, 0.0, 1.0]; 2];
    let lit = drawn(
        "lines-normals.gltf",
        &primitive_doc(1, &line, Some(&normals)),
    );
    let p = lit.get_pixel(W / 2, 10).0;
    assert!(
        p[..3] != [0, 0, 0] && (0..3).any(|k| p[k].abs_diff(unlit()[k]) > 8),
        "{p:?}"
    );
}

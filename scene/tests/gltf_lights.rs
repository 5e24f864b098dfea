//! KHR_lights_punctual: a white rough quad lit by each kind of light the
//! extension defines, every pixel checked against the CPU evaluation of
//! the metallic–roughness equation with the light the extension's text
//! describes; the viewer's use of the file's lights; the extension's
//! number ranges; and lights moved by animation.

use std::f32::consts::PI;

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_equations::{shade_pbr, PbrSurface};
use lanterna_passes::lighting::{Ambient, Light, MAX_LIGHTS};
use lanterna_scene::gltf_model::{load, load_with, LoadOptions};
use lanterna_scene::view::{builtin_sky, key_light, View};
use serde_json::{json, Value};

use crate::gltf_features::{draw_model, encode, quad_doc, write, W};
use crate::support::view;

const EXT: &str = "KHR_lights_punctual";

/// The white rough non-metal quad of [`quad_doc`] (node 0) with `lights`
/// declared and one node per `(light, node fields)` pair.
fn lit_quad(lights: Value, nodes: &[(usize, Value)]) -> Value {
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}),
    );
    d["extensionsUsed"] = json!([EXT]);
    d["extensions"] = json!({ EXT: { "lights": lights } });
    let mut scene = vec![json!(0)];
    for (k, (light, fields)) in nodes.iter().enumerate() {
        let mut node = fields.clone();
        node["extensions"] = json!({ EXT: { "light": light } });
        d["nodes"].as_array_mut().unwrap().push(node);
        scene.push(json!(k + 1));
    }
    d["scenes"] = json!([{ "nodes": scene }]);
    d
}

/// Renders `doc` by its own lights alone (no ambient) and checks every
/// pixel against [`shade_pbr`] under `expected`; returns the image.
fn check_lit(name: &str, doc: &Value, expected: &[Light]) -> image::RgbaImage {
    let model = load(&write(name, doc)).unwrap_or_else(|e| panic!("{e}"));
    let mut v = view();
    v.lights = model.lights.clone();
    let image = draw_model(&model, &v);
    let white = PbrSurface::new(Vec3::ONE, 0.0, 1.0);
    let mut worst = (0u8, 0, 0);
    for j in 0..W {
        for i in 0..W {
            // The support view's orthographic camera: x, y in [-1, 1].
            let x = Vec3::new(
                (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0,
                1.0 - (j as f32 + 0.5) / (W as f32 / 2.0),
                0.0,
            );
            let want = shade_pbr(
                x,
                Vec3::Z,
                v.eye,
                expected,
                &white,
                &Ambient::Constant(Vec3::ZERO),
            );
            let got = image.get_pixel(i, j).0;
            for k in 0..3 {
                let d = got[k].abs_diff(encode(want[k]));
                if d > worst.0 {
                    worst = (d, i, j);
                }
            }
        }
    }
    assert!(
        worst.0 <= 2,
        "{name}: pixel ({}, {}) is off by {} levels from the CPU",
        worst.1,
        worst.2,
        worst.0
    );
    image
}

#[test]
fn a_directional_light_shines_along_its_nodes_minus_z_with_intensity_over_pi() {
    // Turned 60 degrees about +X: it shines along (0, sin 60, -cos 60).
    let t = 60f32.to_radians();
    let doc = lit_quad(
        json!([{"type": "directional", "color": [1.0, 0.5, 0.25], "intensity": 2.0}]),
        &[(
            0,
            json!({"rotation": [(t / 2.0).sin(), 0.0, 0.0, (t / 2.0).cos()], "scale": [3.0, 3.0, 3.0]}),
        )],
    );
    let expected = Light::Directional {
        toward: Vec3::new(0.0, -t.sin(), t.cos()),
        color: Vec3::new(1.0, 0.5, 0.25) * 2.0 / PI,
    };
    let image = check_lit("directional.gltf", &doc, &[expected]);
    // Lit, not black: cos 60 of 2/pi of white is well above zero.
    assert!(image.get_pixel(W / 2, W / 2).0[0] > 100);
}

#[test]
fn point_lights_fall_off_as_the_inverse_square_and_end_at_their_range() {
    let doc = lit_quad(
        json!([
            {"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 1.5},
            {"type": "point", "color": [0.2, 1.0, 0.2], "intensity": 0.4, "range": 0.6}
        ]),
        &[
            (0, json!({"translation": [0.4, -0.3, 1.0]})),
            (1, json!({"translation": [-0.5, 0.5, 0.3]})),
        ],
    );
    let expected = [
        Light::Point {
            position: Vec3::new(0.4, -0.3, 1.0),
            color: Vec3::splat(1.5 / PI),
            range: f32::MAX,
        },
        Light::Point {
            position: Vec3::new(-0.5, 0.5, 0.3),
            color: Vec3::new(0.2, 1.0, 0.2) * 0.4 / PI,
            range: 0.6,
        },
    ];
    let image = check_lit("point.gltf", &doc, &expected);
    // Beyond the second light's range its green is gone: the corner far
    // from both is lit by the first (white) light alone.
    let far = image.get_pixel(0, W - 1).0;
    assert!(far[0] > 0 && far[0] == far[1], "{far:?}");
}

#[test]
fn spot_lights_light_inside_their_cone_and_nothing_outside() {
    let doc = lit_quad(
        json!([{"type": "spot", "color": [1.0, 1.0, 1.0], "intensity": 4.0,
                "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]),
        &[(0, json!({"translation": [0.0, 0.0, 1.0]}))],
    );
    let expected = Light::Spot {
        position: Vec3::new(0.0, 0.0, 1.0),
        direction: -Vec3::Z,
        color: Vec3::splat(4.0 / PI),
        range: f32::MAX,
        cos_inner: 0.2f32.cos(),
        cos_outer: 0.5f32.cos(),
    };
    let image = check_lit("spot.gltf", &doc, &[expected]);
    // tan 0.5 = 0.55: the centre is lit, the corners (1.41 away) are black.
    assert!(image.get_pixel(W / 2, W / 2).0[0] > 200);
    assert_eq!(image.get_pixel(0, 0).0[..3], [0, 0, 0]);
}

#[test]
fn the_viewer_draws_the_files_lights_instead_of_its_key_light_and_keeps_them_under_an_environment()
{
    let doc = lit_quad(
        json!([{"type": "point", "intensity": 2.0}]),
        &[(0, json!({"translation": [0.0, 0.0, 2.0]}))],
    );
    let model = load(&write("viewer-lights.gltf", &doc)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.lights.len(), 1);
    let framed = View::framing(&model, 64, 64);
    assert_eq!(framed.lights, model.lights);
    let under_sky = framed.with_environment(builtin_sky());
    assert_eq!(under_sky.lights, model.lights);
    // A file without lights: the key light, which the environment replaces.
    let plain = quad_doc(0.0, json!({}));
    let model = load(&write("no-lights.gltf", &plain)).unwrap_or_else(|e| panic!("{e}"));
    let framed = View::framing(&model, 64, 64);
    assert_eq!(framed.lights, vec![key_light()]);
    assert!(framed.with_environment(builtin_sky()).lights.is_empty());
}

#[test]
fn lights_past_the_limit_are_named_in_a_warning_and_the_first_ones_drawn() {
    let n = MAX_LIGHTS + 3;
    let lights: Vec<Value> = (0..n)
        .map(|k| json!({"type": "point", "intensity": k as f32 + 1.0}))
        .collect();
    let nodes: Vec<(usize, Value)> = (0..n)
        .map(|k| (k, json!({"translation": [0.0, 0.0, 1.0]})))
        .collect();
    let doc = lit_quad(json!(lights), &nodes);
    let model = load(&write("many-lights.gltf", &doc)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.lights.len(), MAX_LIGHTS);
    assert!(
        matches!(model.lights[0], Light::Point { color, .. } if (color.x - 1.0 / PI).abs() < 1e-6)
    );
    let warning = model
        .warnings
        .iter()
        .find(|w| w.contains(EXT))
        .unwrap_or_else(|| panic!("no warning: {:?}", model.warnings));
    assert!(
        warning.contains(&format!("{n} KHR_lights_punctual lights"))
            && warning.contains(&format!("first {MAX_LIGHTS}")),
        "{warning}"
    );
    // Supported, so not warned about as ignored.
    assert!(!model.warnings.iter().any(|w| w.contains("ignored")));
}

#[test]
fn punctual_light_numbers_outside_the_extensions_ranges_are_refused_naming_the_light() {
    let cases = [
        (json!({"type": "point", "intensity": -1.0}), ".intensity"),
        (json!({"type": "point", "intensity": 1e39}), ".intensity"),
        (json!({"type": "point", "color": [2.0, 0.0, 0.0]}), ".color"),
        (json!({"type": "point", "color": [1.0, 0.0]}), ".color"),
        (json!({"type": "point", "range": 0.0}), ".range"),
        (
            json!({"type": "spot", "spot": {"innerConeAngle": 0.6, "outerConeAngle": 0.5}}),
            ".spot.innerConeAngle",
        ),
        (
            json!({"type": "spot", "spot": {"outerConeAngle": 2.0}}),
            ".spot.outerConeAngle",
        ),
        (
            json!({"type": "spot", "spot": {"outerConeAngle": "wide"}}),
            ".spot.outerConeAngle",
        ),
    ];
    for (k, (light, field)) in cases.into_iter().enumerate() {
        let doc = lit_quad(
            json!([{"type": "point"}, light]),
            &[(1, json!({"translation": [0.0, 0.0, 1.0]}))],
        );
        let name = format!("bad-light-{k}.gltf");
        let err = load(&write(&name, &doc)).expect_err(&name).to_string();
        assert!(
            err.contains(&name) && err.contains(&format!("{EXT}.lights[1]{field}")),
            "{err}"
        );
    }
}

#[test]
fn an_animated_light_node_carries_its_light_to_the_time_posed() {
    use lanterna_scene::gltf_model::base64;
    let mut doc = lit_quad(
        json!([{"type": "point", "intensity": 1.0}]),
        &[(0, json!({"translation": [0.0, 0.0, 1.0]}))],
    );
    // Node 1 (the light) moves from x = 0 to x = 2 over one second.
    let mut bin: Vec<u8> = [0.0f32, 1.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    bin.extend(
        [0.0f32, 0.0, 1.0, 2.0, 0.0, 1.0]
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    let at = doc["buffers"].as_array().unwrap().len();
    doc["buffers"].as_array_mut().unwrap().push(json!({
        "byteLength": bin.len(),
        "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))
    }));
    let views = doc["bufferViews"].as_array().unwrap().len();
    doc["bufferViews"].as_array_mut().unwrap().extend([
        json!({"buffer": at, "byteOffset": 0, "byteLength": 8}),
        json!({"buffer": at, "byteOffset": 8, "byteLength": 24}),
    ]);
    let accessors = doc["accessors"].as_array().unwrap().len();
    doc["accessors"].as_array_mut().unwrap().extend([
        json!({"bufferView": views, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]}),
        json!({"bufferView": views + 1, "componentType": 5126, "count": 2, "type": "VEC3"}),
    ]);
    doc["animations"] = json!([{
        "samplers": [{"input": accessors, "output": accessors + 1}],
        "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]
    }]);
    let path = write("moving-light.gltf", &doc);
    let at_time = |time| {
        let model = load_with(
            &path,
            LoadOptions {
                time: Some(time),
                ..LoadOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        match model.lights[..] {
            [Light::Point { position, .. }] => position,
            ref other => panic!("{other:?}"),
        }
    };
    assert!((at_time(0.5) - Vec3::new(1.0, 0.0, 1.0)).length() < 1e-5);
    assert!((at_time(1.0) - Vec3::new(2.0, 0.0, 1.0)).length() < 1e-5);
}

#[test]
fn a_node_naming_a_light_the_file_does_not_have_is_refused_not_a_panic() {
    for (k, lights) in [json!([{"type": "point"}]), Value::Null]
        .into_iter()
        .enumerate()
    {
        let mut doc = lit_quad(json!([{"type": "point"}]), &[(5, json!({}))]);
        if lights.is_null() {
            doc["extensions"] = json!({});
        }
        let name = format!("dangling-light-{k}.gltf");
        let e = load(&write(&name, &doc)).expect_err(&name).to_string();
        assert!(e.contains(&name), "{e}");
    }
    // A light of a type the extension does not define.
    let doc = lit_quad(json!([{"type": "area"}]), &[(0, json!({}))]);
    let e = load(&write("area-light.gltf", &doc))
        .expect_err("area")
        .to_string();
    assert!(e.contains("area-light.gltf"), "{e}");
}

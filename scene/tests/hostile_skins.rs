//! Issue 19's cases in a glTF's animations and skins, each file written by
//! the test (with hostile_data.rs's triangle): animation outputs of the
//! wrong count and zero rotations, skins with too few or wrongly typed
//! inverse binds, broken weights, and joints outside the drawn scene.

use lanterna_scene::gltf_model::{load_with, LoadOptions};
use serde_json::{json, Value};

use crate::hostile_data::{floats, push, refused, refused_with, triangle, write};

/// The triangle animated: key times (accessor 1) and outputs (accessor 2)
/// along `path`.
fn animated(times: &[f32], outputs: &[f32], ty: &str, path: &str, interpolation: &str) -> Value {
    let mut extra = floats(times);
    extra.extend(floats(outputs));
    let per = match ty {
        "VEC4" => 4,
        _ => 3,
    };
    triangle(&extra, |d| {
        let t = times.len() * 4;
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": t}),
        );
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36 + t, "byteLength": outputs.len() * 4}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5126, "count": times.len(), "type": "SCALAR"}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 2, "componentType": 5126, "count": outputs.len() / per, "type": ty}),
        );
        d["animations"] = json!([{"samplers": [{"input": 1, "output": 2, "interpolation": interpolation}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": path}}]}]);
    })
}

#[test]
fn animation_outputs_of_the_wrong_count_and_zero_rotations_are_refused() {
    let options = LoadOptions {
        time: Some(0.5),
        ..LoadOptions::default()
    };
    let ok = animated(
        &[0.0, 1.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        "VEC3",
        "translation",
        "LINEAR",
    );
    let m = load_with(&write("moves.gltf", &ok), options.clone()).unwrap();
    assert!((m.primitives[0].vertices[0].position[0] - 0.5).abs() < 1e-5);
    let short = animated(
        &[0.0, 1.0, 2.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        "VEC3",
        "translation",
        "LINEAR",
    );
    let e = refused_with("short-outputs.gltf", &short, options.clone());
    assert!(e.contains("animations[0].samplers[0]"), "{e}");
    assert!(e.contains("3 key times need 3 output values for Linear interpolation, but the output accessor has 2"), "{e}");
    let cubic = animated(
        &[0.0, 1.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        "VEC3",
        "translation",
        "CUBICSPLINE",
    );
    let e = refused_with("cubic-outputs.gltf", &cubic, options.clone());
    assert!(e.contains("need 6 output values for CubicSpline"), "{e}");
    let zero = animated(
        &[0.0, 1.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        "VEC4",
        "rotation",
        "LINEAR",
    );
    let e = refused_with("zero-rotation.gltf", &zero, options);
    assert!(
        e.contains("rotation output 1 is [0.0, 0.0, 0.0, 0.0]"),
        "{e}"
    );
}

/// The triangle skinned to `joints` joint nodes with `inverse` inverse
/// bind matrices and the given weights per vertex.
fn skinned(joints: usize, inverse: usize, weights: [[f32; 4]; 3]) -> Value {
    let mut extra: Vec<u8> = Vec::new();
    for _ in 0..3 {
        extra.extend([0u8, 0, 0, 0]); // JOINTS_0 (u8)
    }
    for w in weights {
        extra.extend(floats(&w));
    }
    let identity = [
        1.0f32, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    for _ in 0..inverse {
        extra.extend(floats(&identity));
    }
    triangle(&extra, |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": 12}),
        );
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 48, "byteLength": 48}),
        );
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 96, "byteLength": (64 * inverse).max(64)}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 3, "componentType": 5126, "count": inverse, "type": "MAT4"}),
        );
        let attributes = &mut d["meshes"][0]["primitives"][0]["attributes"];
        attributes["JOINTS_0"] = json!(1);
        attributes["WEIGHTS_0"] = json!(2);
        d["nodes"] = json!([{"mesh": 0, "skin": 0}]);
        let mut roots = vec![json!(0)];
        for k in 0..joints {
            push(d, "nodes", json!({"name": format!("joint{k}")}));
            roots.push(json!(k + 1));
        }
        d["scenes"][0]["nodes"] = json!(roots);
        d["skins"] =
            json!([{"joints": (1..=joints).collect::<Vec<_>>(), "inverseBindMatrices": 3}]);
    })
}

#[test]
fn broken_skins_are_refused() {
    let one = [[1.0, 0.0, 0.0, 0.0]; 3];
    // The last file's buffer must hold the inverse binds' view even when
    // they are fewer; 64 bytes are always there.
    load_with(
        &write("skin.gltf", &skinned(2, 2, one)),
        LoadOptions::default(),
    )
    .unwrap();
    // A joint outside the drawn scene still moves the mesh (its own
    // hierarchy's transform, not identity).
    let mut outside = skinned(1, 1, one);
    outside["scenes"][0]["nodes"] = json!([0]);
    outside["nodes"][1]["translation"] = json!([2.0, 0.0, 0.0]);
    let m = load_with(
        &write("outside-joint.gltf", &outside),
        LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(m.primitives[0].vertices[1].position, [3.0, 0.0, 0.0]);
    // Inverse bind matrices must be MAT4 floats (a proptest find: read as
    // MAT4 from a VEC4 of bytes, the gltf crate's reader asserted).
    let mut wrong = skinned(1, 1, one);
    wrong["skins"][0]["inverseBindMatrices"] = json!(1);
    let e = refused("bind-kind.gltf", &wrong);
    assert!(e.contains("skins[0].inverseBindMatrices"), "{e}");
    let e = refused("few-binds.gltf", &skinned(2, 1, one));
    assert!(
        e.contains("skins[0] has 2 joints but 1 inverse bind matrices"),
        "{e}"
    );
    let mut nan = one;
    nan[1][0] = f32::NAN;
    let e = refused("nan-weight.gltf", &skinned(1, 1, nan));
    assert!(e.contains("WEIGHTS_0 element 1 is [NaN"), "{e}");
    let mut zero = one;
    zero[2] = [0.0; 4];
    let e = refused("zero-weights.gltf", &skinned(1, 1, zero));
    assert!(e.contains("WEIGHTS_0 element 2"), "{e}");
    assert!(e.contains("not all 0"), "{e}");
}

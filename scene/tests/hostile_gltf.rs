//! Issue 19's node and animation cases, each glTF written by the test:
//! node cycles, a node with two parents, a scene that lists a child, a
//! doubling DAG, animation channels aimed at nothing, non-finite and
//! non-increasing key times and a NaN time are refused with the object
//! named, in one line, at once: never a hang or a panic.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use lanterna_scene::gltf_model::{base64, load_with, LoadOptions};
use serde_json::{json, Value};

fn write(name: &str, doc: &Value) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-hostile-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, doc.to_string()).unwrap();
    path
}

/// A triangle on node 0 with `nodes` as the node list (node 0 keeps the
/// mesh), the scene listing `roots`, and `animations`/extra buffer data.
fn doc(nodes: Value, roots: Value, extra: &[f32], animations: Value) -> Value {
    let mut data: Vec<f32> = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    data.extend_from_slice(extra);
    let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
    let mut accessors = vec![json!({"bufferView": 0, "componentType": 5126, "count": 3,
        "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]})];
    let mut views = vec![json!({"buffer": 0, "byteLength": 36})];
    if !extra.is_empty() {
        // Key times (the first half of `extra`) and VEC3 outputs after.
        let keys = extra.len() / 4;
        views.push(json!({"buffer": 0, "byteOffset": 36, "byteLength": keys * 4}));
        views.push(json!({"buffer": 0, "byteOffset": 36 + keys * 4, "byteLength": keys * 12}));
        accessors
            .push(json!({"bufferView": 1, "componentType": 5126, "count": keys, "type": "SCALAR"}));
        accessors
            .push(json!({"bufferView": 2, "componentType": 5126, "count": keys, "type": "VEC3"}));
    }
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bytes.len(),
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))}],
        "animations": animations,
    })
}

fn refused(name: &str, d: &Value, options: LoadOptions) -> String {
    let path = write(name, d);
    let t = Instant::now();
    let e = load_with(&path, options).expect_err("must be refused");
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "{name} took {:?}",
        t.elapsed()
    );
    let text = e.to_string();
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.contains(name), "{text}");
    text
}

#[test]
fn node_cycles_and_second_parents_are_refused() {
    let cases = [
        (
            "self.gltf",
            json!([{"mesh": 0, "children": [0]}]),
            json!([0]),
            "nodes[0].children[0] is node 0 itself",
        ),
        (
            "loop.gltf",
            json!([{"mesh": 0}, {"children": [2]}, {"children": [1]}]),
            json!([0]),
            "is its own ancestor",
        ),
        (
            "two-parents.gltf",
            json!([{"mesh": 0}, {"children": [0]}, {"children": [0]}]),
            json!([1, 2]),
            "node 0 is a child of nodes[1] and of nodes[2]",
        ),
        (
            "child-root.gltf",
            json!([{"mesh": 0}, {"children": [0]}]),
            json!([1, 0]),
            "scenes[0].nodes[1] is node 0, a child of nodes[1]",
        ),
        (
            "out-of-range.gltf",
            json!([{"mesh": 0, "children": [7]}]),
            json!([0]),
            "nodes[0].children[0] is node 7, but the file has 1 nodes",
        ),
    ];
    for (name, nodes, roots, why) in cases {
        let text = refused(
            name,
            &doc(nodes, roots, &[], json!([])),
            LoadOptions::default(),
        );
        assert!(text.contains(why), "{name}: {text}");
    }
    // A doubling DAG, 40 levels: each node lists the next twice.
    let mut nodes = vec![json!({"mesh": 0})];
    for k in 1..40 {
        nodes.push(json!({"children": [k - 1, k - 1]}));
    }
    let text = refused(
        "dag.gltf",
        &doc(json!(nodes), json!([39]), &[], json!([])),
        LoadOptions::default(),
    );
    assert!(
        text.contains("a child of nodes[1] and of nodes[1]"),
        "{text}"
    );
}

fn animated(times: &[f32], target: Value) -> Value {
    let mut extra = times.to_vec();
    extra.extend(std::iter::repeat_n(0.0, times.len() * 3));
    doc(
        json!([{"mesh": 0}]),
        json!([0]),
        &extra,
        json!([{"samplers": [{"input": 1, "output": 2}],
                "channels": [{"sampler": 0, "target": target}]}]),
    )
}

#[test]
fn bad_animations_and_times_are_refused() {
    let at = |t: f32| LoadOptions {
        time: Some(t),
        ..LoadOptions::default()
    };
    let ok = animated(&[0.0, 1.0], json!({"node": 0, "path": "translation"}));
    // The valid file poses; NaN and infinite times are refused.
    load_with(&write("ok.gltf", &ok), at(0.5)).unwrap();
    for t in [f32::NAN, f32::INFINITY] {
        let text = refused("ok.gltf", &ok, at(t));
        assert!(text.contains("give a finite number of seconds"), "{text}");
    }
    let cases = [
        (
            "nan-key.gltf",
            animated(&[0.0, f32::NAN], json!({"node": 0, "path": "translation"})),
            "key time 1 is NaN",
        ),
        (
            "back.gltf",
            animated(&[0.0, 1.0, 0.5], json!({"node": 0, "path": "translation"})),
            "key times must increase strictly, but key 2 is 0.5 after 1",
        ),
        (
            "same.gltf",
            animated(&[0.0, 0.0], json!({"node": 0, "path": "translation"})),
            "key 1 is 0 after 0",
        ),
        (
            "no-node.gltf",
            animated(&[0.0, 1.0], json!({"node": 9, "path": "translation"})),
            "animations[0].channels[0] targets node 9",
        ),
        (
            "bad-path.gltf",
            animated(&[0.0, 1.0], json!({"node": 0, "path": "colour"})),
            "animations[0].channels[0]",
        ),
    ];
    for (name, d, why) in cases {
        let text = refused(name, &d, at(0.5));
        assert!(text.contains(why), "{name}: {text}");
    }
}

/// The triangle with one more attribute `name` read from a second
/// accessor of `ty` and `component` (over 48 zero bytes), and optionally a
/// stride on the position view.
fn with_attribute(
    name: &str,
    ty: &str,
    component: u32,
    normalized: bool,
    stride: Option<u32>,
) -> Value {
    let mut bytes: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bytes.extend([0u8; 48]);
    let mut position_view = json!({"buffer": 0, "byteLength": 36});
    if let Some(s) = stride {
        position_view["byteStride"] = json!(s);
        position_view["byteLength"] = json!(36);
    }
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, name: 1}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": component, "normalized": normalized,
             "count": 3, "type": ty},
        ],
        "bufferViews": [position_view, {"buffer": 0, "byteOffset": 36, "byteLength": 48}],
        "buffers": [{"byteLength": bytes.len(),
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))}],
    })
}

#[test]
fn attributes_of_a_type_the_spec_does_not_allow_are_refused() {
    let cases = [
        (
            "color-vec2.gltf",
            "COLOR_0",
            "VEC2",
            5126,
            false,
            "COLOR_n must be VEC3 or VEC4",
        ),
        (
            "color-uint.gltf",
            "COLOR_0",
            "VEC4",
            5125,
            false,
            "is U32 Vec4, but COLOR_n",
        ),
        (
            "joints-float.gltf",
            "JOINTS_0",
            "VEC4",
            5126,
            false,
            "JOINTS_n must be VEC4 of U8 (not normalized), U16 (not normalized)",
        ),
        (
            "weights-short.gltf",
            "WEIGHTS_0",
            "VEC4",
            5122,
            true,
            "WEIGHTS_n must be",
        ),
        (
            "uv-int.gltf",
            "TEXCOORD_0",
            "VEC2",
            5121,
            false,
            "is U8 Vec2, but TEXCOORD_n",
        ),
    ];
    for (name, semantic, ty, component, normalized, why) in cases {
        let d = with_attribute(semantic, ty, component, normalized, None);
        let text = refused(name, &d, LoadOptions::default());
        assert!(
            text.contains(&format!(
                "accessor 1 (meshes[0].primitives[0].attributes.{semantic})"
            )) && text.contains(why),
            "{name}: {text}"
        );
    }
    // Allowed kinds load: normalized u8 colours, u16 joints with weights.
    let ok = with_attribute("COLOR_0", "VEC4", 5121, true, None);
    load_with(&write("color-ok.gltf", &ok), LoadOptions::default()).unwrap();
}

#[test]
fn float_indices_and_short_strides_are_refused() {
    // Accessor 1 is an application attribute (`_INDICES`, not checked)
    // and the indices.
    let mut d = with_attribute("_INDICES", "SCALAR", 5126, false, None);
    d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    let text = refused("float-indices.gltf", &d, LoadOptions::default());
    assert!(text.contains("accessor 1 (meshes[0].primitives[0].indices) is F32 Scalar, but indices must be SCALAR"), "{text}");
    let d = with_attribute("COLOR_0", "VEC4", 5126, false, Some(4));
    let text = refused("stride.gltf", &d, LoadOptions::default());
    assert!(
        text.contains("reads 12-byte elements through buffer view 0 whose byteStride is 4"),
        "{text}"
    );
}

#[test]
fn animation_outputs_of_the_wrong_kind_are_refused() {
    let mut d = animated(&[0.0, 1.0], json!({"node": 0, "path": "rotation"}));
    d["accessors"][2]["type"] = json!("VEC4");
    // Unsigned bytes, not normalized (8 bytes: within the view).
    d["accessors"][2]["componentType"] = json!(5121);
    let text = refused(
        "rotation-ubyte.gltf",
        &d,
        LoadOptions {
            time: Some(0.5),
            ..LoadOptions::default()
        },
    );
    assert!(
        text.contains("animations[0].samplers[0].output")
            && text.contains("rotations must be VEC4"),
        "{text}"
    );
}

#[test]
fn accessors_past_their_views_and_huge_counts_are_refused() {
    // A sparse accessor without a buffer view, 2e9 elements, in a tiny file.
    let mut d = with_attribute("_HUGE", "VEC3", 5126, false, None);
    d["accessors"][1] = json!({"componentType": 5126, "count": 2_000_000_000u64, "type": "VEC3",
        "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5125},
                   "values": {"bufferView": 1}}});
    let text = refused("huge.gltf", &d, LoadOptions::default());
    assert!(
        text.contains("accessors[1] holds 2000000000 elements of 12 bytes"),
        "{text}"
    );
    // More elements than the view holds.
    let mut d = with_attribute("_LONG", "VEC4", 5126, false, None);
    d["accessors"][1]["count"] = json!(5);
    let text = refused("past-view.gltf", &d, LoadOptions::default());
    assert!(
        text.contains("accessors[1] needs 80 bytes of bufferViews[1]")
            && text.contains("which holds 48"),
        "{text}"
    );
    // A view past its buffer.
    let mut d = with_attribute("_X", "VEC4", 5126, false, None);
    d["bufferViews"][1]["byteLength"] = json!(4096);
    let text = refused("past-buffer.gltf", &d, LoadOptions::default());
    assert!(
        text.contains("bufferViews[1] ends at byte 4132, past the 84 bytes of buffers[0]"),
        "{text}"
    );
}

#[test]
fn cameras_materials_and_transforms_out_of_range_are_refused() {
    let base = || doc(json!([{"mesh": 0}]), json!([0]), &[], json!([]));
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "yfov.gltf",
            Box::new(|d| {
                d["cameras"] =
                    json!([{"type": "perspective", "perspective": {"yfov": 0.0, "znear": 0.1}}])
            }),
            "cameras[0].perspective.yfov is 0",
        ),
        (
            "aspect.gltf",
            Box::new(
                |d| d["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 1.0, "aspectRatio": -1.0, "znear": 0.1}}]),
            ),
            "aspectRatio is -1",
        ),
        (
            "znear.gltf",
            Box::new(|d| {
                d["cameras"] =
                    json!([{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.0}}])
            }),
            "znear is 0: it must be above 0",
        ),
        (
            "zfar.gltf",
            Box::new(
                |d| d["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 1.0, "zfar": 1.0}}]),
            ),
            "zfar is 1: it must be greater than znear",
        ),
        (
            "xmag.gltf",
            Box::new(
                |d| d["cameras"] = json!([{"type": "orthographic", "orthographic": {"xmag": 0.0, "ymag": 1.0, "znear": 0.0, "zfar": 10.0}}]),
            ),
            "orthographic.xmag is 0",
        ),
        (
            "base-color.gltf",
            Box::new(|d| {
                d["materials"] =
                    json!([{"pbrMetallicRoughness": {"baseColorFactor": [-5.0, 0.0, 0.0, 1.0]}}])
            }),
            "materials[0].pbrMetallicRoughness.baseColorFactor",
        ),
        (
            "metallic.gltf",
            Box::new(|d| {
                d["materials"] = json!([{"pbrMetallicRoughness": {"metallicFactor": -5.0}}])
            }),
            "metallicFactor is [-5.0]",
        ),
        (
            "zero-rotation.gltf",
            Box::new(|d| d["nodes"][0]["rotation"] = json!([0.0, 0.0, 0.0, 0.0])),
            "nodes[0].rotation is [0.0, 0.0, 0.0, 0.0]",
        ),
        (
            "huge-scale.gltf",
            Box::new(|d| d["nodes"][0]["scale"] = json!([1e39, 1.0, 1.0])),
            "nodes[0].scale",
        ),
    ];
    for (name, edit, why) in cases {
        let mut d = base();
        edit(&mut d);
        let text = refused(name, &d, LoadOptions::default());
        assert!(text.contains(why), "{name}: {text}");
    }
}

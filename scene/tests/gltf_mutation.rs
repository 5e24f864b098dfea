//! A valid glTF (a skinned, animated, sparse, indexed triangle with a
//! camera and a material) and the mutations issue 19 asks for, driven by
//! bytes: JSON numbers and indices replaced (negative, huge, out of range,
//! past f32), buffer floats set to NaN, infinite, huge or negative, and
//! nodes made children of others (cycles, second parents). Shared by the
//! property test (gltf_properties.rs) and the `gltf_mutate` fuzz target,
//! which includes this file.

use lanterna_scene::gltf_model::base64;
use serde_json::{json, Value};

fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// The seed model's JSON and buffer.
pub fn seed() -> (Value, Vec<u8>) {
    let mut bin = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]); // 0: positions
    bin.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes())); // 36: indices
    bin.extend([0u8, 0]); // pad to 44
    bin.extend([0u8; 12]); // 44: joints (u8 VEC4)
    bin.extend(floats(&[1.0, 0.0, 0.0, 0.0].repeat(3))); // 56: weights
    bin.extend(floats(&[
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ])); // 104: inverse bind
    bin.extend(floats(&[0.0, 1.0])); // 168: key times
    bin.extend(floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0])); // 176: translations
    bin.extend([2u16, 0].iter().flat_map(|i| i.to_le_bytes())); // 200: sparse index
    bin.extend(floats(&[0.0, 0.5, 0.5])); // 204: sparse value
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"mesh": 0, "skin": 0, "translation": [0.0, 0.0, 0.0]},
            {"children": [], "rotation": [0.0, 0.0, 0.0, 1.0], "scale": [1.0, 1.0, 1.0]},
            {"camera": 0, "translation": [0.0, 0.0, 3.0]}
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0, "aspectRatio": 1.5}}],
        "skins": [{"joints": [1], "inverseBindMatrices": 4}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.5, 0.2, 1.0], "metallicFactor": 0.5, "roughnessFactor": 0.5}, "emissiveFactor": [0.0, 0.0, 0.0], "alphaCutoff": 0.5}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3}, "indices": 1, "material": 0, "mode": 4}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0.5],
             "sparse": {"count": 1, "indices": {"bufferView": 7, "componentType": 5123}, "values": {"bufferView": 8}}},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5126, "count": 1, "type": "MAT4"},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]},
            {"bufferView": 6, "componentType": 5126, "count": 2, "type": "VEC3"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
            {"buffer": 0, "byteOffset": 44, "byteLength": 12},
            {"buffer": 0, "byteOffset": 56, "byteLength": 48},
            {"buffer": 0, "byteOffset": 104, "byteLength": 64},
            {"buffer": 0, "byteOffset": 168, "byteLength": 8},
            {"buffer": 0, "byteOffset": 176, "byteLength": 24},
            {"buffer": 0, "byteOffset": 200, "byteLength": 2},
            {"buffer": 0, "byteOffset": 204, "byteLength": 12}
        ],
        "animations": [{"samplers": [{"input": 5, "output": 6, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
        "buffers": [{"byteLength": bin.len()}]
    });
    (doc, bin)
}

/// Every number in `v`, as a path of keys and indices.
fn numbers(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(at.clone()),
        Value::Object(m) => {
            for (k, x) in m {
                at.push(json!(k));
                numbers(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(json!(i));
                numbers(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn get<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    let mut v = v;
    for p in path {
        v = match p {
            Value::String(k) => v.get_mut(k.as_str())?,
            Value::Number(i) => v.get_mut(i.as_u64()? as usize)?,
            _ => return None,
        };
    }
    Some(v)
}

/// The seed model mutated by `data` (three bytes an operation, 16 at
/// most), as the text of a self-contained `.gltf`.
pub fn mutated(data: &[u8]) -> String {
    let (mut doc, mut bin) = seed();
    let mut paths = Vec::new();
    numbers(&doc, &mut Vec::new(), &mut paths);
    let replacements = [
        json!(-1),
        json!(0),
        json!(1),
        json!(2),
        json!(3),
        json!(7),
        json!(-1e30),
        json!(1e39),
        json!(4294967295u64),
        json!(2_000_000_000u64),
        json!(0.5),
        json!(-0.0),
        // Finite extremes (issue 34): near f32's largest, and subnormal.
        json!(3e38),
        json!(-3e38),
        json!(1e-40),
    ];
    for op in data.chunks(3).take(16) {
        let (a, b, c) = (
            op[0] as usize,
            *op.get(1).unwrap_or(&0) as usize,
            *op.get(2).unwrap_or(&0),
        );
        match a % 4 {
            // A JSON number replaced.
            0 | 1 => {
                if let Some(n) = get(&mut doc, &paths[b % paths.len()]) {
                    *n = replacements[c as usize % replacements.len()].clone();
                }
            }
            // A buffer float set to NaN, infinity, a huge, a negative, a
            // near-largest or a subnormal value.
            2 => {
                let at = (b * 4) % (bin.len() - 3);
                let f = [
                    f32::NAN,
                    f32::INFINITY,
                    -1.0e30,
                    -1.0,
                    0.0,
                    3.0e38,
                    -3.0e38,
                    1.0e30,
                    f32::MIN_POSITIVE / 4.0,
                ][c as usize % 9];
                bin[at..at + 4].copy_from_slice(&f.to_le_bytes());
            }
            // A node made a child of another (cycles, second parents).
            _ => {
                let (parent, child) = (b % 3, c as usize % 4);
                if let Some(children) = doc["nodes"][parent].as_object_mut() {
                    let list = children.entry("children").or_insert(json!([]));
                    if let Some(l) = list.as_array_mut() {
                        l.push(json!(child));
                    }
                }
            }
        }
    }
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64(&bin)
    ));
    doc.to_string()
}

//! Issue 19's cases in what a glTF's buffers hold and what its scene
//! builds, each file written by the test: non-finite vertex data, index
//! counts the mode cannot draw, sparse indices out of order or range,
//! scenes past the instance, vertex and triangle limits, images decoded
//! only when a material uses them, glTF 1.0, broken base64 and extras of
//! any type (animations and skins: hostile_skins.rs). Each is refused in one
//! line naming the file and the object, or loads as the spec allows.

use std::path::PathBuf;

use lanterna_scene::gltf_model::{base64, load_with, LoadOptions};
use lanterna_scene::view::View;
use serde_json::{json, Value};

pub(crate) fn write(name: &str, doc: &Value) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-hostile-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, doc.to_string()).unwrap();
    path
}

pub(crate) fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// A triangle (positions in view 0, accessor 0) plus `extra` bytes after
/// it (views and accessors of the caller's, from byte 36), with the
/// caller's changes applied to the JSON.
pub(crate) fn triangle(extra: &[u8], edit: impl FnOnce(&mut Value)) -> Value {
    let mut bytes = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    bytes.extend_from_slice(extra);
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": bytes.len(),
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))}],
    });
    edit(&mut doc);
    doc
}

pub(crate) fn push(doc: &mut Value, key: &str, item: Value) {
    doc[key]
        .as_array_mut()
        .unwrap_or_else(|| panic!("{key}"))
        .push(item);
}

pub(crate) fn refused_with(name: &str, doc: &Value, options: LoadOptions) -> String {
    let path = write(name, doc);
    let e = load_with(&path, options).expect_err("must be refused");
    let text = e.to_string();
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.contains(name), "{text}");
    text
}

pub(crate) fn refused(name: &str, doc: &Value) -> String {
    refused_with(name, doc, LoadOptions::default())
}

#[test]
fn the_triangle_itself_loads() {
    let m = load_with(
        &write("plain.gltf", &triangle(&[], |_| {})),
        LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(m.primitives[0].vertices.len(), 3);
}

#[test]
fn non_finite_vertex_data_is_refused() {
    for (name, bad) in [("nan-pos.gltf", f32::NAN), ("inf-pos.gltf", f32::INFINITY)] {
        let mut d = triangle(&[], |_| {});
        let mut bytes = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        bytes[16..20].copy_from_slice(&bad.to_le_bytes()); // vertex 1, y
        d["buffers"][0]["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64(&bytes)
        ));
        let e = refused(name, &d);
        assert!(e.contains("meshes[0].primitives[0]"), "{e}");
        assert!(e.contains("POSITION (accessors[0]) element 1"), "{e}");
        assert!(e.contains("must be finite"), "{e}");
    }
    // Finite positions under finite scales that overflow together.
    let d = triangle(&[], |d| {
        d["nodes"] = json!([
            {"children": [1], "scale": [1e30, 1e30, 1e30]},
            {"mesh": 0, "scale": [1e30, 1e30, 1e30]}
        ]);
    });
    let e = refused("overflow.gltf", &d);
    assert!(
        e.contains("vertex 0 is at [NaN") && e.contains("placed by nodes[1]"),
        "{e}"
    );
    // A NaN normal.
    let normals = floats(&[0.0, 0.0, 1.0, 0.0, f32::NAN, 1.0, 0.0, 0.0, 1.0]);
    let d = triangle(&normals, |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": 36}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}),
        );
        d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(1);
    });
    let e = refused("nan-normal.gltf", &d);
    assert!(e.contains("NORMAL (accessors[1]) element 1 is NaN"), "{e}");
}

/// Finite but absurd numbers (issue 34): each drew garbage with exit 0.
#[test]
fn finite_but_absurd_numbers_are_refused_naming_the_object() {
    // One vertex at 3e38: the model vanished into one flat colour.
    let mut bytes = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    bytes[12..16].copy_from_slice(&3e38f32.to_le_bytes());
    let d = triangle(&[], |d| {
        d["buffers"][0]["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64(&bytes)
        ));
    });
    let e = refused("far-vertex.gltf", &d);
    assert!(
        e.contains("POSITION (accessors[0]) element 1") && e.contains("within"),
        "{e}"
    );
    // A COLOR_0 of 1e30 drew the primitive black.
    let colours = floats(&[1e30, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]);
    let d = triangle(&colours, |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": 48}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC4"}),
        );
        d["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = json!(1);
    });
    let e = refused("bright-colour.gltf", &d);
    assert!(
        e.contains("COLOR_0 element 0") && e.contains("linear multipliers"),
        "{e}"
    );
    // A negative emissiveStrength (the extension requires >= 0) drew black.
    let d = triangle(&[], |d| {
        d["materials"] = json!([{"emissiveFactor": [1, 1, 1],
            "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -2.0}}}]);
        d["extensionsUsed"] = json!(["KHR_materials_emissive_strength"]);
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    let e = refused("negative-strength.gltf", &d);
    assert!(
        e.contains("emissiveStrength is -2.0") && e.contains("0 or more"),
        "{e}"
    );
    // A texture transform of 1e39: a JSON number, infinite as a float.
    let d = triangle(&[], |d| {
        d["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
            "extensions": {"KHR_texture_transform": {"scale": [1e39, 1.0]}}}}}]);
        d["extensionsUsed"] = json!(["KHR_texture_transform"]);
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    let e = refused("wild-transform.gltf", &d);
    assert!(
        e.contains("baseColorTexture.extensions.KHR_texture_transform.scale")
            && e.contains("within 32-bit floats"),
        "{e}"
    );
}

#[test]
fn index_counts_the_mode_cannot_draw_are_refused() {
    let indices: Vec<u8> = [0u16, 1].iter().flat_map(|i| i.to_le_bytes()).collect();
    let d = triangle(&indices, |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": 4}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5123, "count": 2, "type": "SCALAR"}),
        );
        d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    });
    let e = refused("two-indices.gltf", &d);
    assert!(
        e.contains("has 2 indices; glTF requires a multiple of 3 for TRIANGLES"),
        "{e}"
    );
    // Three vertices as LINES: odd.
    let d = triangle(&[], |d| d["meshes"][0]["primitives"][0]["mode"] = json!(1));
    let e = refused("odd-lines.gltf", &d);
    assert!(
        e.contains("has 3 vertices; glTF requires a multiple of 2 for LINES"),
        "{e}"
    );
    // An index accessor of none: glTF's minimum count is 1 (the gltf
    // crate's reader underflowed on it), never an empty index buffer.
    let d = triangle(&[], |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 0, "byteLength": 4}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5123, "count": 0, "type": "SCALAR"}),
        );
        d["meshes"][0]["primitives"][0]["indices"] = json!(1);
    });
    let e = refused("no-indices.gltf", &d);
    assert!(e.contains("accessors[1].count is 0"), "{e}");
    // Points take any count.
    let d = triangle(&[], |d| d["meshes"][0]["primitives"][0]["mode"] = json!(0));
    load_with(&write("points.gltf", &d), LoadOptions::default()).unwrap();
}

#[test]
fn sparse_indices_out_of_order_or_range_are_refused() {
    // Sparse: 2 replacements of POSITION, indices then values.
    let sparse = |idx: [u16; 2]| {
        let mut extra: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        extra.extend(floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 2.0]));
        triangle(&extra, |d| {
            push(
                d,
                "bufferViews",
                json!({"buffer": 0, "byteOffset": 36, "byteLength": 4}),
            );
            push(
                d,
                "bufferViews",
                json!({"buffer": 0, "byteOffset": 40, "byteLength": 24}),
            );
            d["accessors"][0]["sparse"] = json!({"count": 2,
                "indices": {"bufferView": 1, "componentType": 5123},
                "values": {"bufferView": 2}});
            d["accessors"][0]["max"] = json!([1, 1, 2]);
        })
    };
    let m = load_with(
        &write("sparse.gltf", &sparse([0, 2])),
        LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(m.primitives[0].vertices[2].position, [0.0, 0.0, 2.0]);
    let e = refused("sparse-order.gltf", &sparse([2, 0]));
    assert!(
        e.contains("accessors[0].sparse.indices[1] is 0 after 2"),
        "{e}"
    );
    let e = refused("sparse-range.gltf", &sparse([0, 3]));
    assert!(
        e.contains("accessors[0].sparse.indices[1] is 3, but the accessor has 3"),
        "{e}"
    );
}

/// The triangle placed by `n` nodes.
fn placed(n: usize) -> Value {
    triangle(&[], |d| {
        d["nodes"] = json!((0..n)
            .map(|k| json!({"mesh": 0, "translation": [k as f32, 0.0, 0.0]}))
            .collect::<Vec<_>>());
        d["scenes"][0]["nodes"] = json!((0..n).collect::<Vec<_>>());
    })
}

#[test]
fn scenes_past_the_instance_vertex_and_triangle_limits_are_refused() {
    let m = load_with(&write("placed.gltf", &placed(100)), LoadOptions::default()).unwrap();
    assert_eq!(m.primitives.len(), 100);
    for (what, options) in [
        (
            "mesh instances",
            LoadOptions {
                max_instances: Some(99),
                ..LoadOptions::default()
            },
        ),
        (
            "vertices",
            LoadOptions {
                max_vertices: Some(299),
                ..LoadOptions::default()
            },
        ),
        (
            "triangles",
            LoadOptions {
                max_triangles: Some(99),
                ..LoadOptions::default()
            },
        ),
    ] {
        let e = refused_with("placed.gltf", &placed(100), options);
        assert!(
            e.contains(&format!("more than the limit of 99 {what}"))
                || e.contains(&format!("more than the limit of 299 {what}")),
            "{e}"
        );
        assert!(
            e.contains("reached at nodes[") && e.contains("meshes[0]"),
            "{e}"
        );
    }
    // At the limits exactly: loaded.
    let exact = LoadOptions {
        max_instances: Some(100),
        max_vertices: Some(300),
        max_triangles: Some(100),
        ..LoadOptions::default()
    };
    load_with(&write("placed.gltf", &placed(100)), exact).unwrap();
}

/// A PNG whose header claims `w` x `h` texels (its data is not a real
/// image: only a decoder would notice).
fn claimed_png(w: u32, h: u32) -> Vec<u8> {
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    let crc = crc32(&ihdr);
    png.extend(&ihdr);
    png.extend(crc.to_be_bytes());
    // An IDAT of nothing (a decoder fails on it; a header reader stops at
    // it) and the end.
    for chunk in [&b"IDAT"[..], &b"IEND"[..]] {
        png.extend(0u32.to_be_bytes());
        png.extend(chunk);
        png.extend(crc32(chunk).to_be_bytes());
    }
    png
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn images_are_decoded_only_when_a_material_uses_them() {
    let png = format!(
        "data:image/png;base64,{}",
        base64(&claimed_png(10_000, 10_000))
    );
    let images: Vec<Value> = (0..24).map(|_| json!({"uri": png})).collect();
    // 24 unused images of 10000 x 10000: never decoded, the model loads.
    let unused = triangle(&[], |d| d["images"] = json!(images.clone()));
    let m = load_with(
        &write("unused-images.gltf", &unused),
        LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(m.images.len(), 24);
    assert!(m.images.iter().all(Option::is_none));
    // Used by a material: counted against the limit before any decode.
    let used = triangle(&[], |d| {
        d["images"] = json!(images.clone());
        d["textures"] = json!((0..24).map(|k| json!({"source": k})).collect::<Vec<_>>());
        d["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 23}}}]);
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    let small = LoadOptions {
        max_image_bytes: Some(100_000_000),
        ..LoadOptions::default()
    };
    let e = refused_with("used-images.gltf", &used, small);
    assert!(e.contains("images[23]"), "{e}");
    assert!(e.contains("more than the limit of 100000000 bytes"), "{e}");
    // A used image of 0 x 1 texels is named, not made into an empty image.
    let empty = format!("data:image/png;base64,{}", base64(&claimed_png(0, 1)));
    let zero = triangle(&[], |d| {
        d["images"] = json!([{"uri": empty}]);
        d["textures"] = json!([{"source": 0}]);
        d["materials"] = json!([{"emissiveTexture": {"index": 0}}]);
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    let e = refused("zero-image.gltf", &zero);
    assert!(e.contains("images[0]"), "{e}");
    // Within the limit, the broken image data is then named when decoded.
    let e = refused("used-images.gltf", &used);
    assert!(e.contains("images[23] cannot be decoded"), "{e}");
}

#[test]
fn gltf_1_broken_base64_and_extras_of_any_type() {
    let old = triangle(&[], |d| d["asset"]["version"] = json!("1.0"));
    let e = refused("old.gltf", &old);
    assert!(
        e.contains("asset.version is '1.0': only glTF 2.0 files are read"),
        "{e}"
    );
    let future = triangle(&[], |d| d["asset"]["minVersion"] = json!("2.1"));
    let e = refused("future.gltf", &future);
    assert!(e.contains("asset.minVersion is '2.1'"), "{e}");
    let broken = triangle(&[], |d| {
        d["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,AAAA@AAA");
    });
    let e = refused("base64.gltf", &broken);
    assert!(
        e.contains("buffers[0] has a data URI whose base64 text is broken at character 4 ('@')"),
        "{e}"
    );
    // A data URI that is not base64 says so (it read "Invalid byte 44,
    // offset 0"; issue 34). Long names are cut in every
    // message (gltf_model::names, its unit test).
    let plain = triangle(&[], |d| {
        d["buffers"][0]["uri"] = json!("data:application/octet-stream,AAAA");
    });
    let e = refused("plain-data.gltf", &plain);
    assert!(
        e.contains("buffers[0] has a data URI without ';base64'")
            && e.contains("'data:application/octet-stream'"),
        "{e}"
    );
    // glTF allows extras of any JSON type, anywhere.
    let extras = triangle(&[], |d| {
        d["extras"] = json!([1, 2]);
        d["nodes"][0]["extras"] = json!("a string");
        d["meshes"][0]["extras"] = json!(7);
        d["asset"]["extras"] = json!(null);
    });
    load_with(&write("extras.gltf", &extras), LoadOptions::default()).unwrap();
}

/// A camera on a node scaled by 0 looks nowhere: choosing it is refused
/// with the camera named (the file's other cameras stay usable).
#[test]
fn a_camera_scaled_to_nothing_is_refused_when_chosen() {
    let d = triangle(&[], |d| {
        d["cameras"] = json!([
            {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}},
            {"name": "flat", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}
        ]);
        push(
            d,
            "nodes",
            json!({"camera": 0, "translation": [0.0, 0.0, 3.0]}),
        );
        push(
            d,
            "nodes",
            json!({"camera": 1, "translation": [0.0, 0.0, 3.0], "scale": [0.0, 0.0, 0.0]}),
        );
        d["scenes"][0]["nodes"] = json!([0, 1, 2]);
    });
    let m = load_with(&write("cameras.gltf", &d), LoadOptions::default()).unwrap();
    assert_eq!(m.cameras.len(), 2);
    View::from_camera(&m, 0, 64, 64).unwrap();
    let e = View::from_camera(&m, 1, 64, 64).unwrap_err();
    assert!(
        e.contains("camera 1 ('flat')") && e.contains("scales it to nothing"),
        "{e}"
    );
}

/// `json` and `bin` as a GLB: header, JSON chunk (space-padded), BIN
/// chunk (zero-padded), then `extra` raw bytes appended, the header's
/// length `length` or, `None`, the file's.
fn glb(json: &[u8], bin: &[u8], extra: &[u8], length: Option<u32>) -> Vec<u8> {
    let pad = |b: &[u8], with: u8| {
        let mut v = b.to_vec();
        while !v.len().is_multiple_of(4) {
            v.push(with);
        }
        v
    };
    let (j, b) = (pad(json, b' '), pad(bin, 0));
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(0u32.to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(&j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&b);
    out.extend(extra);
    let total = length.unwrap_or(out.len() as u32);
    out[8..12].copy_from_slice(&total.to_le_bytes());
    out
}

/// The spec's MUST rules a file broke with nothing said (issue 34).
#[test]
fn glb_containers_roots_matrices_and_weights_that_break_the_spec_are_refused() {
    let dir = std::env::temp_dir().join(format!("lanterna-spec-rules-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let positions = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let mut doc = triangle(&[], |_| {});
    doc["buffers"] = json!([{"byteLength": 36}]);
    let json = serde_json::to_vec(&doc).unwrap();
    let load_glb = |name: &str, bytes: Vec<u8>| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        load_with(&path, LoadOptions::default())
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    load_glb("good.glb", glb(&json, &positions, &[], None)).expect("the GLB itself loads");
    let e = load_glb("long.glb", glb(&json, &positions, &[], Some(4096))).unwrap_err();
    assert!(
        e.contains("its header says 4096 bytes, but the file has"),
        "{e}"
    );
    let second_bin = [8u32.to_le_bytes(), 0x004E_4942u32.to_le_bytes()].concat();
    let e = load_glb(
        "two-bins.glb",
        glb(&json, &positions, &[second_bin, vec![0; 8]].concat(), None),
    )
    .unwrap_err();
    assert!(e.contains("chunk 2 is a BIN chunk"), "{e}");
    // A chunk of an unknown type is ignored, as glTF requires.
    let other = [4u32.to_le_bytes(), 0x1234_5678u32.to_le_bytes(), [0; 4]].concat();
    load_glb("other-chunk.glb", glb(&json, &positions, &other, None)).expect("ignored");
    // A scene listing one root twice.
    let twice = triangle(&[], |d| d["scenes"][0]["nodes"] = json!([0, 0]));
    let e = refused("twice.gltf", &twice);
    assert!(e.contains("scenes[0].nodes[1] lists node 0 again"), "{e}");
    // An all-zero node matrix.
    let zero = triangle(&[], |d| d["nodes"][0]["matrix"] = json!(vec![0.0; 16]));
    let e = refused("zero-matrix.gltf", &zero);
    assert!(
        e.contains("nodes[0].matrix") && e.contains("translation, rotation and scale"),
        "{e}"
    );
    // A weights channel on a mesh without morph targets.
    let times = floats(&[0.0, 1.0]);
    let weights = triangle(&times, |d| {
        push(
            d,
            "bufferViews",
            json!({"buffer": 0, "byteOffset": 36, "byteLength": 8}),
        );
        push(
            d,
            "accessors",
            json!({"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR",
                   "min": [0.0], "max": [1.0]}),
        );
        d["animations"] = json!([{"samplers": [{"input": 1, "output": 1}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}]);
    });
    let e = refused("weights.gltf", &weights);
    assert!(
        e.contains("animates the weights of node 0, whose mesh has no morph targets"),
        "{e}"
    );
}

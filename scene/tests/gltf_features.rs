//! glTF features the tests write small files for: extensions refused or
//! warned about, KHR_mesh_quantization, 16-bit PNG and JPEG textures,
//! double-sided surfaces lit from behind, and blended primitives drawn
//! back to front.

use std::f32::consts::FRAC_1_SQRT_2;
use std::path::PathBuf;

use lanterna::glam::Vec3;
use lanterna_scene::gltf_model::{base64, load, Model};
use lanterna_scene::view::{render, View};

use crate::support::view;
use serde_json::{json, Value};

pub(crate) const W: u32 = 32;

/// Bytes of little-endian values.
pub(crate) fn le<T: Copy>(values: &[T], f: impl Fn(T) -> Vec<u8>) -> Vec<u8> {
    values.iter().flat_map(|&v| f(v)).collect()
}

/// A document holding `bin` as its one buffer; `views` are (offset,
/// length) pairs.
pub(crate) fn doc(bin: &[u8], views: &[(usize, usize)]) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(bin))}],
        "bufferViews": views.iter().map(|&(o, l)| json!({"buffer": 0, "byteOffset": o, "byteLength": l})).collect::<Vec<_>>(),
    })
}

/// A 2×2 quad at z = `z` facing +Z (float positions, normals, uvs), as
/// mesh 0 with `material` 0.
pub(crate) fn quad_doc(z: f32, material: Value) -> Value {
    let p = [
        [-1.0f32, -1.0, z],
        [1.0, -1.0, z],
        [1.0, 1.0, z],
        [-1.0, 1.0, z],
    ];
    let n = [[0.0f32, 0.0, 1.0]; 4];
    let uv = [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let mut bin = le(&p.concat(), |f: f32| f.to_le_bytes().to_vec());
    bin.extend(le(&n.concat(), |f: f32| f.to_le_bytes().to_vec()));
    bin.extend(le(&uv.concat(), |f: f32| f.to_le_bytes().to_vec()));
    bin.extend(le(&[0u16, 1, 2, 0, 2, 3], |i: u16| {
        i.to_le_bytes().to_vec()
    }));
    let mut d = doc(&bin, &[(0, 48), (48, 48), (96, 32), (128, 12)]);
    d["accessors"] = json!([
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, z], "max": [1.0, 1.0, z]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
    ]);
    d["meshes"] = json!([{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}]);
    d["materials"] = json!([material]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    d
}

pub(crate) fn write(name: &str, doc: &Value) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-gltf-features-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string(doc).unwrap()).unwrap();
    path
}

pub(crate) fn draw_model(model: &Model, view: &View) -> image::RgbaImage {
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let image = render(&ctx, model, view, (W, W)).unwrap_or_else(|e| panic!("{e}"));
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    image
}

fn draw(doc: &Value, name: &str) -> image::RgbaImage {
    let model = load(&write(name, doc)).unwrap_or_else(|e| panic!("{e}"));
    draw_model(&model, &view())
}

pub(crate) fn encode(c: f32) -> u8 {
    lanterna_tests::raster::srgb8(c)
}

/// The largest channel difference, in levels, between `image` (the
/// support view's [-1, 1] square, `W` pixels a side) and the sRGB encoding
/// of `want` at each pixel centre `(x, y)`, over the pixels `want` gives a
/// colour for.
pub(crate) fn largest_off(image: &image::RgbaImage, want: impl Fn(f32, f32) -> Option<Vec3>) -> u8 {
    let mut worst = 0;
    for j in 0..W {
        for i in 0..W {
            let x = (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0;
            let y = 1.0 - (j as f32 + 0.5) / (W as f32 / 2.0);
            let Some(want) = want(x, y) else { continue };
            let got = image.get_pixel(i, j).0;
            for k in 0..3 {
                worst = worst.max(got[k].abs_diff(encode(want[k])));
            }
        }
    }
    worst
}

pub(crate) fn near(got: [u8; 4], want: [u8; 3], tolerance: u8) -> bool {
    (0..3).all(|k| got[k].abs_diff(want[k]) <= tolerance)
}

pub(crate) const UNLIT: &str = "KHR_materials_unlit";

#[test]
fn a_required_unsupported_extension_refuses_the_file_with_its_name_first() {
    let mut d = quad_doc(0.0, json!({}));
    d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let e = load(&write("draco.gltf", &d)).unwrap_err();
    assert_eq!(e.extension.as_deref(), Some("KHR_draco_mesh_compression"));
    let text = e.to_string();
    assert!(
        text.starts_with("KHR_draco_mesh_compression is required by draco.gltf"),
        "{text}"
    );
}

#[test]
fn optional_unsupported_extensions_are_warned_about_with_where_they_are_used() {
    let mut d = quad_doc(
        0.0,
        json!({"extensions": {"KHR_materials_pbrSpecularGlossiness": {"diffuseFactor": [1.0, 1.0, 1.0, 1.0]}}}),
    );
    d["extensionsUsed"] = json!([
        "KHR_materials_pbrSpecularGlossiness",
        "KHR_texture_transform"
    ]);
    let model = load(&write("Old.gltf", &d)).unwrap();
    assert_eq!(
        model.warnings,
        vec![
            "warning: Old.gltf uses KHR_materials_pbrSpecularGlossiness (1 material): ignored"
                .to_string()
        ]
    );
    // A third uv set, which the vertex does not carry, is said too.
    let mut d = quad_doc(0.0, json!({"emissiveTexture": {"index": 0, "texCoord": 2}}));
    d["textures"] = json!([{"source": 0}]);
    let png = {
        let mut bytes = Vec::new();
        image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]))
            .write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .unwrap();
        bytes
    };
    d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    let model = load(&write("uv2.gltf", &d)).unwrap();
    assert_eq!(
        model.warnings,
        vec![
            "warning: uv2.gltf reads TEXCOORD_2 or above (1 texture): read from TEXCOORD_1"
                .to_string()
        ]
    );
}

#[test]
fn quantized_attributes_render_as_their_float_twins() {
    // KHR_mesh_quantization: positions as signed shorts, normals as
    // normalized bytes, uvs as normalized unsigned shorts.
    let p: [i16; 12] = [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0];
    let n: [i8; 16] = [0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0];
    let uv: [u16; 8] = [0, 65535, 65535, 65535, 65535, 0, 0, 0];
    let mut bin = le(&p, |v: i16| v.to_le_bytes().to_vec());
    bin.extend(le(&n, |v: i8| v.to_le_bytes().to_vec()));
    bin.extend(le(&uv, |v: u16| v.to_le_bytes().to_vec()));
    bin.extend(le(&[0u16, 1, 2, 0, 2, 3], |i: u16| {
        i.to_le_bytes().to_vec()
    }));
    let mut d = doc(&bin, &[(0, 24), (24, 16), (40, 16), (56, 12)]);
    d["bufferViews"][1]["byteStride"] = json!(4);
    d["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    d["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    d["accessors"] = json!([
        {"bufferView": 0, "componentType": 5122, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
    ]);
    let material = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0}});
    d["meshes"] = json!([{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}]);
    d["materials"] = json!([material.clone()]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    let model = load(&write("quantized.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    let v = &model.primitives[0].vertices;
    assert_eq!(v[2].position, [1.0, 1.0, 0.0]);
    assert_eq!(v[0].normal, [0.0, 0.0, 1.0]);
    assert_eq!(v[0].uv0, [0.0, 1.0]);
    let quantized = draw_model(&model, &view());
    let float = draw(&quad_doc(0.0, material), "float-twin.gltf");
    assert!(
        quantized == float,
        "the quantized quad draws as its float twin"
    );
    assert!(quantized.get_pixel(W / 2, W / 2).0[0] > 100);
}

/// A quad whose unlit base colour is the texture `image` (`mime`).
fn textured(image_bytes: &[u8], mime: &str) -> Value {
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "extensions": {UNLIT: {}}}),
    );
    d["extensionsUsed"] = json!([UNLIT]);
    d["samplers"] = json!([{"magFilter": 9728, "minFilter": 9728}]);
    d["textures"] = json!([{"source": 0, "sampler": 0}]);
    d["images"] = json!([{"uri": format!("data:{mime};base64,{}", base64(image_bytes))}]);
    d
}

#[test]
fn sixteen_bit_pngs_and_jpegs_are_base_colour_textures() {
    // 16-bit: the 8-bit value nearest each 16-bit one, sampled as sRGB and
    // written to the sRGB image: the texel's 8-bit value comes back.
    let texel16 = [51400u16, 20000, 7000, 65535];
    let png16 =
        image::ImageBuffer::<image::Rgba<u16>, Vec<u16>>::from_pixel(2, 2, image::Rgba(texel16));
    let mut bytes = Vec::new();
    png16
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    let image = draw(&textured(&bytes, "image/png"), "png16.gltf");
    let want = texel16.map(|v| ((v as u32 * 255 + 32767) / 65535) as u8);
    let got = image.get_pixel(W / 2, W / 2).0;
    assert!(
        near(got, [want[0], want[1], want[2]], 1),
        "{got:?} vs {want:?}"
    );
    // JPEG: a flat colour survives its compression within a few steps.
    let rgb = image::RgbImage::from_pixel(8, 8, image::Rgb([40, 160, 220]));
    let mut jpeg = Vec::new();
    rgb.write_to(
        &mut std::io::Cursor::new(&mut jpeg),
        image::ImageFormat::Jpeg,
    )
    .unwrap();
    let image = draw(&textured(&jpeg, "image/jpeg"), "jpeg.gltf");
    let got = image.get_pixel(W / 2, W / 2).0;
    assert!(near(got, [40, 160, 220], 4), "{got:?}");
}

#[test]
fn a_double_sided_surface_is_lit_from_the_side_it_is_seen_from() {
    // The quad faces away from the eye (normal −Z, wound clockwise as seen).
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0}}),
    );
    let front = draw(&d, "front.gltf").get_pixel(W / 2, W / 2).0;
    d["nodes"] = json!([{"mesh": 0, "rotation": [0.0, 1.0, 0.0, 0.0]}]); // 180° about Y
    let culled = draw(&d, "single-sided-back.gltf").get_pixel(W / 2, W / 2).0;
    assert_eq!(
        culled,
        [0, 0, 0, 255],
        "single-sided: the back face is culled"
    );
    d["materials"][0]["doubleSided"] = json!(true);
    let back = draw(&d, "double-sided-back.gltf").get_pixel(W / 2, W / 2).0;
    assert!(
        near(back, [front[0], front[1], front[2]], 1),
        "{back:?} vs front {front:?}"
    );
}

#[test]
fn blended_primitives_are_drawn_back_to_front_over_the_opaque_ones() {
    // Three quads: an opaque grey one behind, then, in file order, a green
    // half-transparent one in front and a red one between them. Unlit, so
    // the result is the "over" of their base colours, in linear light.
    let unlit = |c: [f32; 4], blend: bool| {
        let mut m =
            json!({"pbrMetallicRoughness": {"baseColorFactor": c}, "extensions": {UNLIT: {}}});
        if blend {
            m["alphaMode"] = json!("BLEND");
        }
        m
    };
    let mut d = quad_doc(0.0, unlit([0.2, 0.2, 0.2, 1.0], false));
    d["extensionsUsed"] = json!([UNLIT]);
    d["materials"] = json!([
        unlit([0.2, 0.2, 0.2, 1.0], false),
        unlit([0.0, 1.0, 0.0, 0.5], true),
        unlit([1.0, 0.0, 0.0, 0.5], true)
    ]);
    let prim = |m: u32| json!({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": m});
    d["meshes"] =
        json!([{"primitives": [prim(0)]}, {"primitives": [prim(1)]}, {"primitives": [prim(2)]}]);
    d["nodes"] = json!([
        {"mesh": 0, "translation": [0.0, 0.0, -1.0]},
        {"mesh": 1, "translation": [0.0, 0.0, 1.0]},
        {"mesh": 2, "translation": [0.0, 0.0, 0.0]}
    ]);
    d["scenes"] = json!([{"nodes": [0, 1, 2]}]);
    let got = draw(&d, "blend-order.gltf").get_pixel(W / 2, W / 2).0;
    // Grey, then red over it, then green over that.
    let grey = Vec3::splat(0.2);
    let red = Vec3::X * 0.5 + grey * 0.5;
    let want = Vec3::Y * 0.5 + red * 0.5;
    let want = [encode(want.x), encode(want.y), encode(want.z)];
    assert!(near(got, want, 2), "{got:?} vs {want:?}");
}

/// A quad (mesh 0) on node 0, with `extra` accessors (f32 data, type)
/// appended after the quad's, and the document edited by `edit` (given
/// the first extra accessor's index).
fn animated(extra: &[(&[f32], &str)], edit: impl FnOnce(&mut Value, usize)) -> Value {
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0}}),
    );
    let uri = d["buffers"][0]["uri"].as_str().unwrap().to_string();
    let b64 = uri.split(',').nth(1).unwrap();
    let mut bin = decode_base64(b64);
    let first = d["accessors"].as_array().unwrap().len();
    for (data, ty) in extra {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let off = bin.len();
        bin.extend(data.iter().flat_map(|f| f.to_le_bytes()));
        let comps = match *ty {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        let views = d["bufferViews"].as_array_mut().unwrap();
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": data.len() * 4}));
        let view = views.len() - 1;
        let mut acc = json!({"bufferView": view, "componentType": 5126, "count": data.len() / comps, "type": ty});
        if *ty == "SCALAR" {
            let (lo, hi) = data
                .iter()
                .fold((f32::MAX, f32::MIN), |(l, h), &x| (l.min(x), h.max(x)));
            acc["min"] = json!([lo]);
            acc["max"] = json!([hi]);
        }
        d["accessors"].as_array_mut().unwrap().push(acc);
    }
    d["buffers"][0] = json!({"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))});
    edit(&mut d, first);
    d
}

fn decode_base64(s: &str) -> Vec<u8> {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::new();
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes().filter(|&c| c != b'=') {
        acc = acc << 6 | T.iter().position(|&t| t == c).unwrap() as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

fn posed(doc: &Value, name: &str, time: Option<f32>) -> Model {
    let options = lanterna_scene::gltf_model::LoadOptions {
        time,
        ..Default::default()
    };
    lanterna_scene::gltf_model::load_with(&write(name, doc), options)
        .unwrap_or_else(|e| panic!("{e}"))
}

fn center(model: &Model) -> Vec3 {
    let (lo, hi) = model.bounds();
    (lo + hi) / 2.0
}

#[test]
fn node_animations_pose_the_model_at_a_time() {
    for (interpolation, at_half) in [("LINEAR", 1.0), ("STEP", 0.0), ("CUBICSPLINE", 1.0)] {
        let cubic = interpolation == "CUBICSPLINE";
        // x goes 0 → 2 over one second; cubic keys carry zero tangents.
        let values: Vec<f32> = if cubic {
            vec![
                0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 2., 0., 0., 0., 0., 0.,
            ]
        } else {
            vec![0., 0., 0., 2., 0., 0.]
        };
        let d = animated(&[(&[0.0, 1.0], "SCALAR"), (&values, "VEC3")], |d, a| {
            d["animations"] = json!([{
                "samplers": [{"input": a, "output": a + 1, "interpolation": interpolation}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]
            }]);
        });
        let name = format!("move-{interpolation}.gltf");
        let rest = posed(&d, &name, None);
        assert!(center(&rest).length() < 1e-5, "rest pose unmoved");
        assert!(
            rest.warnings.iter().any(|w| w.contains("--time")),
            "{:?}",
            rest.warnings
        );
        let half = center(&posed(&d, &name, Some(0.5)));
        assert!(
            (half.x - at_half).abs() < 1e-4,
            "{interpolation} at 0.5 s: {half}"
        );
        let late = center(&posed(&d, &name, Some(5.0)));
        assert!(
            (late.x - 2.0).abs() < 1e-4,
            "{interpolation} clamps after the last key: {late}"
        );
    }
    // Rotation: a quarter turn about Z, slerped: 45° at half time, so the
    // quad's corner (1, 1) lies on the y axis at √2.
    let d = animated(
        &[
            (&[0.0, 1.0], "SCALAR"),
            (
                &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2],
                "VEC4",
            ),
        ],
        |d, a| {
            d["animations"] = json!([{
                "samplers": [{"input": a, "output": a + 1}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}]
            }]);
        },
    );
    let model = posed(&d, "turn.gltf", Some(0.5));
    let (_, hi) = model.bounds();
    assert!((hi.y - 2f32.sqrt()).abs() < 1e-3, "{hi}");
}

#[test]
fn skinned_vertices_follow_their_joints() {
    // Joints: nodes 1 and 2 (identity inverse binds). The quad's bottom
    // corners weigh on joint 0, its top corners on joint 1, which an
    // animation lifts by 1 over one second.
    let joints: [u8; 16] = [0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0];
    let weights: [f32; 16] = [
        1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0.,
    ];
    let d = animated(
        &[
            (&weights, "VEC4"),
            (&[0.0, 1.0], "SCALAR"),
            (&[0.0, 0.0, 0.0, 0.0, 1.0, 0.0], "VEC3"),
        ],
        |d, a| {
            // JOINTS_0 as unsigned bytes, in a view of their own.
            let uri = d["buffers"][0]["uri"].as_str().unwrap().to_string();
            let mut bin = decode_base64(uri.split(',').nth(1).unwrap());
            let off = bin.len();
            bin.extend_from_slice(&joints);
            d["buffers"][0] = json!({"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))});
            d["bufferViews"]
                .as_array_mut()
                .unwrap()
                .push(json!({"buffer": 0, "byteOffset": off, "byteLength": 16}));
            let view = d["bufferViews"].as_array().unwrap().len() - 1;
            d["accessors"].as_array_mut().unwrap().push(
                json!({"bufferView": view, "componentType": 5121, "count": 4, "type": "VEC4"}),
            );
            let joints_accessor = d["accessors"].as_array().unwrap().len() - 1;
            d["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = json!(joints_accessor);
            d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(a);
            // The skinned node's own transform is ignored (glTF 2.0).
            d["nodes"] = json!([
                {"mesh": 0, "skin": 0, "translation": [5.0, 0.0, 0.0]},
                {"children": [2]},
                {}
            ]);
            d["scenes"] = json!([{"nodes": [0, 1]}]);
            d["skins"] = json!([{"joints": [1, 2]}]);
            d["animations"] = json!([{
                "samplers": [{"input": a + 1, "output": a + 2}],
                "channels": [{"sampler": 0, "target": {"node": 2, "path": "translation"}}]
            }]);
        },
    );
    let ys = |m: &Model| -> Vec<f32> {
        m.primitives[0]
            .vertices
            .iter()
            .map(|v| v.position[1])
            .collect()
    };
    let xs = |m: &Model| -> Vec<f32> {
        m.primitives[0]
            .vertices
            .iter()
            .map(|v| v.position[0])
            .collect()
    };
    let rest = posed(&d, "skin.gltf", None);
    assert_eq!(ys(&rest), vec![-1.0, -1.0, 1.0, 1.0]);
    assert_eq!(
        xs(&rest),
        vec![-1.0, 1.0, 1.0, -1.0],
        "the node's translation is not applied"
    );
    let lifted = posed(&d, "skin.gltf", Some(1.0));
    assert_eq!(ys(&lifted), vec![-1.0, -1.0, 2.0, 2.0]);
    // And it draws, validation-clean.
    let image = draw_model(&lifted, &view());
    assert!(image.get_pixel(W / 2, W / 2).0[0] > 30);
}

#[test]
fn a_renderer_plays_an_animation_frame_slot_by_frame_slot() {
    use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
    // The quad (−1..1, as wide as the view) moves from x = 0 to x = 1 over
    // a second: at 1 s it covers only the right half.
    let d = animated(
        &[(&[0.0, 1.0], "SCALAR"), (&[0., 0., 0., 1., 0., 0.], "VEC3")],
        |d, a| {
            d["animations"] = json!([{
                "samplers": [{"input": a, "output": a + 1}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]
            }]);
        },
    );
    let model = posed(&d, "play.gltf", None);
    assert!(model
        .animation
        .as_ref()
        .is_some_and(|a| (a.duration - 1.0).abs() < 1e-6));
    let scene = view().scene(&model, (W, W));
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let renderer = lanterna_scene::SceneRenderer::new(&ctx, &scene, 2).unwrap();
    assert!(renderer.is_animated());
    let mut runner = GraphRunner::with_frames(&ctx, 2).unwrap();
    let mut frame_at = |t: f32| {
        let slot = runner.next_slot();
        runner.wait_next_slot().unwrap();
        renderer.set_time(slot, t).unwrap();
        let mut g = RenderGraph::new();
        let color = g.image(
            "color",
            ImageInfo::new_2d(lanterna::vk::Format::R8G8B8A8_SRGB, W, W),
        );
        renderer.declare(&mut g, slot, color);
        g.output(color, Output::Readback);
        runner.run(g).unwrap().rgba8(color).unwrap()
    };
    let lit = |img: &image::RgbaImage, x: u32| img.get_pixel(x, W / 2).0[0] > 30;
    let start = frame_at(0.0);
    let end = frame_at(1.0);
    let back = frame_at(0.0);
    assert!(
        lit(&start, W / 4) && lit(&start, W / 2),
        "at 0 s the quad is at the centre"
    );
    assert!(
        !lit(&end, W / 4) && lit(&end, 3 * W / 4),
        "at 1 s it has moved right: {:?} {:?}",
        end.get_pixel(W / 4, W / 2),
        end.get_pixel(3 * W / 4, W / 2)
    );
    assert!(start == back, "the same time draws the same frame");
    drop(runner);
    drop(renderer);
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
}

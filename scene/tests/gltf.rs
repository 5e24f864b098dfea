//! glTF models the tests write themselves, one per feature: no normals and
//! no uvs, u8/u16/u32 indices, strips, an emissive texture, node transforms,
//! and malformed files.

use std::path::PathBuf;

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_equations::shade_pbr;
use lanterna_passes::lighting::{PbrSurface, TextureSlot};
use lanterna_scene::gltf_model::{base64, load, write_demo_model};
use lanterna_scene::view::{render, View};

use crate::support::view;
use serde_json::json;

/// The corners of a 2×2 quad at z = 0 facing +Z, with uvs.
const QUAD: [[f32; 3]; 4] = [
    [-1.0, -1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
];
const UV: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];

struct Spec {
    positions: Vec<[f32; 3]>,
    uvs: bool,
    /// (component type, indices)
    indices: Option<(u32, Vec<u32>)>,
    mode: u32,
    node: serde_json::Value,
    emissive_png: Option<Vec<u8>>,
}

fn write(name: &str, spec: &Spec) -> PathBuf {
    let mut bin: Vec<u8> = spec
        .positions
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let mut views = vec![json!({"buffer": 0, "byteOffset": 0, "byteLength": bin.len()})];
    let (lo, hi) =
        spec.positions
            .iter()
            .fold(([f32::MAX; 3], [f32::MIN; 3]), |(mut lo, mut hi), p| {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                (lo, hi)
            });
    let mut accessors = vec![
        json!({"bufferView": 0, "componentType": 5126, "count": spec.positions.len(), "type": "VEC3", "min": lo, "max": hi}),
    ];
    let mut attributes = json!({"POSITION": 0});
    if spec.uvs {
        let off = bin.len();
        bin.extend(UV.iter().flatten().flat_map(|f| f.to_le_bytes()));
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": 32}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": 4, "type": "VEC2"}));
        attributes["TEXCOORD_0"] = json!(accessors.len() - 1);
    }
    let mut primitive = json!({"attributes": attributes, "mode": spec.mode, "material": 0});
    if let Some((ty, idx)) = &spec.indices {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let off = bin.len();
        for &i in idx {
            match ty {
                5121 => bin.push(i as u8),
                5123 => bin.extend((i as u16).to_le_bytes()),
                _ => bin.extend(i.to_le_bytes()),
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": bin.len() - off}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": ty, "count": idx.len(), "type": "SCALAR"}));
        primitive["indices"] = json!(accessors.len() - 1);
    }
    let mut material = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}});
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [spec.node.clone()],
        "meshes": [{"name": "quad", "primitives": [primitive]}],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
        "bufferViews": views,
        "accessors": accessors,
    });
    if let Some(png) = &spec.emissive_png {
        material = json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "emissiveFactor": [1.0, 1.0, 1.0],
            "emissiveTexture": {"index": 0}
        });
        // Linear without mipmaps: exact bilinear, no anisotropic footprint
        // (which the glTF path gives mipmapped linear samplers).
        doc["samplers"] = json!([{"magFilter": 9729, "minFilter": 9729}]);
        doc["textures"] = json!([{"source": 0, "sampler": 0}]);
        doc["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(png))}]);
    }
    doc["materials"] = json!([material]);
    let dir = std::env::temp_dir().join(format!("lanterna-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

fn quad(indices: Option<(u32, Vec<u32>)>) -> Spec {
    Spec {
        positions: QUAD.to_vec(),
        uvs: false,
        indices,
        mode: 4,
        node: json!({"mesh": 0}),
        emissive_png: None,
    }
}

const W: u32 = 32;

fn draw(path: &std::path::Path) -> image::RgbaImage {
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let model = load(path).unwrap_or_else(|e| panic!("{e}"));
    let image = render(&ctx, &model, &view(), (W, W)).unwrap();
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    image
}

/// The sRGB encoding of a linear value, as an sRGB target stores it.
fn encode(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    255.0
        * if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
}

/// The sRGB decoding of an 8-bit value, as an sRGB texture is sampled.
fn decode(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// What [`view`] shows of a flat surface facing it with `material`:
/// docs/lighting.md's metallic–roughness equation on the CPU, sRGB-encoded.
fn expected(material: &PbrSurface) -> [f32; 3] {
    let v = view();
    let c = shade_pbr(Vec3::ZERO, Vec3::Z, v.eye, &v.lights, material, &v.ambient);
    [encode(c.x), encode(c.y), encode(c.z)]
}

/// The test quad's material: base colour (0.8, 0.3, 0.2), rough, not metal,
/// head-on in a white light.
fn red() -> [u8; 4] {
    let [r, g, b] = expected(&PbrSurface::new(Vec3::new(0.8, 0.3, 0.2), 0.0, 1.0));
    [r.round() as u8, g.round() as u8, b.round() as u8, 255]
}

/// Equal within 1/255 per channel.
fn close(got: [u8; 4], want: [u8; 4]) -> bool {
    got.iter().zip(want).all(|(a, b)| a.abs_diff(b) <= 1)
}

#[test]
fn no_normals_no_uvs_and_u8_indices() {
    let path = write("u8.gltf", &quad(Some((5121, vec![0, 1, 2, 0, 2, 3]))));
    let model = load(&path).unwrap();
    let v = &model.primitives[0].vertices;
    assert!(
        v.iter()
            .all(|v| (Vec3::from(v.normal) - Vec3::Z).length() < 1e-6),
        "computed (flat) normals face +Z"
    );
    let image = draw(&path);
    assert!(
        close(image.get_pixel(W / 2, W / 2).0, red()),
        "{:?}",
        image.get_pixel(W / 2, W / 2)
    );
    assert!(close(image.get_pixel(3, 3).0, red()));
}

#[test]
fn u16_u32_and_no_indices_and_strips_draw_the_same_quad() {
    let reference = draw(&write(
        "u8b.gltf",
        &quad(Some((5121, vec![0, 1, 2, 0, 2, 3]))),
    ));
    for (name, spec) in [
        ("u16.gltf", quad(Some((5123, vec![0, 1, 2, 0, 2, 3])))),
        ("u32.gltf", quad(Some((5125, vec![0, 1, 2, 0, 2, 3])))),
        (
            "plain.gltf",
            Spec {
                positions: vec![QUAD[0], QUAD[1], QUAD[2], QUAD[0], QUAD[2], QUAD[3]],
                ..quad(None)
            },
        ),
        (
            "strip.gltf",
            Spec {
                positions: vec![QUAD[0], QUAD[1], QUAD[3], QUAD[2]],
                mode: 5,
                ..quad(None)
            },
        ),
    ] {
        assert!(draw(&write(name, &spec)) == reference, "{name} differs");
    }
}

#[test]
fn node_transforms_are_baked_in() {
    let spec = Spec {
        node: json!({"mesh": 0, "translation": [0.5, 0.0, 0.0], "scale": [0.5, 0.5, 0.5]}),
        ..quad(Some((5121, vec![0, 1, 2, 0, 2, 3])))
    };
    let image = draw(&write("moved.gltf", &spec));
    assert_eq!(
        image.get_pixel(W / 4, W / 2).0,
        [0, 0, 0, 255],
        "left half is empty"
    );
    assert!(
        close(image.get_pixel(3 * W / 4, W / 2).0, red()),
        "the quad moved right"
    );
}

#[test]
fn an_emissive_texture_is_the_emission() {
    let tex = image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([
            if x == 0 { 250 } else { 10 },
            if y == 0 { 200 } else { 20 },
            100,
            255,
        ])
    });
    let mut png = Vec::new();
    tex.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let spec = Spec {
        uvs: true,
        emissive_png: Some(png),
        ..quad(Some((5123, vec![0, 1, 2, 0, 2, 3])))
    };
    let path = write("emissive.gltf", &spec);
    assert!(
        load(&path).unwrap().primitives[0].textures[TextureSlot::Emissive as usize].is_some(),
        "the emissive texture is the material's"
    );
    let image = draw(&path);
    // The sampler filters the sRGB-decoded texels linearly and repeats; the
    // CPU does the same, adds the (black, rough) surface's specular
    // highlight and encodes the sum.
    let bilinear = |u: f32, v: f32| -> [f32; 3] {
        let (fx, fy) = (u * 2.0 - 0.5, v * 2.0 - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let at = |x: f32, y: f32| {
            tex.get_pixel(
                (x as i32).rem_euclid(2) as u32,
                (y as i32).rem_euclid(2) as u32,
            )
            .0
        };
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let f = |x: f32, y: f32| decode(at(x, y)[c]);
            *o = (1.0 - ty) * ((1.0 - tx) * f(x0, y0) + tx * f(x0 + 1.0, y0))
                + ty * ((1.0 - tx) * f(x0, y0 + 1.0) + tx * f(x0 + 1.0, y0 + 1.0));
        }
        out
    };
    for y in (1..W - 1).step_by(3) {
        for x in (1..W - 1).step_by(3) {
            let got = image.get_pixel(x, y).0;
            let mut m = PbrSurface::new(Vec3::ZERO, 0.0, 1.0);
            m.emission = Vec3::from(bilinear(
                (x as f32 + 0.5) / W as f32,
                (y as f32 + 0.5) / W as f32,
            ));
            let want = expected(&m);
            for c in 0..3 {
                assert!(
                    (got[c] as f32 - want[c]).abs() <= 2.0,
                    "pixel ({x}, {y}): {got:?} vs {want:?}"
                );
            }
        }
    }
}

#[test]
fn malformed_files_are_errors() {
    let dir = std::env::temp_dir().join(format!("lanterna-gltf-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let garbage = dir.join("garbage.gltf");
    std::fs::write(&garbage, "{ this is not json").unwrap();
    let e = load(&garbage).unwrap_err().to_string();
    assert!(e.contains("garbage.gltf"), "{e}");
    let e = load(&dir.join("missing.gltf")).unwrap_err().to_string();
    assert!(e.contains("missing.gltf"), "{e}");
    let out_of_range = write("oob.gltf", &quad(Some((5121, vec![0, 1, 9]))));
    let e = load(&out_of_range).unwrap_err().to_string();
    assert!(e.contains("past its 4 vertices"), "{e}");
}

#[test]
fn points_lines_loops_and_fans_load_with_their_topology() {
    use lanterna::Primitive as Kind;
    for (mode, kind, count) in [
        (0, Kind::PointList, None),
        (1, Kind::LineList, None),
        (2, Kind::LineStrip, Some(5)), // the loop closed by its first index
        (3, Kind::LineStrip, None),
        (6, Kind::TriangleList, None), // a fan of 4 vertices: 2 triangles
    ] {
        let model = load(&write(
            &format!("mode{mode}.gltf"),
            &Spec { mode, ..quad(None) },
        ))
        .unwrap_or_else(|e| panic!("mode {mode}: {e}"));
        let p = &model.primitives[0];
        assert_eq!(p.topology.primitive, kind, "mode {mode}");
        if let Some(n) = count {
            assert_eq!(p.indices.as_ref().map(|i| i.len()), Some(n), "mode {mode}");
        }
        if mode == 6 {
            // Without normals the fan's triangles are drawn unindexed with
            // flat normals.
            assert_eq!(p.vertices.len(), 6);
        }
    }
    // A fan draws the quad the list draws.
    let fan = draw(&write(
        "fan.gltf",
        &Spec {
            mode: 6,
            ..quad(None)
        },
    ));
    assert!(close(fan.get_pixel(W / 2, W / 2).0, red()));
    assert!(close(fan.get_pixel(3, 3).0, red()));
}

#[test]
fn a_missing_image_is_named_with_the_gltf_that_refers_to_it() {
    let path = write(
        "lost-texture.gltf",
        &Spec {
            emissive_png: Some(Vec::new()),
            ..quad(None)
        },
    );
    // The image is a file beside the glTF that is not there.
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    doc["images"] = json!([{"uri": "textures/lost%20glow.png"}]);
    std::fs::write(&path, doc.to_string()).unwrap();
    let e = load(&path).unwrap_err();
    assert!(e.file.ends_with("textures/lost glow.png"), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("images[0]") && text.contains("lost-texture.gltf"),
        "{text}"
    );
}

#[test]
fn the_viewers_demo_model_loads_with_its_transforms() {
    let path = std::env::temp_dir().join(format!("lanterna-demo-{}.gltf", std::process::id()));
    write_demo_model(&path).unwrap();
    let model = load(&path).unwrap();
    assert_eq!(model.primitives.len(), 2);
    let (lo, hi) = model.bounds();
    assert!(
        (lo.x + 2.1).abs() < 1e-4 && (hi.x - 2.0).abs() < 1e-4,
        "{lo} {hi}"
    );
    assert!(model.primitives.iter().any(|p| p.material.emissive.z > 0.0));
}

/// The bounding box (x0, y0, x1, y1) of the pixels that are not the black
/// background.
fn drawn_box(image: &image::RgbaImage) -> (u32, u32, u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in image.enumerate_pixels() {
        if p.0[..3].iter().any(|&c| c > 8) {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    (x0, y0, x1, y1)
}

#[test]
fn the_automatic_view_is_a_three_quarter_view_that_fills_the_image() {
    use lanterna_scene::view::Orbit;
    let path = std::env::temp_dir().join(format!("lanterna-frame-{}.gltf", std::process::id()));
    write_demo_model(&path).unwrap();
    let model = load(&path).unwrap();
    let (lo, hi) = model.bounds();
    let center = (lo + hi) / 2.0;
    let size = 96;
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let mut boxes = Vec::new();
    for orbit in [
        Orbit::default(),
        Orbit {
            azimuth: 0.0,
            elevation: 0.0,
            distance: None,
        },
        Orbit {
            azimuth: -60.0,
            elevation: 70.0,
            distance: None,
        },
    ] {
        let view = View::framing_from(&model, size, size, orbit);
        if orbit == Orbit::default() {
            // From above and to the side.
            assert!(
                view.eye.y > center.y && view.eye.x > center.x,
                "{:?}",
                view.eye
            );
        }
        let image = render(&ctx, &model, &view, (size, size)).unwrap();
        let (x0, y0, x1, y1) = drawn_box(&image);
        let span = (x1 - x0 + 1).max(y1 - y0 + 1);
        assert!(
            span * 10 >= size * 7,
            "{orbit:?}: the model spans {span} of {size}"
        );
        assert!(
            x0 > 0 && y0 > 0 && x1 < size - 1 && y1 < size - 1,
            "{orbit:?}: the model touches the border: {:?}",
            (x0, y0, x1, y1)
        );
        boxes.push(span);
    }
    // A given distance is kept: twice as far, about half as large.
    let near = View::framing_from(&model, size, size, Orbit::default());
    let d = (near.eye - center).length();
    let far = View::framing_from(
        &model,
        size,
        size,
        Orbit {
            distance: Some(2.0 * d),
            ..Orbit::default()
        },
    );
    assert!(((far.eye - center).length() - 2.0 * d).abs() < 1e-3);
    let image = render(&ctx, &model, &far, (size, size)).unwrap();
    let (x0, y0, x1, y1) = drawn_box(&image);
    let span = (x1 - x0 + 1).max(y1 - y0 + 1);
    assert!(span * 10 < boxes[0] * 7, "{span} against {}", boxes[0]);
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn an_environment_lights_the_model_and_shows_behind_it() {
    use lanterna_passes::ibl::Environment;
    use lanterna_scene::view::Orbit;
    let path = write("env-quad.gltf", &quad(Some((5121, vec![0, 1, 2, 0, 2, 3]))));
    let model = load(&path).unwrap();
    let (sky, ground) = (Vec3::new(0.3, 0.5, 0.9), Vec3::new(0.6, 0.4, 0.1));
    let front = Orbit {
        azimuth: 0.0,
        elevation: 0.0,
        distance: Some(8.0),
    };
    let view = View::framing_from(&model, 64, 64, front)
        .with_environment(Environment::sky_ground(sky, ground));
    assert!(view.lights.is_empty(), "the environment is the light");
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Sync),
    )
    .unwrap();
    let log = ctx.validation_log();
    let image = render(&ctx, &model, &view, (64, 64)).unwrap();
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    lanterna_tests::golden::save_for_inspection("gltf-environment", &image);
    let want = |c: Vec3| [encode(c.x), encode(c.y), encode(c.z)];
    // Looking level: the sky above the horizon, the ground below it, the
    // quad (small at this distance) in the middle.
    for (x, y, c) in [(2, 2, sky), (61, 8, sky), (2, 61, ground), (60, 55, ground)] {
        let got = image.get_pixel(x, y).0;
        let w = want(c);
        for k in 0..3 {
            assert!(
                (got[k] as f32 - w[k]).abs() <= 2.0,
                "({x}, {y}): {got:?} vs {w:?}"
            );
        }
    }
    // The quad faces the eye: lit by the irradiance of the environment's
    // +Z hemisphere, half sky and half ground, not black.
    let mid = image.get_pixel(32, 32).0;
    assert!(mid[0] > 60 && mid[2] > 60, "{mid:?}");
}

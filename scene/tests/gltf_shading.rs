//! glTF shading as the Khronos Sample Renderer draws it, each model written
//! by the test: normal maps with generated and file tangents, anisotropic
//! filtering at grazing angles, KHR_materials_ior and _specular, MSAA and
//! alpha-to-coverage.

use lanterna::glam::Vec3;
use lanterna_scene::gltf_model::{base64, load};
use serde_json::{json, Value};

use crate::gltf_features::{doc, draw_model, encode, le, near, quad_doc, write, UNLIT, W};
use crate::support::view;

/// A quad facing +Z (uv (0,0) at its top left) with a uniform normal map
/// that tilts every normal toward tangent-space `(x, y)`, with tangents
/// from the file (`(1, 0, 0, 1)`: +u along +X) or generated (MikkTSpace).
fn normal_mapped(tilt: [f32; 2], file_tangents: bool) -> Value {
    let p = [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let n = [[0.0f32, 0.0, 1.0]; 4];
    let uv = [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let t = [[1.0f32, 0.0, 0.0, 1.0]; 4];
    let f = |v: &[f32]| le(v, |f: f32| f.to_le_bytes().to_vec());
    let mut bin = f(&p.concat());
    bin.extend(f(&n.concat()));
    bin.extend(f(&uv.concat()));
    bin.extend(le(&[0u16, 1, 2, 0, 2, 3], |i: u16| {
        i.to_le_bytes().to_vec()
    }));
    bin.extend([0u8; 4]); // align the tangents to 4
    bin.extend(f(&t.concat()));
    let mut d = doc(&bin, &[(0, 48), (48, 48), (96, 32), (128, 12), (144, 64)]);
    d["accessors"] = json!([
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        {"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC4"}
    ]);
    let mut attributes = json!({"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2});
    if file_tangents {
        attributes["TANGENT"] = json!(4);
    }
    d["meshes"] =
        json!([{"primitives": [{"attributes": attributes, "indices": 3, "material": 0}]}]);
    d["materials"] = json!([{
        "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0},
        "normalTexture": {"index": 0}
    }]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    // Tangent-space normal (x, y, z) stored as (x + 1) / 2 per channel.
    let z = (1.0 - tilt[0] * tilt[0] - tilt[1] * tilt[1]).sqrt();
    let texel = [tilt[0], tilt[1], z].map(|c| ((c + 1.0) / 2.0 * 255.0).round() as u8);
    let img = image::RgbImage::from_pixel(4, 4, image::Rgb(texel));
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    d["samplers"] = json!([{"magFilter": 9728, "minFilter": 9728}]);
    d["textures"] = json!([{"source": 0, "sampler": 0}]);
    d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    d
}

/// glTF's normal maps are right-handed with +Y toward the texture's top
/// (`bitangent = cross(normal, tangent.xyz) * w`): a map tilted toward
/// tangent +Y on a quad whose texture top is world +Y is lit brighter from
/// above than from below, and one tilted toward +X brighter from the right,
/// alike with the file's tangents and with generated (MikkTSpace) ones;
/// the generated ones had the opposite sign, turning bumps into dents
/// (NormalTangentTest).
#[test]
fn generated_and_file_tangents_tilt_normals_as_gltf_defines() {
    let lit = |doc: &Value, name: &str, toward: Vec3| {
        let model = load(&write(name, doc)).unwrap_or_else(|e| panic!("{e}"));
        let mut v = view();
        v.lights = vec![lanterna_passes::lighting::Light::Directional {
            toward: toward.normalize(),
            color: Vec3::ONE,
        }];
        v.ambient = lanterna_passes::lighting::Ambient::Constant(Vec3::ZERO);
        v.environment = None;
        draw_model(&model, &v).get_pixel(W / 2, W / 2).0[1] as i32
    };
    for (tilt, toward) in [([0.0, 0.6], Vec3::Y), ([0.6, 0.0], Vec3::X)] {
        let mut readings = Vec::new();
        for file_tangents in [true, false] {
            let d = normal_mapped(tilt, file_tangents);
            let name = format!("nm-{}-{}.gltf", tilt[0], file_tangents);
            let toward_tilt = lit(&d, &name, toward * 0.6 + Vec3::Z * 0.8);
            let away = lit(&d, &name, -toward * 0.6 + Vec3::Z * 0.8);
            assert!(
                toward_tilt > away + 60,
                "tilt {tilt:?}, file tangents {file_tangents}: lit toward the tilt {toward_tilt}, away {away}"
            );
            readings.push((toward_tilt, away));
        }
        let ((a, b), (c, e)) = (readings[0], readings[1]);
        assert!(
            (a - c).abs() <= 2 && (b - e).abs() <= 2,
            "file {readings:?} vs generated"
        );
    }
}

/// A floor of fine stripes (alternating across u) seen at a grazing
/// angle: with the glTF path's 16x anisotropic filtering the far stripes
/// keep their contrast, where isotropic mipmapping (the same sampler with
/// anisotropy off) blurs them to grey.
#[test]
fn textures_at_grazing_angles_stay_sharp_with_anisotropic_filtering() {
    // A floor in the XZ plane, 2 wide and 40 deep, the texture repeated
    // 4 times across and 80 times along.
    let p = [
        [-1.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, -40.0],
        [-1.0, 0.0, -40.0],
    ];
    let n = [[0.0f32, 1.0, 0.0]; 4];
    let uv = [[0.0f32, 0.0], [4.0, 0.0], [4.0, 80.0], [0.0, 80.0]];
    let f = |v: &[f32]| le(v, |f: f32| f.to_le_bytes().to_vec());
    let mut bin = f(&p.concat());
    bin.extend(f(&n.concat()));
    bin.extend(f(&uv.concat()));
    bin.extend(le(&[0u16, 2, 1, 0, 3, 2], |i: u16| {
        i.to_le_bytes().to_vec()
    }));
    let mut d = doc(&bin, &[(0, 48), (48, 48), (96, 32), (128, 12)]);
    d["accessors"] = json!([
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, 0.0, -40.0], "max": [1.0, 0.0, 0.0]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
    ]);
    d["meshes"] = json!([{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}]);
    d["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "extensions": {UNLIT: {}}, "doubleSided": true}]);
    d["extensionsUsed"] = json!([UNLIT]);
    d["nodes"] = json!([{"mesh": 0}]);
    d["scenes"] = json!([{"nodes": [0]}]);
    let stripes = image::RgbImage::from_fn(64, 64, |x, _| {
        if (x / 4) % 2 == 0 {
            image::Rgb([255, 255, 255])
        } else {
            image::Rgb([0, 0, 0])
        }
    });
    let mut png = Vec::new();
    stripes
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    d["textures"] = json!([{"source": 0}]);
    d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    let model = load(&write("stripes.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    let t = model.primitives[0].textures
        [lanterna_passes::lighting::TextureSlot::BaseColor as usize]
        .expect("a base colour texture");
    assert_eq!(
        t.sampler.max_anisotropy, 16,
        "on by default in the glTF path"
    );
    let mut iso = model.clone();
    iso.primitives[0].textures[lanterna_passes::lighting::TextureSlot::BaseColor as usize]
        .as_mut()
        .unwrap()
        .sampler
        .max_anisotropy = 1;
    let camera = lanterna_scene::Camera {
        eye: Vec3::new(0.0, 0.25, 1.0),
        target: Vec3::new(0.0, 0.0, -12.0),
        up: Vec3::Y,
        fov_degrees: 40.0,
        near: 0.05,
        far: 100.0,
    };
    let mut v = view();
    v.camera = camera;
    v.view_proj = camera.view_proj(1.0);
    v.eye = camera.eye;
    // Horizontal contrast over the floor (pairs of neighbours both on it,
    // so its silhouette against the black does not count).
    let contrast = |img: &image::RgbaImage| {
        let (mut sum, mut count) = (0u32, 0u32);
        for y in 0..W {
            for x in (W / 4)..(3 * W / 4) {
                let a = img.get_pixel(x, y).0[1] as i32;
                let b = img.get_pixel(x + 1, y).0[1] as i32;
                if a > 20 && b > 20 {
                    sum += a.abs_diff(b);
                    count += 1;
                }
            }
        }
        sum as f32 / count.max(1) as f32
    };
    let sharp_image = draw_model(&model, &v);
    let blurred_image = draw_model(&iso, &v);
    lanterna_tests::golden::save_for_inspection("anisotropic", &sharp_image);
    lanterna_tests::golden::save_for_inspection("isotropic", &blurred_image);
    let sharp = contrast(&sharp_image);
    let blurred = contrast(&blurred_image);
    assert!(
        sharp > 2.0 * blurred.max(1.0),
        "anisotropic {sharp:.1} against isotropic {blurred:.1} levels between neighbours"
    );
}

/// KHR_materials_ior and the factors of KHR_materials_specular: the
/// dielectric's f0 is `min(((ior − 1)/(ior + 1))² × specularColorFactor, 1)`
/// and its Fresnel runs from f0 × specularFactor to specularFactor, as the
/// Khronos renderer evaluates them. A rough dielectric quad head-on under a
/// white light matches the CPU twin within 2/255 for each, and a higher
/// ior reflects more; the extensions' numbers out of range are refused.
#[test]
fn ior_and_specular_change_the_dielectric_as_their_extensions_define() {
    use lanterna_passes::lighting::pbr_equations::shade_pbr;
    use lanterna_passes::lighting::{PbrMaterial, PbrSurface};
    let material = |ext: Value| {
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.3, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.35},
            "extensions": ext
        })
    };
    let cases = [
        ("ior-default.gltf", json!({}), 1.5, 1.0, Vec3::ONE),
        (
            "ior-2.5.gltf",
            json!({"KHR_materials_ior": {"ior": 2.5}}),
            2.5,
            1.0,
            Vec3::ONE,
        ),
        (
            "specular.gltf",
            json!({"KHR_materials_specular": {"specularFactor": 0.4, "specularColorFactor": [1.0, 0.5, 2.0]}}),
            1.5,
            0.4,
            Vec3::new(1.0, 0.5, 2.0),
        ),
    ];
    let mut greens = Vec::new();
    for (name, ext, ior, specular, specular_color) in cases {
        let mut d = quad_doc(0.0, material(ext));
        d["extensionsUsed"] = json!(["KHR_materials_ior", "KHR_materials_specular"]);
        let model = load(&write(name, &d)).unwrap_or_else(|e| panic!("{e}"));
        let m = &model.primitives[0].material;
        assert_eq!(
            (m.ior, m.specular, m.specular_color),
            (ior, specular, specular_color)
        );
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
        let want_values = PbrMaterial {
            ior,
            specular_color,
            ..PbrMaterial::default()
        };
        let mut cpu = PbrSurface::new(Vec3::new(0.2, 0.3, 0.6), 0.0, 0.35);
        cpu.f0_dielectric = want_values.f0_dielectric();
        cpu.specular_weight = specular;
        let v = view();
        let c = shade_pbr(Vec3::ZERO, Vec3::Z, v.eye, &v.lights, &cpu, &v.ambient);
        let want = [encode(c.x), encode(c.y), encode(c.z)];
        let got = draw_model(&model, &v).get_pixel(W / 2, W / 2).0;
        assert!(near(got, want, 2), "{name}: {got:?} against {want:?}");
        greens.push(got[1]);
    }
    assert!(
        greens[1] > greens[0] + 3,
        "a higher ior reflects more: {greens:?}"
    );
    for (ext, says) in [
        (
            json!({"KHR_materials_ior": {"ior": 0.5}}),
            "KHR_materials_ior.ior is 0.5",
        ),
        // Finite in JSON, infinite as the f32 the GPU reads.
        (
            json!({"KHR_materials_ior": {"ior": 1e39}}),
            "KHR_materials_ior.ior is 1e+39",
        ),
        (
            json!({"KHR_materials_specular": {"specularColorFactor": [1.0, 1e39, 1.0]}}),
            "specularColorFactor",
        ),
        (
            json!({"KHR_materials_specular": {"specularFactor": 2.0}}),
            "specularFactor is 2.0",
        ),
        (
            json!({"KHR_materials_specular": {"specularColorFactor": [1.0, -1.0, 1.0]}}),
            "specularColorFactor",
        ),
    ] {
        let e = load(&write("bad-ior.gltf", &quad_doc(0.0, material(ext)))).unwrap_err();
        assert!(
            e.to_string().contains(says) && e.to_string().contains("materials[0]"),
            "{e}"
        );
    }
}

/// The scene renderer with MSAA: a quad turned 30° about Z drawn with 4
/// samples a pixel (a multisampled colour and depth resolved into the
/// output, under synchronization validation) has edge pixels between the
/// quad and the black around it, where one sample a pixel has none; its
/// inside is the same in both.
#[test]
fn msaa_smooths_a_models_edges_and_keeps_its_inside() {
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0]}, "extensions": {UNLIT: {}}}),
    );
    d["extensionsUsed"] = json!([UNLIT]);
    d["nodes"] =
        json!([{"mesh": 0, "rotation": [0.0, 0.0, 0.2588, 0.9659], "scale": [0.6, 0.6, 1.0]}]);
    let model = load(&write("msaa.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    let partial =
        |img: &image::RgbaImage| img.pixels().filter(|p| p.0[1] > 5 && p.0[1] < 250).count();
    let one = draw_model(&model, &view());
    let four = draw_model(&model, &view().with_msaa(4));
    assert_eq!(partial(&one), 0);
    assert!(partial(&four) > 10, "{} edge pixels", partial(&four));
    assert_eq!(one.get_pixel(W / 2, W / 2), four.get_pixel(W / 2, W / 2));
}

/// Alpha-to-coverage: a MASK quad whose alpha ramps across it is cut at
/// the cutoff; with one sample a pixel the cut is hard (every pixel white
/// or black), under MSAA the renderer draws it with alpha-to-coverage and
/// the pixels at the cut are in between.
#[test]
fn masked_cut_outs_are_smoothed_by_alpha_to_coverage_under_msaa() {
    // Alpha rising along a diagonal, so the cut crosses pixels at every
    // offset.
    let ramp = image::RgbaImage::from_fn(64, 64, |x, y| {
        image::Rgba([255, 255, 255, ((x + y) * 255 / 126) as u8])
    });
    let mut png = Vec::new();
    ramp.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut d = quad_doc(
        0.0,
        json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
               "alphaMode": "MASK", "alphaCutoff": 0.5, "extensions": {UNLIT: {}}}),
    );
    d["extensionsUsed"] = json!([UNLIT]);
    d["samplers"] = json!([{"magFilter": 9729, "minFilter": 9729}]);
    d["textures"] = json!([{"source": 0, "sampler": 0}]);
    d["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64(&png))}]);
    let model = load(&write("a2c.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    let row = |img: &image::RgbaImage| -> Vec<u8> {
        (0..W).map(|x| img.get_pixel(x, W / 2).0[1]).collect()
    };
    let hard = row(&draw_model(&model, &view()));
    let soft = row(&draw_model(&model, &view().with_msaa(4)));
    let between = |r: &[u8]| r.iter().filter(|&&v| v > 5 && v < 250).count();
    assert_eq!(between(&hard), 0, "{hard:?}");
    assert!(between(&soft) >= 1, "{soft:?}");
    // The cut is at the same place: white from the middle on in both.
    assert_eq!(hard[W as usize - 2], soft[W as usize - 2]);
    assert_eq!(hard[1], soft[1]);
}

//! The layered KHR_materials extensions: KHR_materials_clearcoat's white
//! GGX lobe over a sphere, every pixel checked against the CPU
//! evaluation of the extension's layering (pbr_equations), and a clearcoat in a
//! white furnace still returning the environment; KHR_materials_transmission's
//! thin wall over a red quad, checked the same way.

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_equations::{
    shade_pbr, shade_pbr_over, Clearcoat, PbrSurface, Transmission,
};
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::gltf_model::load;
use serde_json::{json, Value};

use crate::gltf_features::{doc, draw_model, encode, largest_off, le, write, W};
use crate::support::view;

/// A unit sphere (48 × 24, positions and normals) as mesh 0 with
/// `material`.
pub(crate) fn sphere_doc(material: Value) -> Value {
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
pub(crate) fn worst(
    image: &image::RgbaImage,
    m: &PbrSurface,
    lights: &[Light],
    ambient: &Ambient,
) -> u8 {
    let eye = view().eye;
    largest_off(image, |x, y| {
        // Well inside the outline: the tessellated rim and its normals
        // differ from a sphere's.
        let r2 = x * x + y * y;
        (r2 <= 0.8 * 0.8).then(|| {
            let n = Vec3::new(x, y, (1.0 - r2).sqrt());
            shade_pbr(n, n, eye, lights, m, ambient)
        })
    })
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
    let mut m = PbrSurface::new(Vec3::new(0.2, 0.4, 0.8), 0.0, 0.7);
    m.clearcoat = Some(Clearcoat {
        factor: 1.0,
        roughness: 0.3,
        f0: 0.04,
    });
    let off = worst(&image, &m, &lights, &ambient);
    assert!(off <= 3, "clearcoat: {off} levels from the CPU");
    // Without the layer the CPU is far off: the test sees the coat.
    let bare = PbrSurface {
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
fn clearcoat_factors_outside_zero_to_one_are_refused() {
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
}

#[test]
fn a_transmissive_surface_shows_the_scene_behind_it_as_the_extension_defines() {
    // A rough white transmissive quad at z = 0 over an unlit red one at
    // z = -0.5 that fills the view.
    let glass = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.4},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}
    });
    let mut d = crate::gltf_features::quad_doc(0.0, glass);
    d["extensionsUsed"] = json!(["KHR_materials_transmission", crate::gltf_features::UNLIT]);
    d["materials"].as_array_mut().unwrap().push(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.0, 0.0, 1.0]},
        "extensions": {crate::gltf_features::UNLIT: {}}
    }));
    let mut back = d["meshes"][0].clone();
    back["primitives"][0]["material"] = json!(1);
    d["meshes"].as_array_mut().unwrap().push(back);
    d["nodes"] = json!([{"mesh": 0}, {"mesh": 1, "translation": [0.0, 0.0, -0.5]}]);
    d["scenes"] = json!([{"nodes": [0, 1]}]);
    let model = load(&write("transmission.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let lights = vec![
        Light::Directional {
            toward: Vec3::new(0.3, 0.2, -1.0).normalize(),
            color: Vec3::splat(0.5),
        },
        Light::Directional {
            toward: Vec3::new(0.2, 0.3, 1.0).normalize(),
            color: Vec3::splat(0.3),
        },
    ];
    let ambient = Ambient::Constant(Vec3::splat(0.2));
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-transmission", &image);
    let mut m = PbrSurface::new(Vec3::splat(0.9), 0.0, 0.4);
    m.transmission = Some(Transmission::thin(1.0, 1.5));
    let off = |m: &PbrSurface| {
        largest_off(&image, |x, y| {
            Some(shade_pbr_over(
                Vec3::new(x, y, 0.0),
                Vec3::Z,
                v.eye,
                &lights,
                m,
                &ambient,
                Vec3::X,
            ))
        })
    };
    assert!(
        off(&m) <= 2,
        "transmission: {} levels from the CPU",
        off(&m)
    );
    // Under MSAA the two passes continue one multisampled image: the same
    // picture inside (the quads' edges lie outside the view).
    let msaa = draw_model(&model, &v.clone().with_msaa(4));
    let (a, b) = (image.get_pixel(16, 16).0, msaa.get_pixel(16, 16).0);
    assert!((0..3).all(|k| a[k].abs_diff(b[k]) <= 1), "{a:?} {b:?}");
    // Opaque, the same quad would hide the red: the test sees through.
    let opaque = PbrSurface {
        transmission: None,
        ..m
    };
    assert!(off(&opaque) > 40);
}

/// A clear quad at z = 0 whose normals (returned) lean toward +x, 1 thick
/// (attenuation distance 1, colour `attenuation`), over an unlit `left`
/// half and `right` half at z = -1.5, with KHR_materials_dispersion's
/// `dispersion` when more than 0.
fn volume_doc(
    attenuation: [f32; 3],
    (left, right): ([f32; 3], [f32; 3]),
    dispersion: f32,
) -> (Value, Vec3) {
    // A clear quad at z = 0 whose normals lean toward +x, 1 thick, over a
    // red left half and a blue right half at z = -2.
    let n = Vec3::new(0.5, 0.0, 1.0).normalize();
    let mut glass = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {
            "KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationDistance": 1.0, "attenuationColor": attenuation}
        }
    });
    if dispersion > 0.0 {
        glass["extensions"]["KHR_materials_dispersion"] = json!({"dispersion": dispersion});
    }
    let mut d = crate::gltf_features::quad_doc(0.0, glass);
    d["extensionsUsed"] = json!([
        "KHR_materials_transmission",
        "KHR_materials_volume",
        "KHR_materials_dispersion",
        crate::gltf_features::UNLIT
    ]);
    // The quad's normals (accessor 1, bufferView 1) lean: a second buffer.
    let normals: Vec<u8> = (0..4)
        .flat_map(|_| n.to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    let at = d["buffers"].as_array().unwrap().len();
    d["buffers"].as_array_mut().unwrap().push(json!({
        "byteLength": normals.len(),
        "uri": format!("data:application/octet-stream;base64,{}", lanterna_scene::gltf_model::base64(&normals))
    }));
    d["bufferViews"][1] = json!({"buffer": at, "byteOffset": 0, "byteLength": normals.len()});
    for rgb in [left, right] {
        d["materials"].as_array_mut().unwrap().push(json!({
            "pbrMetallicRoughness": {"baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0]},
            "extensions": {crate::gltf_features::UNLIT: {}}
        }));
    }
    let mut meshes = vec![d["meshes"][0].clone()];
    for k in [1, 2] {
        let mut back = d["meshes"][0].clone();
        back["primitives"][0]["material"] = json!(k);
        meshes.push(back);
    }
    d["meshes"] = json!(meshes);
    d["nodes"] = json!([
        {"mesh": 0},
        {"mesh": 1, "translation": [-0.5, 0.0, -1.5], "scale": [0.5, 1.0, 1.0]},
        {"mesh": 2, "translation": [0.5, 0.0, -1.5], "scale": [0.5, 1.0, 1.0]}
    ]);
    d["scenes"] = json!([{"nodes": [0, 1, 2]}]);
    (d, n)
}

#[test]
fn a_volume_refracts_the_scene_behind_and_attenuates_it_by_beers_law() {
    // A clear quad at z = 0 whose normals lean toward +x, 1 thick, over a
    // red left half and a blue right half at z = -1.5.
    let (d, n) = volume_doc([0.5, 1.0, 1.0], ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]), 0.0);
    let model = load(&write("volume.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let ambient = Ambient::Constant(Vec3::splat(0.2));
    let mut v = view();
    v.lights.clear();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-volume", &image);
    let mut m = PbrSurface::new(Vec3::ONE, 0.0, 0.0);
    let tr = Transmission {
        thickness: 1.0,
        attenuation_distance: 1.0,
        attenuation_color: Vec3::new(0.5, 1.0, 1.0),
        ..Transmission::thin(1.0, 1.5)
    };
    m.transmission = Some(tr);
    let ray = tr.ray(n, Vec3::Z);
    // Refracted toward -x: the exit lies ray.x to the side.
    assert!(ray.x < -0.1, "{ray}");
    let mut worst = 0u8;
    let mut red_columns = 0usize;
    for i in 0..W {
        let x = (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0;
        let exit = x + ray.x;
        if exit < 0.0 && image.get_pixel(i, W / 2).0[0] > image.get_pixel(i, W / 2).0[2] {
            red_columns += 1;
        }
        // Pixels whose exit is within a texel of the colours' border, or
        // outside the image, sample a blend: skipped.
        if exit.abs() < 1.5 / (W as f32 / 2.0) || exit.abs() > 1.0 - 1.0 / W as f32 {
            continue;
        }
        let behind = if exit < 0.0 { Vec3::X } else { Vec3::Z };
        for j in 0..W {
            let y = 1.0 - (j as f32 + 0.5) / (W as f32 / 2.0);
            let want = shade_pbr_over(Vec3::new(x, y, 0.0), n, v.eye, &[], &m, &ambient, behind);
            let got = image.get_pixel(i, j).0;
            for k in 0..3 {
                worst = worst.max(got[k].abs_diff(encode(want[k])));
            }
        }
    }
    assert!(worst <= 2, "volume: {worst} levels from the CPU");
    // Without refraction half the columns (16) would be red.
    let want_red = (0..W)
        .filter(|&i| (i as f32 + 0.5) / (W as f32 / 2.0) - 1.0 + ray.x < 0.0)
        .count();
    // (The border column samples a blend of the two.)
    assert!(
        want_red >= 18 && red_columns.abs_diff(want_red) <= 1,
        "{red_columns} red columns, want {want_red}"
    );
}

#[test]
fn dispersion_spreads_the_channels_through_a_volume_into_fringes() {
    // White left, black right: through the volume each channel's border
    // moves by its own index, so colour fringes appear only with
    // dispersion.
    let fringes = |dispersion: f32| {
        let (d, _) = volume_doc(
            [1.0, 1.0, 1.0],
            ([1.0, 1.0, 1.0], [0.0, 0.0, 0.0]),
            dispersion,
        );
        let name = format!("dispersion-{dispersion}.gltf");
        let model = load(&write(&name, &d)).unwrap_or_else(|e| panic!("{e}"));
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
        let mut v = view();
        v.lights.clear();
        v.ambient = Ambient::Constant(Vec3::splat(0.2));
        let image = draw_model(&model, &v);
        lanterna_tests::golden::save_for_inspection(
            &format!("gltf-dispersion-{dispersion}"),
            &image,
        );
        (0..W)
            .filter(|&i| {
                let p = image.get_pixel(i, W / 2).0;
                p[0].abs_diff(p[2]) > 100
            })
            .count()
    };
    assert_eq!(fringes(0.0), 0);
    // (ior - 1) 0.025 x 20 = 0.25: the red channel at 1.25, blue at 1.75.
    assert!(fringes(20.0) >= 2, "{}", fringes(20.0));
}

#[test]
fn volume_and_dispersion_numbers_outside_their_ranges_are_refused() {
    for (k, (ext, value, said)) in [
        (
            "KHR_materials_volume",
            json!({"thicknessFactor": -1.0}),
            "thicknessFactor is -1.0",
        ),
        (
            "KHR_materials_volume",
            json!({"attenuationDistance": 0.0}),
            "attenuationDistance is 0.0",
        ),
        (
            "KHR_materials_volume",
            json!({"attenuationColor": [2.0, 0.0, 0.0]}),
            "attenuationColor",
        ),
        (
            "KHR_materials_dispersion",
            json!({"dispersion": -1.0}),
            "dispersion is -1.0",
        ),
        (
            "KHR_materials_transmission",
            json!({"transmissionFactor": 2.0}),
            "transmissionFactor is 2.0",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let d = sphere_doc(json!({"extensions": {ext: value}}));
        let name = format!("bad-volume-{k}.gltf");
        let e = load(&write(&name, &d)).unwrap_err().to_string();
        assert!(
            e.contains(&name)
                && e.contains(&format!("materials[0].extensions.{ext}."))
                && e.contains(said),
            "{e}"
        );
    }
}

#[test]
fn diffuse_transmission_lights_a_surface_from_behind_as_the_extension_defines() {
    // A red quad that lets 0.7 of its diffuse light through, green, lit by
    // a light behind it and one in front, under a sky brighter below.
    let d = crate::gltf_features::quad_doc(
        0.0,
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6},
            "extensions": {"KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.7, "diffuseTransmissionColorFactor": [0.2, 0.9, 0.3]}}
        }),
    );
    let model = load(&write("diffuse-transmission.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    let lights = vec![
        Light::Directional {
            toward: Vec3::new(0.2, 0.1, -1.0).normalize(),
            color: Vec3::splat(0.6),
        },
        Light::Directional {
            toward: Vec3::new(-0.3, 0.2, 1.0).normalize(),
            color: Vec3::splat(0.3),
        },
    ];
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.1, 0.1, 0.2),
        down: Vec3::new(0.5, 0.4, 0.3),
        direction: Vec3::Z,
    };
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-diffuse-transmission", &image);
    let mut m = PbrSurface::new(Vec3::new(0.8, 0.1, 0.1), 0.0, 0.6);
    m.diffuse_transmission = Some((0.7, Vec3::new(0.2, 0.9, 0.3)));
    let worst = |m: &PbrSurface| {
        largest_off(&image, |x, y| {
            Some(shade_pbr(
                Vec3::new(x, y, 0.0),
                Vec3::Z,
                v.eye,
                &lights,
                m,
                &ambient,
            ))
        })
    };
    assert!(
        worst(&m) <= 2,
        "diffuse transmission: {} levels from the CPU",
        worst(&m)
    );
    let opaque = PbrSurface {
        diffuse_transmission: None,
        ..m
    };
    assert!(worst(&opaque) > 20, "{}", worst(&opaque));
}

#[test]
fn a_sheen_lays_the_charlie_lobe_over_a_sphere_and_takes_its_energy() {
    use lanterna_passes::lighting::pbr_equations::sheen_albedo;
    // The lobe's albedo is a fraction of the light, more at grazing.
    for r in [0.2, 0.5, 1.0] {
        let (head_on, grazing) = (sheen_albedo(1.0, r), sheen_albedo(0.1, r));
        assert!(
            (0.0..=1.0).contains(&head_on) && (0.0..=1.0).contains(&grazing) && grazing > head_on,
            "r {r}: {head_on} {grazing}"
        );
    }
    let model = load(&write(
        "sheen.gltf",
        &sphere_doc(json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.1, 0.3, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8},
            "extensions": {"KHR_materials_sheen": {"sheenColorFactor": [1.0, 0.6, 0.3], "sheenRoughnessFactor": 0.5}}
        })),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let lights = vec![Light::Directional {
        toward: Vec3::new(-0.4, 0.5, 0.7).normalize(),
        color: Vec3::splat(0.7),
    }];
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.3, 0.35),
        down: Vec3::new(0.1, 0.08, 0.05),
        direction: Vec3::Y,
    };
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-sheen", &image);
    let mut m = PbrSurface::new(Vec3::new(0.1, 0.1, 0.3), 0.0, 0.8);
    m.sheen = Some((Vec3::new(1.0, 0.6, 0.3), 0.5));
    let off = worst(&image, &m, &lights, &ambient);
    assert!(off <= 3, "sheen: {off} levels from the CPU");
    let bare = PbrSurface { sheen: None, ..m };
    assert!(worst(&image, &bare, &lights, &ambient) > 20);
}

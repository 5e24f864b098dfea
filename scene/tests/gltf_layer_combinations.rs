//! The KHR_materials layers together, each light through all of them as
//! the Khronos renderer sums it: a sheen under a clearcoat, a film, a sheen
//! and a clearcoat at once, and a sheen over light let through from behind,
//! every pixel against the CPU twin's layering, each layer dropped on the
//! CPU seen.

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_equations::{shade_pbr, Clearcoat, PbrSurface};
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::gltf_model::load;
use serde_json::{json, Value};

use crate::gltf_features::{draw_model, largest_off, write};
use crate::gltf_layers::{sphere_doc, worst};
use crate::support::view;

/// Draws a sphere of `material` (the glTF JSON) under `lights` and
/// `ambient`, and checks it against `m` shaded on the CPU (within 3 levels
/// inside the outline) and against each of `partials` (`m` with one layer
/// dropped: more than 10 levels off, so the test sees that layer).
fn check_layered_sphere(
    name: &str,
    material: Value,
    (lights, ambient): (&[Light], Ambient),
    m: &PbrSurface,
    partials: &[(&str, PbrSurface)],
) {
    let model = load(&write(&format!("{name}.gltf"), &sphere_doc(material)))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let mut v = view();
    v.lights = lights.to_vec();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection(&format!("gltf-{name}"), &image);
    let off = worst(&image, m, lights, &ambient);
    assert!(off <= 3, "{name}: {off} levels from the CPU");
    for (what, partial) in partials {
        let off = worst(&image, partial, lights, &ambient);
        assert!(
            off > 10,
            "{name} {what}: only {off} levels off, the test does not see that layer"
        );
    }
}

/// Layers together, not only each alone (issue 34): a sheen and a
/// clearcoat on one material, every pixel against the CPU twin's layering
/// of both; dropping either layer on the CPU is far off.
#[test]
fn a_sheen_under_a_clearcoat_matches_the_cpu_layering_of_both() {
    let lights = [Light::Directional {
        toward: Vec3::new(0.5, 0.4, 0.75).normalize(),
        color: Vec3::splat(0.9),
    }];
    let mut m = PbrSurface::new(Vec3::new(0.3, 0.1, 0.1), 0.0, 0.7);
    m.sheen = Some((Vec3::new(0.4, 0.8, 0.6), 0.4));
    m.clearcoat = Some(Clearcoat {
        factor: 0.8,
        roughness: 0.25,
        f0: 0.04,
    });
    check_layered_sphere(
        "sheen-clearcoat",
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.1, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.7},
            "extensions": {
                "KHR_materials_sheen": {"sheenColorFactor": [0.4, 0.8, 0.6], "sheenRoughnessFactor": 0.4},
                "KHR_materials_clearcoat": {"clearcoatFactor": 0.8, "clearcoatRoughnessFactor": 0.25}
            }
        }),
        (&lights, Ambient::Constant(Vec3::splat(0.2))),
        &m,
        &[
            ("without the sheen", PbrSurface { sheen: None, ..m }),
            (
                "without the clearcoat",
                PbrSurface {
                    clearcoat: None,
                    ..m
                },
            ),
        ],
    );
}

/// Three layers on one sphere, in the Khronos renderer's order: a thin
/// film on the base, a sheen over it, a clearcoat over both; each
/// dropped on the CPU is seen.
#[test]
fn a_film_a_sheen_and_a_clearcoat_together_match_the_cpu_layering_of_all_three() {
    let lights = [
        Light::Directional {
            toward: Vec3::new(0.4, 0.5, 0.75).normalize(),
            color: Vec3::splat(0.8),
        },
        Light::Directional {
            toward: Vec3::new(-0.7, -0.2, 0.6).normalize(),
            color: Vec3::new(0.2, 0.3, 0.4),
        },
    ];
    let mut m = PbrSurface::new(Vec3::new(0.2, 0.3, 0.5), 0.4, 0.45);
    m.iridescence = Some((0.9, 1.4, 480.0));
    m.sheen = Some((Vec3::new(0.7, 0.5, 0.3), 0.6));
    m.clearcoat = Some(Clearcoat {
        factor: 0.6,
        roughness: 0.2,
        f0: 0.04,
    });
    check_layered_sphere(
        "film-sheen-clearcoat",
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.3, 0.5, 1.0], "metallicFactor": 0.4, "roughnessFactor": 0.45},
            "extensions": {
                "KHR_materials_iridescence": {"iridescenceFactor": 0.9, "iridescenceIor": 1.4, "iridescenceThicknessMaximum": 480.0},
                "KHR_materials_sheen": {"sheenColorFactor": [0.7, 0.5, 0.3], "sheenRoughnessFactor": 0.6},
                "KHR_materials_clearcoat": {"clearcoatFactor": 0.6, "clearcoatRoughnessFactor": 0.2}
            }
        }),
        (&lights, Ambient::Constant(Vec3::splat(0.25))),
        &m,
        &[
            (
                "without the film",
                PbrSurface {
                    iridescence: None,
                    ..m
                },
            ),
            ("without the sheen", PbrSurface { sheen: None, ..m }),
            (
                "without the clearcoat",
                PbrSurface {
                    clearcoat: None,
                    ..m
                },
            ),
        ],
    );
}

/// A sheen takes its energy from every layer beneath it, light by light,
/// as the Khronos renderer sums them in one loop: over a quad letting
/// light through from behind, the light behind is dimmed by the sheen's
/// scaling too (scaling only the quad's own BRDF, as the layers were once
/// summed one at a time, leaves it undimmed and is far off).
#[test]
fn a_sheen_over_diffuse_transmission_dims_the_light_from_behind_too() {
    let d = crate::gltf_features::quad_doc(
        0.0,
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.2, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6},
            "extensions": {
                "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.8, "diffuseTransmissionColorFactor": [0.3, 0.9, 0.4]},
                "KHR_materials_sheen": {"sheenColorFactor": [1.0, 1.0, 1.0], "sheenRoughnessFactor": 0.5}
            }
        }),
    );
    let model =
        load(&write("sheen-diffuse-transmission.gltf", &d)).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    // A strong light behind the quad, a weak one in front.
    let lights = vec![
        Light::Directional {
            toward: Vec3::new(0.3, 0.2, -1.0).normalize(),
            color: Vec3::splat(0.9),
        },
        Light::Directional {
            toward: Vec3::new(-0.2, 0.3, 1.0).normalize(),
            color: Vec3::splat(0.2),
        },
    ];
    let ambient = Ambient::Constant(Vec3::splat(0.05));
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-sheen-diffuse-transmission", &image);
    let mut m = PbrSurface::new(Vec3::new(0.7, 0.2, 0.2), 0.0, 0.6);
    m.diffuse_transmission = Some((0.8, Vec3::new(0.3, 0.9, 0.4)));
    m.sheen = Some((Vec3::ONE, 0.5));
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
    let off = worst(&m);
    assert!(
        off <= 2,
        "sheen over diffuse transmission: {off} levels from the CPU"
    );
    let bare = PbrSurface { sheen: None, ..m };
    assert!(worst(&bare) > 10, "the sheen shows: {}", worst(&bare));
}

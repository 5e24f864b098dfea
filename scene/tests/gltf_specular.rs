//! The KHR_materials extensions that reshape the specular reflection:
//! KHR_materials_iridescence's thin film on a sphere and
//! KHR_materials_anisotropy's stretched lobe on a quad, every pixel checked
//! against the CPU evaluation of the extension as the Khronos renderer
//! draws it (the anisotropic grain's handedness included); the film
//! colouring the reflection by its thickness; their number ranges.

use lanterna::glam::Vec3;
use lanterna_passes::lighting::pbr_equations::{shade_pbr, thin_film_fresnel, PbrSurface};
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::gltf_model::load;
use serde_json::json;

use crate::gltf_features::{draw_model, largest_off, write};
use crate::gltf_layers::sphere_doc;
use crate::support::view;

#[test]
fn a_film_colours_the_reflection_by_its_thickness() {
    // At normal incidence a 400 nm film's Fresnel differs by channel, and
    // the colour moves with the thickness; no channel is negative.
    let f = thin_film_fresnel(1.0, 1.3, 1.0, 400.0, Vec3::splat(0.04));
    assert!(f.max_element() - f.min_element() > 0.02, "{f}");
    let g = thin_film_fresnel(1.0, 1.3, 1.0, 250.0, Vec3::splat(0.04));
    assert!((f - g).abs().max_element() > 0.02, "{f} {g}");
    for d in [100.0, 300.0, 500.0, 800.0] {
        for cos in [1.0, 0.5, 0.1] {
            let h = thin_film_fresnel(1.0, 1.3, cos, d, Vec3::new(0.9, 0.6, 0.3));
            assert!(h.min_element() >= 0.0 && h.is_finite(), "{d} {cos}: {h}");
        }
    }
}

#[test]
fn an_iridescent_sphere_is_lit_as_the_extension_defines() {
    let model = load(&write(
        "iridescence.gltf",
        &sphere_doc(json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.3, 0.3, 1.0], "metallicFactor": 0.3, "roughnessFactor": 0.4},
            "extensions": {"KHR_materials_iridescence": {"iridescenceFactor": 1.0, "iridescenceIor": 1.4, "iridescenceThicknessMaximum": 550.0}}
        })),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let lights = vec![Light::Directional {
        toward: Vec3::new(0.3, 0.5, 0.8).normalize(),
        color: Vec3::splat(0.8),
    }];
    let ambient = Ambient::Constant(Vec3::splat(0.3));
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-iridescence", &image);
    let mut m = PbrSurface::new(Vec3::splat(0.3), 0.3, 0.4);
    m.iridescence = Some((1.0, 1.4, 550.0));
    let worst = |m: &PbrSurface| crate::gltf_layers::worst(&image, m, &lights, &ambient);
    assert!(
        worst(&m) <= 3,
        "iridescence: {} levels from the CPU",
        worst(&m)
    );
    let plain = PbrSurface {
        iridescence: None,
        ..m
    };
    assert!(worst(&plain) > 10, "the film shows: {}", worst(&plain));
}

#[test]
fn iridescence_numbers_outside_their_ranges_are_refused() {
    for (k, (value, said)) in [
        (
            json!({"iridescenceFactor": 1.5}),
            "iridescenceFactor is 1.5",
        ),
        (json!({"iridescenceIor": 0.5}), "iridescenceIor is 0.5"),
        (
            json!({"iridescenceThicknessMaximum": -1.0}),
            "iridescenceThicknessMaximum is -1.0",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let d = sphere_doc(json!({"extensions": {"KHR_materials_iridescence": value}}));
        let name = format!("bad-iridescence-{k}.gltf");
        let e = load(&write(&name, &d)).unwrap_err().to_string();
        assert!(e.contains(&name) && e.contains(said), "{e}");
    }
}

#[test]
fn an_anisotropic_metal_stretches_its_highlight_along_the_turned_tangent() {
    // The quad's uvs run +x (u) and -y (v): its tangent is +x and its
    // bitangent +y (glTF's points up the texture, toward smaller v), so the
    // grain turned counter-clockwise by 0.5 rad is (cos 0.5, sin 0.5, 0).
    let rotation = 0.5f32;
    let doc = crate::gltf_features::quad_doc(
        0.0,
        json!({
            "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.5},
            "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": 0.8, "anisotropyRotation": rotation}}
        }),
    );
    let model = load(&write("anisotropy.gltf", &doc)).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let lights = vec![Light::Point {
        position: Vec3::new(0.2, 0.1, 0.6),
        color: Vec3::splat(0.15),
        range: 100.0,
    }];
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.6, 0.5, 0.4),
        down: Vec3::new(0.1, 0.1, 0.2),
        direction: Vec3::X,
    };
    let mut v = view();
    v.lights = lights.clone();
    v.ambient = ambient;
    let image = draw_model(&model, &v);
    lanterna_tests::golden::save_for_inspection("gltf-anisotropy", &image);
    let mut m = PbrSurface::new(Vec3::splat(0.8), 1.0, 0.5);
    m.anisotropy = Some((0.8, Vec3::new(rotation.cos(), rotation.sin(), 0.0)));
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
        worst(&m) <= 3,
        "anisotropy: {} levels from the CPU",
        worst(&m)
    );
    // The grain the other way round (the bitangent's sign flipped) is far
    // off: the test sees the frame's handedness.
    let mirrored = PbrSurface {
        anisotropy: Some((0.8, Vec3::new(rotation.cos(), -rotation.sin(), 0.0))),
        ..m
    };
    assert!(worst(&mirrored) > 10, "{}", worst(&mirrored));
    let isotropic = PbrSurface {
        anisotropy: None,
        ..m
    };
    assert!(worst(&isotropic) > 10, "{}", worst(&isotropic));
}

#[test]
fn anisotropy_numbers_outside_their_ranges_are_refused() {
    for (k, (value, said)) in [
        (
            json!({"anisotropyStrength": 1.5}),
            "anisotropyStrength is 1.5",
        ),
        (json!({"anisotropyRotation": 1e39}), "anisotropyRotation is"),
    ]
    .into_iter()
    .enumerate()
    {
        let d = sphere_doc(json!({"extensions": {"KHR_materials_anisotropy": value}}));
        let name = format!("bad-anisotropy-{k}.gltf");
        let e = load(&write(&name, &d)).unwrap_err().to_string();
        assert!(e.contains(&name) && e.contains(said), "{e}");
    }
}

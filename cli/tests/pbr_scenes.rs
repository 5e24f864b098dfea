//! Scene files with metallic–roughness materials (`model = "pbr"`):
//! shaded as docs/lighting.md writes it, and misplaced fields refused where they
//! stand.

use std::path::Path;

use lanterna_scene::{parse, SceneError};

fn err(text: &str) -> SceneError {
    parse(Path::new("scene.toml"), text).unwrap_err()
}

const PBR: &str = r#"[output]
width = 64
height = 64

[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]

[[lights]]
type = "directional"
toward = [0.3, 0.4, 0.866]
color = [1.0, 1.0, 1.0]

[ambient]
model = "constant"
color = [0.2, 0.2, 0.2]

[materials.gold]
model = "pbr"
base_color = [0.9, 0.6, 0.2]
metallic = 1.0
roughness = 0.4

[materials.matte]
diffuse = [0.5, 0.5, 0.5]

[meshes.ball]
shape = "sphere"
radius = 1.0
segments = 96
rings = 48

[[instances]]
mesh = "ball"
material = "gold"
"#;

#[test]
fn a_pbr_material_in_a_scene_file_is_shaded_as_spec_md_writes_it() {
    use lanterna::glam::Vec3;
    use lanterna_passes::lighting::pbr_equations::shade_pbr;
    use lanterna_passes::lighting::{Ambient, Light, PbrSurface};
    let scene = parse(Path::new("pbr.toml"), PBR).unwrap();
    assert!(scene.pbr_materials.contains_key("gold") && scene.materials.contains_key("matte"));
    let ctx = lanterna::Context::new().unwrap();
    let log = ctx.validation_log();
    let image = lanterna_scene::render(&ctx, &scene).unwrap();
    drop(ctx);
    log.check_clean().unwrap();
    let m = PbrSurface::new(Vec3::new(0.9, 0.6, 0.2), 1.0, 0.4);
    let lights = [Light::Directional {
        toward: Vec3::new(0.3, 0.4, 0.866).normalize(),
        color: Vec3::ONE,
    }];
    // Each pixel near the centre against the CPU at the point of the unit
    // sphere its centre's ray meets (the highlight moves fast with n).
    let inverse = scene.view_proj.inverse();
    let eye = scene.eye;
    for (px, py) in [(32, 32), (36, 28), (28, 38), (40, 40)] {
        let ndc = |v: u32| (v as f32 + 0.5) / 32.0 - 1.0;
        let far = inverse.project_point3(Vec3::new(ndc(px), ndc(py), 1.0));
        let dir = (far - eye).normalize();
        // |eye + t dir| = 1, the nearer root.
        let b = eye.dot(dir);
        let t = -b - (b * b - (eye.length_squared() - 1.0)).sqrt();
        let x = eye + dir * t;
        let c = shade_pbr(x, x, eye, &lights, &m, &Ambient::Constant(Vec3::splat(0.2)));
        let got = image.get_pixel(px, py).0;
        for k in 0..3 {
            let want = (c[k] * 255.0).round();
            assert!(
                (got[k] as f32 - want).abs() <= 3.0,
                "pixel ({px}, {py}) channel {k}: {got:?} against {c}"
            );
        }
    }
    // Misused fields are errors that say which model takes what.
    let e = err(&PBR.replace("base_color = [0.9, 0.6, 0.2]", "diffuse = [0.9, 0.6, 0.2]"));
    assert!(e.message.contains("'diffuse' is a Phong field"), "{e}");
    assert!(e.line > 0, "{e}");
    let e = err(&PBR.replace("metallic = 1.0", "metallic = 1.5"));
    assert!(e.message.contains("metallic"), "{e}");
    let e = err(&PBR.replace("model = \"pbr\"", "model = \"toon\""));
    assert!(e.message.contains("unknown model 'toon'"), "{e}");
    let e = err(&PBR.replace(
        "[materials.matte]\ndiffuse",
        "[materials.matte]\nroughness = 0.5\ndiffuse",
    ));
    assert!(e.message.contains("belongs to model = \"pbr\""), "{e}");
}

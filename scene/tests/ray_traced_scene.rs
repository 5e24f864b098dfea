//! Ray-traced light in the scene renderer (issue 31), from scene files
//! (`[ray_tracing]`): a metallic–roughness ball over a metallic–roughness
//! floor, drawn by `SceneRenderer` under synchronization validation.
//! - Shadows: where a CPU ray-cast toward the sun meets the ball, the
//!   floor is exactly the floor drawn without the sun; elsewhere exactly
//!   the floor drawn without shadows (within 2/255, away from the
//!   shadow's edge and the ball's silhouette).
//! - Ambient occlusion: the floor with occlusion over the floor without is
//!   the closed form of a sphere's cap, 1 − (r/d)² cos θ.
//! - A Khronos model (OrientationTest) with both on, looked at, and the
//!   settings' hostile values refused by line.

use std::path::{Path, PathBuf};

use lanterna::glam::{Vec3, Vec4};
use lanterna::Validation;
use lanterna_tests::{save_for_inspection, try_with_context};

const W: u32 = 160;
const H: u32 = 120;
const CENTRE: Vec3 = Vec3::new(0.0, 1.0, 0.0);
const RADIUS: f32 = 0.5;

/// The scene: the ball, the floor (8 × 8 at y = 0), the camera above and
/// to the side; `sun` the directional light or none, `traced` the
/// `[ray_tracing]` table's lines, `ambient` the constant ambient.
fn scene_file(name: &str, sun: bool, ambient: f32, traced: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-ray-traced-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lights = if sun {
        "[[lights]]\ntype = \"directional\"\ntoward = [0.4, 1.0, 0.2]\ncolor = [1.0, 1.0, 1.0]\n"
    } else {
        ""
    };
    let text = format!(
        r#"
[output]
width = {W}
height = {H}

[camera]
eye = [2.5, 4.0, 4.5]
target = [0.0, 0.3, 0.0]

{lights}
[ambient]
model = "constant"
color = [{ambient}, {ambient}, {ambient}]

[materials.floor]
model = "pbr"
base_color = [0.8, 0.8, 0.8]
roughness = 1.0

[materials.ball]
model = "pbr"
base_color = [0.9, 0.3, 0.2]
roughness = 0.6

[meshes.floor]
shape = "plane"
size = 8.0

[meshes.ball]
shape = "sphere"
radius = {RADIUS}
segments = 96
rings = 48

[[instances]]
mesh = "floor"
material = "floor"

[[instances]]
mesh = "ball"
material = "ball"
translation = [{}, {}, {}]

[ray_tracing]
{traced}
"#,
        CENTRE.x, CENTRE.y, CENTRE.z
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn render(path: &Path) -> (lanterna_scene::Scene, image::RgbaImage) {
    let scene = lanterna_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let image = try_with_context(Validation::Sync, |ctx| lanterna_scene::render(ctx, &scene))
        .unwrap_or_else(|e| panic!("{e}"));
    (scene, image)
}

/// Where pixel `(x, y)`'s ray meets the floor, when it does so before the
/// ball and away from the ball's silhouette and the floor's edge.
fn floor_point(scene: &lanterna_scene::Scene, x: u32, y: u32) -> Option<Vec3> {
    let inverse = scene.view_proj.inverse();
    let ndc = [
        (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
        (y as f32 + 0.5) / H as f32 * 2.0 - 1.0,
    ];
    let far = inverse * Vec4::new(ndc[0], ndc[1], 1.0, 1.0);
    let (o, d) = (scene.eye, (far.truncate() / far.w - scene.eye).normalize());
    // The ball, grown a little: its silhouette's pixels are skipped.
    if ray_sphere(o, d, RADIUS * 1.05).is_some() {
        return None;
    }
    let t = -o.y / d.y;
    let p = o + d * t;
    (t > 0.0 && p.x.abs() < 3.8 && p.z.abs() < 3.8).then_some(p)
}

/// The distance along the unit ray `(o, d)` to a sphere of `radius` about
/// the ball's centre, if it meets it.
fn ray_sphere(o: Vec3, d: Vec3, radius: f32) -> Option<f32> {
    let oc = o - CENTRE;
    let b = oc.dot(d);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    (disc >= 0.0 && -b - disc.sqrt() > 0.0).then(|| -b - disc.sqrt())
}

fn channels_within(a: [u8; 4], b: [u8; 4], tolerance: u8) -> bool {
    (0..3).all(|c| a[c].abs_diff(b[c]) <= tolerance)
}

/// Each floor pixel of `shadowed`: where the ray toward the sun meets the
/// ball, exactly `dark` (the floor without the sun); where it clears it,
/// exactly `plain` (without shadows); within 2/255, away from the edge.
fn assert_shadowed(
    scene: &lanterna_scene::Scene,
    (shadowed, plain, dark): (&image::RgbaImage, &image::RgbaImage, &image::RgbaImage),
) {
    let toward = Vec3::new(0.4, 1.0, 0.2).normalize();
    let (mut in_shadow, mut lit) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let Some(p) = floor_point(scene, x, y) else {
                continue;
            };
            // The shadow's edge: the ray toward the sun passes near the
            // ball's surface.
            let inner = ray_sphere(p, toward, RADIUS * 0.97).is_some();
            let outer = ray_sphere(p, toward, RADIUS * 1.03).is_some();
            let got = shadowed.get_pixel(x, y).0;
            if inner {
                in_shadow += 1;
                let want = dark.get_pixel(x, y).0;
                assert!(
                    channels_within(got, want, 2),
                    "({x}, {y}) in the shadow is {got:?}, the floor without the sun {want:?}"
                );
            } else if !outer {
                lit += 1;
                let want = plain.get_pixel(x, y).0;
                assert!(
                    channels_within(got, want, 2),
                    "({x}, {y}) in the sun is {got:?}, without shadows {want:?}"
                );
            }
        }
    }
    assert!(
        in_shadow > 150 && lit > 5000,
        "{in_shadow} shadowed, {lit} lit"
    );
}

#[test]
fn a_traced_shadow_is_the_floor_without_the_sun_exactly_where_the_sun_is_hidden() {
    let (scene, shadowed) = render(&scene_file("shadows", true, 0.2, "shadows = true"));
    let (_, plain) = render(&scene_file("plain", true, 0.2, ""));
    let (_, dark) = render(&scene_file("dark", false, 0.2, ""));
    save_for_inspection("ray-traced-scene-shadows", &shadowed);
    assert_shadowed(&scene, (&shadowed, &plain, &dark));
}

/// The same ball with a Phong material (a scene file's `diffuse`) casts
/// the same shadow on the metallic–roughness floor: Phong shapes cast
/// (they receive none: the forward pass reads no traced light).
#[test]
fn a_phong_ball_casts_its_shadow_on_a_traced_floor() {
    let phong = |path: PathBuf| {
        let text = std::fs::read_to_string(&path).unwrap().replace(
            "[materials.ball]\nmodel = \"pbr\"\nbase_color = [0.9, 0.3, 0.2]\nroughness = 0.6",
            "[materials.ball]\ndiffuse = [0.9, 0.3, 0.2]",
        );
        assert!(text.contains("diffuse"), "the ball is Phong");
        let p = path.with_file_name(format!(
            "phong-{}",
            path.file_name().unwrap().to_string_lossy()
        ));
        std::fs::write(&p, text).unwrap();
        p
    };
    let (scene, shadowed) = render(&phong(scene_file("shadows", true, 0.2, "shadows = true")));
    let (_, plain) = render(&phong(scene_file("plain", true, 0.2, "")));
    let (_, dark) = render(&phong(scene_file("dark", false, 0.2, "")));
    save_for_inspection("ray-traced-scene-phong-caster", &shadowed);
    assert_shadowed(&scene, (&shadowed, &plain, &dark));
}

#[test]
fn traced_occlusion_of_the_floor_is_the_closed_form_of_the_balls_cap() {
    let traced = "ambient_occlusion = true\nocclusion_radius = 1000.0\nocclusion_strata = 16";
    let (scene, occluded) = render(&scene_file("occluded", false, 0.9, traced));
    let (_, open) = render(&scene_file("open", false, 0.9, ""));
    save_for_inspection("ray-traced-scene-occlusion", &occluded);
    let (mut sum, mut signed, mut n, mut worst) = (0.0f64, 0.0f64, 0, 0.0f32);
    for y in 0..H {
        for x in 0..W {
            let Some(p) = floor_point(&scene, x, y) else {
                continue;
            };
            let base = open.get_pixel(x, y).0[0];
            if base < 100 {
                continue;
            }
            let ratio = f32::from(occluded.get_pixel(x, y).0[0]) / f32::from(base);
            let to_centre = CENTRE - p;
            let d = to_centre.length();
            let expected = 1.0 - (RADIUS / d).powi(2) * (to_centre.y / d);
            let err = (ratio - expected).abs();
            sum += f64::from(err);
            signed += f64::from(ratio - expected);
            n += 1;
            worst = worst.max(err);
        }
    }
    let mean = sum / f64::from(n.max(1));
    eprintln!(
        "occlusion over {n} floor pixels: mean error {mean:.4} (signed {:.4}), worst {worst:.4}",
        signed / f64::from(n.max(1))
    );
    assert!(n > 5000, "{n} pixels compared");
    assert!(mean <= 0.01, "mean error {mean}");
    assert!(worst <= 0.06, "worst error {worst}");
}

#[test]
fn a_khronos_model_draws_with_both_and_hostile_settings_are_refused() {
    // OrientationTest: arrows on a bevelled cube, a file no one here wrote.
    let model = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/gltf-conformance/OrientationTest/glTF-Binary/OrientationTest.glb");
    let loaded = lanterna_scene::gltf_model::load(&model).unwrap();
    let view = lanterna_scene::view::View::framing(&loaded, W, H);
    let on = lanterna_scene::RayTracedLighting {
        shadows: Some(Default::default()),
        ambient_occlusion: Some(lanterna_passes::ambient_occlusion::OcclusionSettings {
            strata: 4,
            radius: 0.5,
            offset: [0.0, 0.0],
        }),
    };
    let (traced, plain) = try_with_context(Validation::Sync, |ctx| {
        let traced =
            lanterna_scene::view::render(ctx, &loaded, &view.clone().with_ray_tracing(on), (W, H))?;
        let plain = lanterna_scene::view::render(ctx, &loaded, &view, (W, H))?;
        Ok((traced, plain))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("ray-traced-orientation-test", &traced);
    // Occlusion and shadows only take light away, and take some.
    let (mut darker, mut lighter) = (0, 0);
    for (a, b) in traced.pixels().zip(plain.pixels()) {
        let (a, b) = (u32::from(a.0[0]) + u32::from(a.0[1]) + u32::from(a.0[2]), {
            u32::from(b.0[0]) + u32::from(b.0[1]) + u32::from(b.0[2])
        });
        darker += usize::from(a + 6 < b);
        lighter += usize::from(a > b + 6);
    }
    assert!(darker > 500, "{darker} pixels darker");
    assert_eq!(lighter, 0, "traced light only takes light away");
    // Hostile settings: each refused with its line.
    for (lines, needle) in [
        (
            "ambient_occlusion = true\nocclusion_strata = 0",
            "occlusion_strata",
        ),
        (
            "ambient_occlusion = true\nocclusion_strata = 65",
            "occlusion_strata",
        ),
        (
            "ambient_occlusion = true\nocclusion_radius = -1.0",
            "occlusion_radius",
        ),
        ("ambient_occlusion = true\nocclusion_radius = nan", "finite"),
        ("occlusion_radius = 2.0", "without ambient_occlusion"),
        ("shadows = 1", "expected a boolean"),
        ("soft_shadows = true", "soft_shadows"),
        ("shadows = true\nshadow_strata = 17", "shadow_strata"),
    ] {
        let path = scene_file("hostile", true, 0.2, lines);
        let e = lanterna_scene::load(&path).unwrap_err().to_string();
        assert!(e.contains(needle), "{lines}: {e}");
    }
    // A light's size: the sun's is an angle (degrees, up to 45), a point
    // light's a radius; each refused by line when wrong.
    let sun = scene_file("sized", true, 0.2, "shadows = true");
    let text = std::fs::read_to_string(&sun).unwrap();
    for (line, needle) in [
        ("radius = 0.5", "angular_radius"),
        ("angular_radius = 50.0", "angular_radius"),
        ("angular_radius = -1.0", "angular_radius"),
    ] {
        let sized = text.replacen(
            "color = [1.0, 1.0, 1.0]\n",
            &format!("color = [1.0, 1.0, 1.0]\n{line}\n"),
            1,
        );
        let e = lanterna_scene::parse(&sun, &sized).unwrap_err().to_string();
        assert!(
            e.contains(needle) && e.contains("sized.toml:"),
            "{line}: {e}"
        );
    }
    let sized = text.replacen(
        "color = [1.0, 1.0, 1.0]\n",
        "color = [1.0, 1.0, 1.0]\nangular_radius = 2.0\n",
        1,
    );
    let scene = lanterna_scene::parse(&sun, &sized).unwrap_or_else(|e| panic!("{e}"));
    let radius = scene.ray_tracing.shadows.map(|s| s.radii[0]);
    assert_eq!(radius, Some(2f32.to_radians()));
}

#[test]
fn without_ray_queries_the_scene_is_todays_picture() {
    // The fallback: a device without ray queries draws the scene as if it
    // traced nothing (after one line on stderr).
    let traced = lanterna_scene::load(&scene_file(
        "fallback",
        true,
        0.2,
        "shadows = true\nambient_occlusion = true",
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let plain = lanterna_scene::load(&scene_file("fallback-plain", true, 0.2, ""))
        .unwrap_or_else(|e| panic!("{e}"));
    let desc = lanterna::ContextDesc::default()
        .validation(Validation::Sync)
        .act_as_if_absent(lanterna::Feature::RayQuery);
    let (a, b) = lanterna_tests::try_with_desc(desc, |ctx| {
        assert!(!ctx.features().contains(lanterna::Feature::RayQuery));
        Ok((
            lanterna_scene::render(ctx, &traced)?,
            lanterna_scene::render(ctx, &plain)?,
        ))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        a == b,
        "the fallback drew another picture than the untraced scene"
    );
}

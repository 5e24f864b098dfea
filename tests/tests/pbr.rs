//! The metallic–roughness material against docs/lighting.md on the CPU: the
//! split-sum table computed on the GPU against a CPU integration (1 %), and
//! an orthographic sphere (its normal known at every pixel) lit directly,
//! in a white furnace (dielectric and metal), and as a smooth metal,
//! compared pixel by pixel (the filtered environments themselves:
//! prefilter.rs).

use lanterna::glam::Vec3;
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, ResourceState};
use lanterna_passes::ibl::Environment;
use lanterna_passes::lighting::pbr_equations::{
    ibl_fresnel, shade_pbr, split_sum, SPLIT_SUM_SAMPLES,
};
use lanterna_passes::lighting::{
    Ambient, EnvironmentLight, Light, Orientation, PbrLighting, PbrMaterial, PbrSurface,
    PbrTextures, SceneUniform,
};
use lanterna_passes::prefilter::{Prefilter, LEVELS};
use lanterna_tests::raster::unorm;
use lanterna_tests::sphere::{ortho, unit_sphere_gltf, EYE};
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

const W: u32 = 96;

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(lanterna::Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

fn surface(x: u32, y: u32) -> Option<Vec3> {
    lanterna_tests::sphere::surface(x, y, W)
}

fn render(lights: &[Light], m: &PbrSurface, ambient: &Ambient) -> image::RgbaImage {
    render_in(lights, m, ambient, None)
}

/// [`render`], with `S` from the prefiltered maps of `environment` when
/// given.
fn render_in(
    lights: &[Light],
    m: &PbrSurface,
    ambient: &Ambient,
    environment: Option<&Environment>,
) -> image::RgbaImage {
    sync(|ctx| {
        let pbr = PbrLighting::new(ctx)?;
        let mesh = unit_sphere_gltf(ctx)?;
        let maps = environment
            .map(|env| Prefilter::new(ctx)?.maps(ctx, env))
            .transpose()?;
        let levels = if maps.is_some() { LEVELS } else { 0 };
        let scene = pbr.scene_buffer(
            ctx,
            &SceneUniform::new(ortho(), EYE, lights, ambient)?.with_prefiltered(levels),
        )?;
        // The one material type: these tests' surfaces are untextured
        // factors (PbrSurface::of gives them back).
        let material = PbrMaterial::new(m.base_color, m.metallic, m.roughness);
        let back = PbrSurface::of(&material);
        assert!((back.f0_dielectric - m.f0_dielectric).abs().max_element() < 1e-6);
        assert_eq!(
            (back.base_color, back.metallic, back.roughness),
            (m.base_color, m.metallic, m.roughness)
        );
        let buffer = pbr.material_buffer(ctx, &material)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, W));
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, W, W));
        g.add_pass("pbr")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0))
            .draw(pbr.draw(
                &mesh,
                &scene,
                &material,
                &buffer,
                &PbrTextures::default(),
                EnvironmentLight {
                    prefiltered: maps.as_ref().map(|m| &m.prefiltered),
                    sheen: maps.as_ref().and_then(|m| m.sheen.as_ref()),
                    ..EnvironmentLight::default()
                },
                Orientation::default(),
            ));
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    })
}

fn check(name: &str, lights: &[Light], m: PbrSurface, ambient: Ambient) -> image::RgbaImage {
    let image = render(lights, &m, &ambient);
    save_for_inspection(name, &image);
    assert_pixels(
        &image,
        |x, y| {
            let n = surface(x, y)?;
            let c = shade_pbr(n, n, EYE, lights, &m, &ambient);
            Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
        },
        Tolerance::channel(2),
    );
    image
}

#[test]
fn the_split_sum_table_matches_a_cpu_integration_within_one_percent() {
    let bytes = sync(|ctx| {
        let pbr = PbrLighting::new(ctx)?;
        ctx.read_image_bytes(pbr.split_sum_table(), ResourceState::SHADER_READ)
    });
    let n = PbrLighting::TABLE_SIZE;
    let texel = |i: u32, j: u32, c: usize| {
        let k = ((j * n + i) * 16) as usize + c * 4;
        f32::from_le_bytes(bytes[k..k + 4].try_into().unwrap())
    };
    let mut worst = 0.0f32;
    for j in 0..n {
        for i in 0..n {
            let nv = (i as f32 + 0.5) / n as f32;
            let rough = (j as f32 + 0.5) / n as f32;
            let (a, b) = split_sum(nv, rough, SPLIT_SUM_SAMPLES);
            worst = worst
                .max((texel(i, j, 0) - a).abs())
                .max((texel(i, j, 1) - b).abs());
        }
    }
    eprintln!("split-sum table: worst difference from the CPU {worst:.2e}");
    assert!(worst < 0.01, "worst {worst}");
    // And the CPU integration against a converged one (4096 samples).
    let mut drift = 0.0f32;
    for (nv, rough) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.9), (0.3, 0.8)] {
        let (a, b) = split_sum(nv, rough, SPLIT_SUM_SAMPLES);
        let (a2, b2) = split_sum(nv, rough, 4096);
        drift = drift.max((a - a2).abs()).max((b - b2).abs());
    }
    assert!(
        drift < 0.01,
        "{SPLIT_SUM_SAMPLES} samples drift {drift} from 4096"
    );
}

#[test]
fn direct_light_on_a_rough_dielectric_and_a_metal_matches_the_cpu() {
    let lights = [
        Light::Directional {
            toward: Vec3::new(0.4, 0.5, 0.77).normalize(),
            color: Vec3::new(1.0, 0.95, 0.9),
        },
        Light::Point {
            position: Vec3::new(-2.0, 1.0, 2.0),
            color: Vec3::new(4.0, 4.0, 6.0),
            range: 20.0,
        },
    ];
    let dark = Ambient::Constant(Vec3::ZERO);
    check(
        "pbr-direct-dielectric",
        &lights,
        PbrSurface::new(Vec3::new(0.8, 0.3, 0.2), 0.0, 0.5),
        dark,
    );
    check(
        "pbr-direct-metal",
        &lights,
        PbrSurface::new(Vec3::new(0.95, 0.75, 0.4), 1.0, 0.3),
        dark,
    );
}

/// The white furnace: a white rough dielectric and a white rough metal in
/// a constant environment `c` both return `c` at every pixel (within
/// 2/255), grazing edges included; the multiple-scattering compensation
/// conserves energy (without it the rough metal was 0.34-0.37x too dark
/// against the Khronos renderer).
#[test]
fn white_rough_dielectrics_and_metals_in_a_white_furnace_return_it() {
    let c = Vec3::new(0.5, 0.5, 0.5);
    for (name, metallic) in [("pbr-furnace", 0.0), ("pbr-furnace-metal", 1.0)] {
        let image = check(
            name,
            &[],
            PbrSurface::new(Vec3::ONE, metallic, 1.0),
            Ambient::Constant(c),
        );
        let want = unorm(c.x);
        for y in 0..W {
            for x in 0..W {
                if surface(x, y).is_some() {
                    let got = image.get_pixel(x, y).0;
                    for k in 0..3 {
                        assert!(
                            got[k].abs_diff(want) <= 2,
                            "{name} at {x},{y}: {got:?} against {want}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_smooth_metal_in_a_constant_environment_is_base_colour_times_environment_head_on() {
    let c = Vec3::new(0.6, 0.7, 0.8);
    let b = Vec3::new(0.9, 0.6, 0.3);
    let image = check(
        "pbr-metal-environment",
        &[],
        PbrSurface::new(b, 1.0, 0.0),
        Ambient::Constant(c),
    );
    let p = image.get_pixel(W / 2, W / 2).0;
    for k in 0..3 {
        assert!(p[k].abs_diff(unorm(b[k] * c[k])) <= 2, "{p:?}");
    }
}

#[test]
fn with_the_prefiltered_environment_the_furnace_and_the_smooth_metal_still_hold() {
    let c = Vec3::new(0.5, 0.6, 0.7);
    let env = Environment::constant(c);
    // S is now the prefiltered constant environment (= c at every level).
    for (name, m) in [
        (
            "pbr-prefiltered-furnace",
            PbrSurface::new(Vec3::ONE, 0.0, 1.0),
        ),
        (
            "pbr-prefiltered-metal",
            PbrSurface::new(Vec3::new(0.9, 0.6, 0.3), 1.0, 0.0),
        ),
        (
            "pbr-prefiltered-half-rough",
            PbrSurface::new(Vec3::new(0.3, 0.8, 0.5), 0.5, 0.45),
        ),
    ] {
        let ambient = Ambient::Constant(c);
        let image = render_in(&[], &m, &ambient, Some(&env));
        save_for_inspection(name, &image);
        assert_pixels(
            &image,
            |x, y| {
                let n = surface(x, y)?;
                let v = shade_pbr(n, n, EYE, &[], &m, &ambient);
                Some([unorm(v.x), unorm(v.y), unorm(v.z), 255])
            },
            Tolerance::channel(2),
        );
    }
}

#[test]
fn a_smooth_metal_mirrors_the_environment_the_right_way_up() {
    // Sky above, ground below: a mirror sphere seen head-on reflects the
    // sky in its upper half and the ground in its lower half, each pixel
    // b × env(r).
    let (sky, ground) = (Vec3::new(0.3, 0.5, 0.9), Vec3::new(0.6, 0.4, 0.1));
    let env = Environment::sky_ground(sky, ground);
    let b = Vec3::new(0.9, 0.9, 0.9);
    let m = PbrSurface::new(b, 1.0, 0.0);
    let image = render_in(&[], &m, &Ambient::Constant(Vec3::ZERO), Some(&env));
    save_for_inspection("pbr-mirror-sky-ground", &image);
    assert_pixels(
        &image,
        |x, y| {
            let n = surface(x, y)?;
            let w = (EYE - n).normalize();
            let r = 2.0 * n * n.dot(w) - w;
            if r.y.abs() < 0.15 {
                return None; // the horizon, blurred by the cube's texels
            }
            let e = if r.y > 0.0 { sky } else { ground };
            let n_w = n.dot(w).clamp(0.0, 1.0);
            let ab = split_sum(n_w, 0.0, SPLIT_SUM_SAMPLES);
            let v = e * ibl_fresnel(b, 1.0, n_w, 0.0, ab);
            Some([unorm(v.x), unorm(v.y), unorm(v.z), 255])
        },
        Tolerance::channel(3),
    );
}

/// The panorama's orientation, as the Khronos glTF Sample Renderer maps it
/// at its default environment rotation (90°): written here from its
/// definition, not from `ibl::texel_direction`. Its panorama_to_cubemap
/// reads cube direction `c` at `u = 0.5 + atan(c.z, c.x) / 2π`,
/// `v = acos(c.y) / π`, and its lookups turn a world direction `d` into
/// `c = rotateY(90°) d = (d.z, d.y, −d.x)`; so texel (u, v) shows the world
/// direction `d = (−c.z, c.y, c.x)` with `c` at azimuth `2π (u − ½)`.
fn khronos_direction(u: f32, v: f32) -> Vec3 {
    let (beta, theta) = (
        2.0 * std::f32::consts::PI * (u - 0.5),
        std::f32::consts::PI * v,
    );
    let c = Vec3::new(
        theta.sin() * beta.cos(),
        theta.cos(),
        theta.sin() * beta.sin(),
    );
    Vec3::new(-c.z, c.y, c.x)
}

/// A mirror ball under an .hdr with coloured markers at known directions
/// (+X red, −X blue, +Z green, +Y white, and magenta 30° up between +X and
/// +Z, which no rotation or reflection maps onto itself): each marker shows
/// where the reflection points at it, as in the Khronos renderer. Turned
/// by +90° (`Environment::rotated`, the Khronos setting 180°), red shows
/// along +Z and green along −X, as that renderer turns it.
#[test]
fn a_mirror_ball_shows_each_panorama_marker_where_the_khronos_renderer_does() {
    let (w, h) = (512u32, 256u32);
    let markers = [
        (Vec3::X, [0.8f32, 0.02, 0.02]),
        (-Vec3::X, [0.02, 0.02, 0.8]),
        (Vec3::Z, [0.02, 0.8, 0.02]),
        (Vec3::Y, [0.8, 0.8, 0.8]),
        (Vec3::new(0.6124, 0.5, 0.6124).normalize(), [0.8, 0.02, 0.8]),
    ];
    let mut hdr = image::Rgb32FImage::new(w, h);
    for (i, j, p) in hdr.enumerate_pixels_mut() {
        let d = khronos_direction((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
        p.0 = [0.05, 0.05, 0.05];
        for (m, c) in markers {
            if d.dot(m) > 14f32.to_radians().cos() {
                p.0 = c;
            }
        }
    }
    let dir = std::env::temp_dir().join(format!("lanterna-markers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("markers.hdr");
    image::DynamicImage::ImageRgb32F(hdr).save(&path).unwrap();
    let env = Environment::load(&path).unwrap();
    let mirror = PbrSurface::new(Vec3::ONE, 1.0, 0.0);
    let dark = Ambient::Constant(Vec3::ZERO);
    // The pixel whose reflection points along m: its normal halves the
    // way from the eye (+Z) to m.
    let pixel = |m: Vec3| {
        let n = (Vec3::Z + m).normalize();
        let x = ((n.x + 1.0) / 2.0 * W as f32) as u32;
        let y = ((1.0 - n.y) / 2.0 * W as f32) as u32;
        (x.min(W - 1), y.min(W - 1))
    };
    let dominant =
        |p: [u8; 4], c: [f32; 3]| (0..3).all(|k| if c[k] > 0.5 { p[k] > 120 } else { p[k] < 60 });
    let image = render_in(&[], &mirror, &dark, Some(&env));
    save_for_inspection("pbr-mirror-markers", &image);
    for (m, c) in markers {
        let (x, y) = pixel(m);
        let p = image.get_pixel(x, y).0;
        assert!(
            dominant(p, c),
            "marker {m} at pixel {x},{y}: {p:?}, expected {c:?}"
        );
    }
    // Turned by +90° about +Y (the Khronos setting 180°): the marker that
    // was along a direction d now shows along rotateY(−90°) d, so +X's red
    // shows along +Z and +Z's green along −X.
    let turned = render_in(&[], &mirror, &dark, Some(&env.rotated(90.0)));
    save_for_inspection("pbr-mirror-markers-turned", &turned);
    for (at, c) in [(Vec3::Z, markers[0].1), (-Vec3::X, markers[2].1)] {
        let (x, y) = pixel(at);
        let p = turned.get_pixel(x, y).0;
        assert!(
            dominant(p, c),
            "turned: along {at} at {x},{y}: {p:?}, expected {c:?}"
        );
    }
}

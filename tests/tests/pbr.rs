//! The metallic–roughness material against SPEC.md on the CPU: the
//! split-sum table computed on the GPU against a CPU integration (1 %), and
//! an orthographic sphere (its normal known at every pixel) lit directly,
//! in a white furnace, and as a smooth metal, compared pixel by pixel.

use lanterna::glam::Vec3;
use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{vk, ResourceState};
use lanterna_passes::lighting::pbr_spec::{shade_pbr, split_sum, SPLIT_SUM_SAMPLES};
use lanterna_passes::lighting::{
    Ambient, Light, MetallicRoughness, PbrInputs, PbrLighting, SceneUniform,
};
use lanterna_tests::raster::unorm;
use lanterna_tests::sphere::{ortho, unit_sphere, EYE};
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

const W: u32 = 96;

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(lanterna::Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

fn surface(x: u32, y: u32) -> Option<Vec3> {
    lanterna_tests::sphere::surface(x, y, W)
}

fn render(lights: &[Light], m: &MetallicRoughness, ambient: &Ambient) -> image::RgbaImage {
    sync(|ctx| {
        let pbr = PbrLighting::new(ctx)?;
        let mesh = unit_sphere(ctx)?;
        let forward = lanterna_passes::lighting::ForwardLighting::new(ctx)?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, lights, ambient)?)?;
        let material = pbr.material_buffer(ctx, m)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, W));
        let color = pbr.declare(
            &mut g,
            PbrInputs {
                color,
                clear: [0.0, 0.0, 0.0, 1.0],
                scene: &scene,
                irradiance: None,
                objects: vec![(&mesh, &material)],
            },
        );
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    })
}

fn check(name: &str, lights: &[Light], m: MetallicRoughness, ambient: Ambient) -> image::RgbaImage {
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
        MetallicRoughness::new(Vec3::new(0.8, 0.3, 0.2), 0.0, 0.5),
        dark,
    );
    check(
        "pbr-direct-metal",
        &lights,
        MetallicRoughness::new(Vec3::new(0.95, 0.75, 0.4), 1.0, 0.3),
        dark,
    );
}

#[test]
fn a_white_rough_dielectric_in_a_white_furnace_returns_c_times_one_plus_0_04a_plus_b() {
    let c = Vec3::new(0.5, 0.5, 0.5);
    let image = check(
        "pbr-furnace",
        &[],
        MetallicRoughness::new(Vec3::ONE, 0.0, 1.0),
        Ambient::Constant(c),
    );
    // At the centre (n·v = 1) the formula itself, a little above c.
    let (a, b) = split_sum(1.0, 1.0, SPLIT_SUM_SAMPLES);
    let want = unorm(c.x * (1.0 + 0.04 * a + b));
    let got = image.get_pixel(W / 2, W / 2).0[0];
    assert!(got.abs_diff(want) <= 2, "{got} against {want}");
    assert!(got > unorm(c.x), "above c");
}

#[test]
fn a_smooth_metal_in_a_constant_environment_is_base_colour_times_environment_head_on() {
    let c = Vec3::new(0.6, 0.7, 0.8);
    let b = Vec3::new(0.9, 0.6, 0.3);
    let image = check(
        "pbr-metal-environment",
        &[],
        MetallicRoughness::new(b, 1.0, 0.0),
        Ambient::Constant(c),
    );
    let p = image.get_pixel(W / 2, W / 2).0;
    for k in 0..3 {
        assert!(p[k].abs_diff(unorm(b[k] * c[k])) <= 2, "{p:?}");
    }
}

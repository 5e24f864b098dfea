//! A golden image for each ambient model (and emission, and the full
//! equation) on one shared scene: three spheres on a plane.

use lanterna::glam::Vec3;
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Indices, Topology};
use lanterna_passes::lighting::{
    Ambient, ForwardLighting, Instance, Light, Material, SceneUniform, Specular,
};
use lanterna_passes::shapes::{plane, uv_sphere};
use lanterna_tests::{assert_golden, try_with_context, Tolerance};

const W: u32 = 256;
const H: u32 = 192;

fn render(lights: &[Light], ambient: Ambient, sphere_material: Material) -> image::RgbaImage {
    render_ibl(lights, ambient, sphere_material, None)
}

fn render_ibl(
    lights: &[Light],
    ambient: Ambient,
    sphere_material: Material,
    env: Option<lanterna_passes::ibl::Environment>,
) -> image::RgbaImage {
    try_with_context(lanterna::Validation::Sync, |ctx| {
        let irradiance = match &env {
            Some(e) => Some(lanterna_passes::ibl::Ibl::new(ctx)?.irradiance_cubemap(ctx, e, 16)?),
            None => None,
        };
        use lanterna::glam::camera::rh::{proj::vulkan, view};
        let eye = Vec3::new(0.0, 2.0, 5.0);
        let view_proj = vulkan::perspective(45f32.to_radians(), W as f32 / H as f32, 0.1, 50.0)
            * view::look_at_mat4(eye, Vec3::new(0.0, 0.4, 0.0), Vec3::Y);
        let forward = ForwardLighting::new(ctx)?;
        let (sv, si) = uv_sphere(0.5, 64, 32);
        let spheres = Mesh::new(
            ctx,
            "spheres",
            &sv,
            Some(&Indices::U32(si)),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(
            ctx,
            "spheres",
            &[-1.2f32, 0.0, 1.2].map(|x| Instance::at(Vec3::new(x, 0.5, 0.0))),
        )?;
        let (pv, pi) = plane(6.0, 0.0);
        let floor = Mesh::new(
            ctx,
            "floor",
            &pv,
            Some(&Indices::U32(pi)),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(ctx, "floor", &[Instance::at(Vec3::ZERO)])?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(view_proj, eye, lights, &ambient)?)?;
        let sphere_mat = forward.material_buffer(ctx, &sphere_material)?;
        let floor_mat =
            forward.material_buffer(ctx, &Material::diffuse(Vec3::new(0.6, 0.6, 0.6)))?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, H));
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, W, H));
        g.add_pass("forward")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0))
            .draw(match &irradiance {
                Some(i) => forward.draw_with_irradiance(&floor, &scene, &floor_mat, i),
                None => forward.draw(&floor, &scene, &floor_mat),
            })
            .draw(match &irradiance {
                Some(i) => forward.draw_with_irradiance(&spheres, &scene, &sphere_mat, i),
                None => forward.draw(&spheres, &scene, &sphere_mat),
            });
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

const GOLDEN: Tolerance = Tolerance::PerChannel {
    max_diff: 2,
    fraction: 0.002,
};
const RED: Vec3 = Vec3::new(0.8, 0.3, 0.2);

fn sun() -> Light {
    Light::Directional {
        toward: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::new(1.0, 0.95, 0.9),
    }
}

#[test]
fn golden_constant() {
    assert_golden(
        "lighting-constant",
        &render(
            &[],
            Ambient::Constant(Vec3::new(0.5, 0.55, 0.6)),
            Material::diffuse(RED),
        ),
        GOLDEN,
    );
}

#[test]
fn golden_hemispheric() {
    let a = Ambient::Hemispheric {
        up: Vec3::new(0.6, 0.7, 1.0),
        down: Vec3::new(0.3, 0.2, 0.1),
        direction: Vec3::Y,
    };
    assert_golden(
        "lighting-hemispheric",
        &render(&[], a, Material::diffuse(RED)),
        GOLDEN,
    );
}

#[test]
fn golden_sh1() {
    let a = Ambient::Sh1 {
        base: Vec3::splat(0.45),
        delta: [
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(0.0, 0.2, 0.1),
            Vec3::new(0.0, 0.0, 0.2),
        ],
    };
    assert_golden(
        "lighting-sh1",
        &render(&[], a, Material::diffuse(RED)),
        GOLDEN,
    );
}

#[test]
fn golden_sh2() {
    let mut l = [Vec3::ZERO; 9];
    l[0] = Vec3::new(1.8, 1.7, 1.6);
    l[1] = Vec3::new(0.4, 0.5, 0.7);
    l[2] = Vec3::new(0.1, 0.1, 0.1);
    l[6] = Vec3::new(0.1, 0.1, 0.2);
    l[8] = Vec3::new(0.05, -0.05, 0.0);
    assert_golden(
        "lighting-sh2",
        &render(&[], Ambient::Sh2(l), Material::diffuse(RED)),
        GOLDEN,
    );
}

#[test]
fn golden_emission() {
    let m = Material {
        emission: Vec3::new(0.2, 0.4, 0.6),
        ..Material::diffuse(RED)
    };
    assert_golden(
        "lighting-emission",
        &render(&[], Ambient::Constant(Vec3::splat(0.1)), m),
        GOLDEN,
    );
}

#[test]
fn golden_phong_ambient_emission() {
    let m = Material {
        diffuse: RED,
        specular: Vec3::splat(0.5),
        exponent: 32.0,
        ambient: RED,
        emission: Vec3::new(0.02, 0.02, 0.05),
        model: Specular::Phong,
    };
    let a = Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.35, 0.5),
        down: Vec3::new(0.15, 0.1, 0.05),
        direction: Vec3::Y,
    };
    assert_golden(
        "lighting-phong-ambient-emission",
        &render(&[sun()], a, m),
        GOLDEN,
    );
}

#[test]
fn golden_irradiance_cubemap() {
    let env = lanterna_passes::ibl::Environment::sunny_sky(
        Vec3::new(-0.5, 0.7, 0.4),
        Vec3::splat(30.0),
        0.1,
    );
    let image = render_ibl(
        &[],
        Ambient::Cubemap(|_| Vec3::ZERO),
        Material::diffuse(Vec3::new(0.9, 0.9, 0.9)),
        Some(env),
    );
    assert_golden("lighting-irradiance-cubemap", &image, GOLDEN);
}

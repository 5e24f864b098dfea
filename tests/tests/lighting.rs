//! The forward lighting pass against docs/lighting.md evaluated on the CPU: an
//! orthographic unit sphere, whose normal is known at every pixel, rendered
//! on lavapipe and compared pixel by pixel (2/255) for every ambient model,
//! both specular models, every light type and emission; each with the
//! generic shaders and with the variant specialized for the scene, which
//! agree within 1/255 at every pixel.

use lanterna::glam::Vec3;
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::vk;
use lanterna_passes::lighting::equations::shade;
use lanterna_passes::lighting::{
    Ambient, ForwardLighting, Light, Material, SceneUniform, Shading, Specular,
};
use lanterna_tests::raster::unorm;
use lanterna_tests::sphere::{ortho, unit_sphere, EYE};
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

const W: u32 = 96;
fn render(
    lights: &[Light],
    material: &Material,
    ambient: &Ambient,
    shading: Shading,
) -> image::RgbaImage {
    try_with_context(lanterna::Validation::Sync, |ctx| {
        let forward = ForwardLighting::new(ctx)?;
        let variant = match shading {
            Shading::Generic => None,
            Shading::Specialized => Some(forward.specialize(ctx, lights, ambient, material, None)?),
        };
        let mesh = unit_sphere(ctx)?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, lights, ambient)?)?;
        let mat = forward.material_buffer(ctx, material)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, W));
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, W, W));
        g.add_pass("forward")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0))
            .draw(match &variant {
                Some(v) => forward.draw_variant(v, &mesh, &scene, &mat, None, None),
                None => forward.draw(&mesh, &scene, &mat),
            });
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Both shadings of a scene, held within 1/255 of each other everywhere
/// (silhouettes included: they rasterize the same triangles).
fn render_both(lights: &[Light], material: &Material, ambient: &Ambient) -> [image::RgbaImage; 2] {
    let generic = render(lights, material, ambient, Shading::Generic);
    let specialized = render(lights, material, ambient, Shading::Specialized);
    assert_close(&generic, &specialized);
    [generic, specialized]
}

fn assert_close(a: &image::RgbaImage, b: &image::RgbaImage) {
    assert_pixels(b, |x, y| Some(a.get_pixel(x, y).0), Tolerance::channel(1));
}

fn surface(x: u32, y: u32) -> Option<Vec3> {
    lanterna_tests::sphere::surface(x, y, W)
}

fn check(name: &str, lights: &[Light], material: Material, ambient: Ambient) {
    let [generic, specialized] = render_both(lights, &material, &ambient);
    save_for_inspection(name, &generic);
    save_for_inspection(&format!("{name}-specialized"), &specialized);
    let mut inside = 0;
    for image in [&generic, &specialized] {
        assert_pixels(
            image,
            |x, y| {
                let n = surface(x, y)?;
                let c = shade(n, n, EYE, lights, &material, &ambient);
                Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
            },
            Tolerance::channel(2),
        );
    }
    for y in 0..W {
        for x in 0..W {
            inside += surface(x, y).is_some() as u32;
        }
    }
    assert!(inside > W * W / 2, "only {inside} pixels compared");
}

const ALBEDO: Vec3 = Vec3::new(0.8, 0.6, 0.4);

#[test]
fn constant_ambient() {
    check(
        "ambient-constant",
        &[],
        Material::diffuse(ALBEDO),
        Ambient::Constant(Vec3::new(0.5, 0.6, 0.7)),
    );
}

#[test]
fn hemispheric_ambient() {
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.9, 0.8, 0.7),
        down: Vec3::new(0.1, 0.2, 0.3),
        direction: Vec3::new(0.2, 1.0, 0.3).normalize(),
    };
    check(
        "ambient-hemispheric",
        &[],
        Material::diffuse(Vec3::ONE),
        ambient,
    );
}

#[test]
fn spherical_harmonics_order_1() {
    let ambient = Ambient::Sh1 {
        base: Vec3::new(0.4, 0.4, 0.4),
        delta: [
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(0.0, 0.2, 0.0),
            Vec3::new(0.0, 0.0, 0.3),
        ],
    };
    check("ambient-sh1", &[], Material::diffuse(Vec3::ONE), ambient);
}

#[test]
fn spherical_harmonics_order_2() {
    let mut l = [Vec3::ZERO; 9];
    l[0] = Vec3::new(1.6, 1.5, 1.4);
    l[1] = Vec3::new(0.3, 0.2, 0.1);
    l[2] = Vec3::new(0.2, 0.3, 0.1);
    l[3] = Vec3::new(-0.1, 0.0, 0.2);
    l[4] = Vec3::new(0.05, 0.1, 0.0);
    l[6] = Vec3::new(0.1, -0.05, 0.1);
    l[8] = Vec3::new(-0.1, 0.1, 0.05);
    check(
        "ambient-sh2",
        &[],
        Material::diffuse(Vec3::ONE),
        Ambient::Sh2(l),
    );
}

#[test]
fn the_full_equation_with_phong() {
    let material = Material {
        diffuse: ALBEDO,
        specular: Vec3::splat(0.5),
        exponent: 32.0,
        ambient: ALBEDO,
        emission: Vec3::new(0.02, 0.02, 0.05),
        model: Specular::Phong,
    };
    let sun = Light::Directional {
        toward: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::new(1.0, 0.95, 0.9),
    };
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.35, 0.5),
        down: Vec3::new(0.15, 0.1, 0.05),
        direction: Vec3::Y,
    };
    check("phong-ambient-emission", &[sun], material, ambient);
}

#[test]
fn blinn_phong_with_point_and_spot_lights() {
    let material = Material {
        diffuse: Vec3::new(0.5, 0.7, 0.9),
        specular: Vec3::splat(0.6),
        exponent: 16.0,
        ambient: Vec3::new(0.5, 0.7, 0.9),
        emission: Vec3::ZERO,
        model: Specular::BlinnPhong,
    };
    let lights = [
        Light::Point {
            position: Vec3::new(-1.5, 1.0, 2.0),
            color: Vec3::new(4.0, 3.0, 2.0),
            range: 8.0,
        },
        Light::Spot {
            position: Vec3::new(1.5, -0.5, 2.5),
            direction: Vec3::new(-0.5, 0.2, -1.0).normalize(),
            color: Vec3::new(2.0, 4.0, 6.0),
            range: 10.0,
            cos_inner: 0.97,
            cos_outer: 0.9,
        },
    ];
    check(
        "blinn-point-spot",
        &lights,
        material,
        Ambient::Constant(Vec3::splat(0.05)),
    );
}

#[test]
fn emission_only_renders_exactly_m_e() {
    let material = Material {
        emission: Vec3::new(0.2, 0.4, 0.6),
        ..Material::diffuse(Vec3::ONE)
    };
    for image in render_both(&[], &material, &Ambient::Constant(Vec3::ZERO)) {
        assert_pixels(
            &image,
            |x, y| surface(x, y).map(|_| [51, 102, 153, 255]),
            Tolerance::channel(1),
        );
    }
}

#[test]
fn sh1_with_only_the_base_equals_the_constant_model() {
    let c = Vec3::new(0.3, 0.5, 0.7);
    for shading in [Shading::Generic, Shading::Specialized] {
        let a = render(
            &[],
            &Material::diffuse(ALBEDO),
            &Ambient::Sh1 {
                base: c,
                delta: [Vec3::ZERO; 3],
            },
            shading,
        );
        let b = render(
            &[],
            &Material::diffuse(ALBEDO),
            &Ambient::Constant(c),
            shading,
        );
        assert!(
            a == b,
            "SH1 with only l_C differs from the constant model ({shading:?})"
        );
    }
}

/// The irradiance-cubemap ambient model: the cubemap filtered on the GPU
/// from a sky/ground environment, sampled by the forward pass, against the
/// analytic irradiance of that environment.
#[test]
fn irradiance_cubemap_ambient_of_a_sky_ground_environment() {
    use lanterna_passes::ibl::{Environment, Ibl};
    const SKY: Vec3 = Vec3::new(0.9, 0.95, 1.0);
    const GROUND: Vec3 = Vec3::new(0.3, 0.2, 0.1);
    fn analytic(n: Vec3) -> Vec3 {
        (1.0 + n.y) / 2.0 * SKY + (1.0 - n.y) / 2.0 * GROUND
    }
    let material = Material::diffuse(Vec3::new(0.9, 0.8, 0.7));
    let images = try_with_context(lanterna::Validation::Sync, |ctx| {
        let ibl = Ibl::new(ctx)?;
        let irradiance = ibl.irradiance_cubemap(ctx, &Environment::sky_ground(SKY, GROUND), 16)?;
        let forward = ForwardLighting::new(ctx)?;
        let mesh = unit_sphere(ctx)?;
        let ambient = Ambient::Cubemap(analytic);
        let scene = forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, &[], &ambient)?)?;
        let mat = forward.material_buffer(ctx, &material)?;
        let variant = forward.specialize(ctx, &[], &ambient, &material, None)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut images = Vec::new();
        for specialized in [false, true] {
            let mut g = RenderGraph::new();
            let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, W));
            let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, W, W));
            let draw = if specialized {
                forward.draw_variant(&variant, &mesh, &scene, &mat, Some(&irradiance), None)
            } else {
                forward.draw_with_irradiance(&mesh, &scene, &mat, &irradiance)
            };
            g.add_pass("forward")
                .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
                .depth(depth, DepthLoad::Clear(1.0))
                .draw(draw);
            g.output(color, Output::Readback);
            images.push(runner.run(g)?.rgba8(color)?);
        }
        Ok(images)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("ambient-cubemap", &images[0]);
    save_for_inspection("ambient-cubemap-specialized", &images[1]);
    assert_close(&images[0], &images[1]);
    for image in &images {
        assert_pixels(
            image,
            |x, y| {
                let n = surface(x, y)?;
                let c = shade(n, n, EYE, &[], &material, &Ambient::Cubemap(analytic));
                Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
            },
            Tolerance::channel(2),
        );
    }
}

/// The deferred pass evaluates the same equation from the G-buffer: the full
/// Phong equation on the orthographic sphere against the CPU, and the
/// forward pass's image of the same scene.
#[test]
fn the_deferred_pass_matches_the_cpu_and_the_forward_pass() {
    use lanterna_passes::lighting::DeferredLighting;
    let material = Material {
        diffuse: ALBEDO,
        specular: Vec3::splat(0.5),
        exponent: 32.0,
        ambient: ALBEDO,
        emission: Vec3::new(0.02, 0.02, 0.05),
        model: Specular::Phong,
    };
    let sun = Light::Directional {
        toward: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::new(1.0, 0.95, 0.9),
    };
    let ambient = Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.35, 0.5),
        down: Vec3::new(0.15, 0.1, 0.05),
        direction: Vec3::Y,
    };
    let deferred_images = try_with_context(lanterna::Validation::Sync, |ctx| {
        let deferred = DeferredLighting::new(ctx)?;
        let forward = ForwardLighting::new(ctx)?;
        let mesh = unit_sphere(ctx)?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, &[sun], &ambient)?)?;
        let mat = forward.material_buffer(ctx, &material)?;
        let variant = deferred.specialize(ctx, &[sun], &ambient)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut images = Vec::new();
        for v in [None, Some(&variant)] {
            let mut g = RenderGraph::new();
            let lit = deferred.declare_with(v, &mut g, (W, W), &scene, &[(&mesh, &mat)], None);
            g.output(lit, Output::Readback);
            images.push(runner.run(g)?.rgba8(lit)?);
        }
        Ok(images)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("deferred-phong", &deferred_images[0]);
    save_for_inspection("deferred-phong-specialized", &deferred_images[1]);
    assert_close(&deferred_images[0], &deferred_images[1]);
    let forward_image = render(&[sun], &material, &ambient, Shading::Specialized);
    for deferred_image in &deferred_images {
        assert_pixels(
            deferred_image,
            |x, y| {
                let n = surface(x, y)?;
                let c = shade(n, n, EYE, &[sun], &material, &ambient);
                Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
            },
            Tolerance::channel(2),
        );
        assert_pixels(
            deferred_image,
            |x, y| surface(x, y).map(|_| forward_image.get_pixel(x, y).0),
            Tolerance::channel(2),
        );
    }
}

/// Deferred shading with many lights: 40 coloured point lights (five times
/// the Scene block's eight) around the orthographic sphere, every pixel
/// against docs/lighting.md's equation on the CPU with all of them.
#[test]
fn deferred_shading_takes_dozens_of_point_lights() {
    use lanterna_passes::lighting::{DeferredLighting, PointLight};
    let material = Material {
        diffuse: ALBEDO,
        specular: Vec3::splat(0.3),
        exponent: 16.0,
        ambient: ALBEDO,
        emission: Vec3::ZERO,
        model: Specular::BlinnPhong,
    };
    let ambient = Ambient::Constant(Vec3::splat(0.05));
    let points: Vec<PointLight> = (0..40)
        .map(|k| {
            let a = k as f32 * 0.61;
            let y = (k as f32 / 39.0) * 2.0 - 1.0;
            PointLight {
                position: Vec3::new(1.6 * a.cos(), 1.6 * y, 1.2 + 0.4 * a.sin()),
                color: Vec3::new(0.5 + 0.5 * a.sin(), 0.5 + 0.5 * (a * 1.7).cos(), 0.6) * 0.12,
                range: 4.0,
            }
        })
        .collect();
    let lights: Vec<Light> = points
        .iter()
        .map(|p| Light::Point {
            position: p.position,
            color: p.color,
            range: p.range,
        })
        .collect();
    let image = try_with_context(lanterna::Validation::Sync, |ctx| {
        let deferred = DeferredLighting::new(ctx)?;
        let forward = ForwardLighting::new(ctx)?;
        let mesh = unit_sphere(ctx)?;
        let scene = forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, &[], &ambient)?)?;
        let mat = forward.material_buffer(ctx, &material)?;
        let buffer = deferred.point_lights(ctx, &points)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let lit = deferred.declare_many(&mut g, (W, W), &scene, &[(&mesh, &mat)], &buffer);
        g.output(lit, Output::Readback);
        runner.run(g)?.rgba8(lit)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("deferred-40-lights", &image);
    assert_pixels(
        &image,
        |x, y| {
            let n = surface(x, y)?;
            let c = shade(n, n, EYE, &lights, &material, &ambient);
            Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
        },
        Tolerance::channel(2),
    );
    // More lights than the Scene block holds are refused there, not here.
    assert!(lights.len() > lanterna_passes::lighting::MAX_LIGHTS);
}

/// The deferred geometry pass culls back faces by default; `set_cull`
/// changes it. Culling front faces instead shows the sphere's far half
/// (its normals face away from the light and the eye: another picture);
/// culling none draws both halves and the depth test keeps the near one
/// (the default picture again).
#[test]
fn the_deferred_geometry_pass_culls_as_set() {
    use lanterna::vk;
    use lanterna_passes::lighting::DeferredLighting;
    let sun = Light::Directional {
        toward: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::ONE,
    };
    let ambient = Ambient::Constant(Vec3::splat(0.05));
    let images = try_with_context(lanterna::Validation::Sync, |ctx| {
        let mut deferred = DeferredLighting::new(ctx)?;
        let forward = ForwardLighting::new(ctx)?;
        let mesh = unit_sphere(ctx)?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, &[sun], &ambient)?)?;
        let mat = forward.material_buffer(ctx, &Material::diffuse(ALBEDO))?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut images = Vec::new();
        for cull in [
            vk::CullModeFlags::BACK,
            vk::CullModeFlags::FRONT,
            vk::CullModeFlags::NONE,
        ] {
            deferred.set_cull(cull);
            let mut g = RenderGraph::new();
            let lit = deferred.declare(&mut g, (W, W), &scene, &[(&mesh, &mat)], None);
            g.output(lit, Output::Readback);
            images.push(runner.run(g)?.rgba8(lit)?);
        }
        Ok(images)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let differing = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels()
            .zip(b.pixels())
            .filter(|(p, q)| (0..3).any(|c| p.0[c].abs_diff(q.0[c]) > 8))
            .count()
    };
    let n = (W * W) as usize;
    assert!(
        differing(&images[0], &images[1]) > n / 4,
        "FRONT culling changed nothing"
    );
    assert_eq!(
        differing(&images[0], &images[2]),
        0,
        "NONE keeps the near half"
    );
}

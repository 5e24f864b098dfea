//! Material textures in the forward pass: emission and diffuse textures and
//! a tangent-space normal map, on a quad filling an orthographic view,
//! against the CPU.

use lanterna::glam::{Vec2, Vec3, Vec4};
use lanterna::graph::{GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Indices, Sampler, SamplerDesc, Topology};
use lanterna_passes::lighting::equations::shade;
use lanterna_passes::lighting::{
    Ambient, ForwardLighting, Instance, Light, Material, MaterialTextures, SceneUniform,
    TangentVertex,
};
use lanterna_tests::raster::unorm;
use lanterna_tests::sphere::ortho;
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

const W: u32 = 64;
const EYE: Vec3 = Vec3::new(0.0, 0.0, 100.0);

/// A 4×4 texture of distinct colors.
fn checker() -> image::RgbaImage {
    image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([
            (x * 60 + 20) as u8,
            (y * 60 + 30) as u8,
            ((x + y) * 25 + 40) as u8,
            255,
        ])
    })
}

struct Maps {
    diffuse: Option<image::RgbaImage>,
    emission: Option<image::RgbaImage>,
    normal: Option<image::RgbaImage>,
}

fn render(
    lights: &[Light],
    material: &Material,
    ambient: &Ambient,
    maps: &Maps,
) -> image::RgbaImage {
    try_with_context(lanterna::Validation::Sync, |ctx| {
        let forward = ForwardLighting::new(ctx)?;
        let v = |x: f32, y: f32, u: f32, w: f32| TangentVertex {
            position: Vec3::new(x, y, 0.0),
            normal: Vec3::Z,
            tangent: Vec4::new(1.0, 0.0, 0.0, 1.0),
            uv: Vec2::new(u, w),
        };
        let quad = [
            v(-1.0, 1.0, 0.0, 0.0),
            v(1.0, 1.0, 1.0, 0.0),
            v(1.0, -1.0, 1.0, 1.0),
            v(-1.0, -1.0, 0.0, 1.0),
        ];
        let mesh = Mesh::new(
            ctx,
            "quad",
            &quad,
            Some(&Indices::U16(vec![0, 3, 2, 0, 2, 1])),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(ctx, "origin", &[Instance::at(Vec3::ZERO)])?;
        let upload = |name: &str, m: &Option<image::RgbaImage>| {
            m.as_ref().map(|i| ctx.upload_rgba8(name, i)).transpose()
        };
        let (d, e, n) = (
            upload("diffuse", &maps.diffuse)?,
            upload("emission", &maps.emission)?,
            upload("normal", &maps.normal)?,
        );
        let sampler = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let scene =
            forward.scene_buffer(ctx, &SceneUniform::new(ortho(), EYE, lights, ambient)?)?;
        let mat = forward.material_buffer(ctx, material)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, W));
        let textures = MaterialTextures {
            diffuse: d.as_ref(),
            emission: e.as_ref(),
            normal: n.as_ref(),
            sampler: &sampler,
        };
        g.add_pass("textured")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .draw(forward.draw_textured(&mesh, &scene, &mat, textures));
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The texel under pixel (x, y), away from texel borders.
fn texel(x: u32, y: u32) -> Option<(u32, u32)> {
    let near = |p: u32| (p % 16) < 1 || (p % 16) > 14;
    (!near(x) && !near(y)).then_some((x / 16, y / 16))
}

fn rgb(p: image::Rgba<u8>) -> Vec3 {
    Vec3::new(p.0[0] as f32, p.0[1] as f32, p.0[2] as f32) / 255.0
}

#[test]
fn an_emission_texture_renders_exactly() {
    let tex = checker();
    let material = Material {
        emission: Vec3::ONE,
        ..Material::diffuse(Vec3::ONE)
    };
    let image = render(
        &[],
        &material,
        &Ambient::Constant(Vec3::ZERO),
        &Maps {
            diffuse: None,
            emission: Some(tex.clone()),
            normal: None,
        },
    );
    save_for_inspection("texture-emission", &image);
    assert_pixels(
        &image,
        |x, y| texel(x, y).map(|(i, j)| tex.get_pixel(i, j).0),
        Tolerance::channel(1),
    );
}

#[test]
fn a_diffuse_texture_multiplies_m_d_and_m_a() {
    let tex = checker();
    let sun = Light::Directional {
        toward: Vec3::Z,
        color: Vec3::splat(0.8),
    };
    let ambient = Ambient::Constant(Vec3::splat(0.1));
    let image = render(
        &[sun],
        &Material::diffuse(Vec3::ONE),
        &ambient,
        &Maps {
            diffuse: Some(tex.clone()),
            emission: None,
            normal: None,
        },
    );
    assert_pixels(
        &image,
        |x, y| {
            let (i, j) = texel(x, y)?;
            let t = rgb(*tex.get_pixel(i, j));
            let m = Material::diffuse(t);
            let c = shade(Vec3::ZERO, Vec3::Z, EYE, &[sun], &m, &ambient);
            Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
        },
        Tolerance::channel(2),
    );
}

#[test]
fn a_normal_map_tilts_the_normal_in_tangent_space() {
    let encoded = [230u8, 128, 180, 255];
    let map = image::RgbaImage::from_pixel(4, 4, image::Rgba(encoded));
    let sun = Light::Directional {
        toward: Vec3::new(0.0, 0.2, 1.0).normalize(),
        color: Vec3::ONE,
    };
    let material = Material::diffuse(Vec3::splat(0.8));
    let ambient = Ambient::Constant(Vec3::ZERO);
    let image = render(
        &[sun],
        &material,
        &ambient,
        &Maps {
            diffuse: None,
            emission: None,
            normal: Some(map),
        },
    );
    save_for_inspection("texture-normal", &image);
    // Tangent +X, bitangent cross(n, t) = +Y, normal +Z: the decoded map
    // vector is the world normal.
    let m = Vec3::new(encoded[0] as f32, encoded[1] as f32, encoded[2] as f32) / 255.0 * 2.0
        - Vec3::ONE;
    let n = m.normalize();
    let c = shade(Vec3::ZERO, n, EYE, &[sun], &material, &ambient);
    let flat = shade(Vec3::ZERO, Vec3::Z, EYE, &[sun], &material, &ambient);
    assert!(
        (c - flat).abs().max_element() > 0.05,
        "the map must change the shading"
    );
    assert_pixels(
        &image,
        |_, _| Some([unorm(c.x), unorm(c.y), unorm(c.z), 255]),
        Tolerance::channel(2),
    );
}

#[test]
fn mip_chains_are_generated_on_the_gpu_level_by_level() {
    // An 8×4 texture: levels 8×4, 4×2, 2×1, 1×1, each the linear blit
    // (the average of each 2×2, or 2×1, block) of the one above.
    let w = 8;
    let h = 4;
    let texels: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            [
                (i * 37 % 251) as u8,
                (i * 91 % 241) as u8,
                (i * 13) as u8,
                255,
            ]
        })
        .collect();
    let levels = try_with_context(lanterna::Validation::Sync, |ctx| {
        let image =
            ctx.upload_texture("mips", vk::Format::R8G8B8A8_UNORM, (w, h), &texels, true)?;
        assert_eq!(image.mip_levels(), lanterna::commands::mip_count(w, h));
        (0..image.mip_levels())
            .map(|l| ctx.read_image_level_bytes(&image, lanterna::ResourceState::SHADER_READ, 0, l))
            .collect::<lanterna::Result<Vec<_>>>()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(levels.len(), 4);
    assert_eq!(levels[0], texels);
    for l in 1..levels.len() {
        let (pw, ph) = ((w >> (l - 1)).max(1), (h >> (l - 1)).max(1));
        let (cw, ch) = ((w >> l).max(1), (h >> l).max(1));
        assert_eq!(levels[l].len(), (cw * ch * 4) as usize, "level {l}");
        let above =
            |x: u32, y: u32, c: usize| levels[l - 1][((y * pw + x) * 4) as usize + c] as f32;
        for y in 0..ch {
            for x in 0..cw {
                for c in 0..4 {
                    let xs = [2 * x, (2 * x + 1).min(pw - 1)];
                    let ys = [2 * y, (2 * y + 1).min(ph - 1)];
                    let mean = xs
                        .iter()
                        .flat_map(|&a| ys.iter().map(move |&b| (a, b)))
                        .map(|(a, b)| above(a, b, c))
                        .sum::<f32>()
                        / 4.0;
                    let got = levels[l][((y * cw + x) * 4) as usize + c] as f32;
                    assert!(
                        (got - mean).abs() <= 1.0,
                        "level {l} ({x}, {y}) channel {c}: {got} vs {mean}"
                    );
                }
            }
        }
    }
}

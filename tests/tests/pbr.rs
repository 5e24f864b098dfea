//! The metallic–roughness material against docs/lighting.md on the CPU: the
//! split-sum table computed on the GPU against a CPU integration (1 %), and
//! an orthographic sphere (its normal known at every pixel) lit directly,
//! in a white furnace (dielectric and metal), and as a smooth metal,
//! compared pixel by pixel.

use lanterna::glam::Vec3;
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, ResourceState};
use lanterna_passes::ibl::{cube_direction, Environment};
use lanterna_passes::lighting::pbr_equations::{
    ibl_fresnel, prefiltered, shade_pbr, split_sum, SPLIT_SUM_SAMPLES,
};
use lanterna_passes::lighting::{
    Ambient, EnvironmentLight, Light, Orientation, PbrLighting, PbrMaterial, PbrSurface,
    PbrTextures, SceneUniform,
};
use lanterna_passes::prefilter::{level_roughness, Prefilter, FACE, LEVELS, SHEEN_FACE};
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

/// A smooth environment: its prefiltered levels barely depend on how it
/// was resampled into the sky cube.
fn smooth(w: Vec3) -> Vec3 {
    Vec3::new(0.5 + 0.4 * w.x, 0.5 + 0.3 * w.y * w.y, 0.4 - 0.3 * w.z)
}

#[test]
fn the_prefiltered_environment_matches_a_cpu_integration_level_by_level() {
    let env = Environment::from_fn(256, 128, smooth);
    let levels: Vec<Vec<Vec<u8>>> = sync(|ctx| {
        let maps = Prefilter::new(ctx)?.maps(ctx, &env)?;
        (0..LEVELS)
            .map(|level| {
                (0..6)
                    .map(|face| {
                        ctx.read_image_level_bytes(
                            &maps.prefiltered,
                            ResourceState::SHADER_READ,
                            face,
                            level,
                        )
                    })
                    .collect()
            })
            .collect()
    });
    let mut worst = 0.0f32;
    for (level, faces) in levels.iter().enumerate() {
        let size = (FACE >> level).max(1);
        let rough = level_roughness(level as u32);
        for (face, bytes) in faces.iter().enumerate() {
            assert_eq!(bytes.len(), (size * size * 16) as usize);
            for (i, j) in [(0, 0), (size / 2, size / 2), (size - 1, size / 3)] {
                let k = ((j * size + i) * 16) as usize;
                let got = Vec3::from_slice(&bytemuck_f32(&bytes[k..k + 12]));
                let s = (i as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                let t = (j as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                let n = cube_direction(face as u32, s, t);
                // The integral itself (4,096 samples): the GPU's 128, each
                // read from the sky's mip of its solid angle, land near it.
                let want = prefiltered(smooth, n, rough, 4096);
                worst = worst.max((got - want).abs().max_element());
            }
        }
    }
    eprintln!("prefiltered environment: worst difference from the CPU {worst:.4}");
    assert!(worst < 0.01, "worst {worst}");
}

/// The roughest levels over a hard horizon (issue 34: the showcase's
/// roughest metals were mottled): a sky over a darker ground, at every
/// texel of the two roughest levels against the CPU's 4,096-sample
/// integral.
#[test]
fn the_roughest_levels_match_the_integral_over_a_hard_horizon() {
    let (sky, ground) = (Vec3::new(0.4, 0.6, 1.0), Vec3::new(0.15, 0.1, 0.05));
    let hard = move |w: Vec3| if w.y > 0.0 { sky } else { ground };
    let env = Environment::from_fn(512, 256, hard);
    let rough_levels = [LEVELS - 2, LEVELS - 1];
    let levels: Vec<Vec<Vec<u8>>> = sync(|ctx| {
        let maps = Prefilter::new(ctx)?.maps(ctx, &env)?;
        rough_levels
            .iter()
            .map(|&level| {
                (0..6)
                    .map(|face| {
                        ctx.read_image_level_bytes(
                            &maps.prefiltered,
                            ResourceState::SHADER_READ,
                            face,
                            level,
                        )
                    })
                    .collect()
            })
            .collect()
    });
    let mut worst = 0.0f32;
    for (faces, &level) in levels.iter().zip(&rough_levels) {
        let size = (FACE >> level).max(1);
        let rough = level_roughness(level);
        for (face, bytes) in faces.iter().enumerate() {
            for j in 0..size {
                for i in 0..size {
                    let k = ((j * size + i) * 16) as usize;
                    let got = Vec3::from_slice(&bytemuck_f32(&bytes[k..k + 12]));
                    let s = (i as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                    let t = (j as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                    let n = cube_direction(face as u32, s, t);
                    let want = prefiltered(hard, n, rough, 4096);
                    worst =
                        worst.max(((got - want).abs() / want.max(Vec3::splat(0.05))).max_element());
                }
            }
        }
    }
    eprintln!("roughest levels over a hard horizon: worst relative difference {worst:.4}");
    assert!(worst < 0.025, "worst relative difference {worst}");
}

/// Every level of a cube, each face's texels as colours.
fn cube_levels(
    ctx: &lanterna::Context,
    image: &lanterna::Image,
) -> lanterna::Result<Vec<Vec<Vec3>>> {
    (0..LEVELS)
        .map(|level| {
            let mut texels = Vec::new();
            for face in 0..6 {
                let bytes =
                    ctx.read_image_level_bytes(image, ResourceState::SHADER_READ, face, level)?;
                texels.extend(
                    bytemuck_f32(&bytes)
                        .chunks_exact(4)
                        .map(|c| Vec3::new(c[0], c[1], c[2])),
                );
            }
            Ok(texels)
        })
        .collect()
}

/// The sheen environment (issue 34), the sky filtered with the Charlie
/// distribution as the Khronos renderer filters it. Its samples read the
/// sky's coarse mip levels (its first, h = n, the sky's mean), so a
/// point-sampled CPU filter is no reference; what holds: a constant sky
/// stays that constant at every level but the first (black at roughness
/// 0, as in that renderer), and a varying sky comes out between its least
/// and greatest values and flatter than the GGX-prefiltered levels (the
/// sheen's lobe is the wider).
#[test]
fn the_sheen_environment_keeps_a_constant_sky_and_blurs_a_varying_one_more_than_ggx() {
    let c = Vec3::new(0.5, 0.6, 0.7);
    let (constant, sheen, ggx) = sync(|ctx| {
        let prefilter = Prefilter::new(ctx)?;
        let flat = prefilter.maps(ctx, &Environment::constant(c))?;
        let varying = prefilter.maps(ctx, &Environment::from_fn(256, 128, smooth))?;
        Ok((
            cube_levels(ctx, flat.sheen.as_ref().expect("made with it"))?,
            cube_levels(ctx, varying.sheen.as_ref().expect("made with it"))?,
            cube_levels(ctx, &varying.prefiltered)?,
        ))
    });
    for (level, texels) in constant.iter().enumerate() {
        let size = (SHEEN_FACE >> level).max(1) as usize;
        assert_eq!(texels.len(), 6 * size * size);
        let want = if level == 0 { Vec3::ZERO } else { c };
        let worst = texels
            .iter()
            .map(|t| (*t - want).abs().max_element())
            .fold(0.0, f32::max);
        assert!(
            worst < 0.005,
            "constant sky, level {level}: {worst} off {want}"
        );
    }
    let spread = |t: &[Vec3]| {
        let (lo, hi) = t.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), v| (lo.min(*v), hi.max(*v)),
        );
        (lo, hi)
    };
    let (sky_lo, sky_hi) = (Vec3::new(0.1, 0.5, 0.1), Vec3::new(0.9, 0.8, 0.7));
    for level in 1..LEVELS as usize {
        let (lo, hi) = spread(&sheen[level]);
        assert!(
            lo.cmpge(sky_lo - 0.01).all() && hi.cmple(sky_hi + 0.01).all(),
            "level {level}: {lo}..{hi} outside the sky's {sky_lo}..{sky_hi}"
        );
        let (glo, ghi) = spread(&ggx[level]);
        let (s, g) = ((hi - lo).max_element(), (ghi - glo).max_element());
        eprintln!("level {level}: sheen spread {s:.3}, GGX spread {g:.3}");
        assert!(s < g, "level {level}: the sheen spreads {s}, GGX {g}");
    }
}

fn bytemuck_f32(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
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

/// Filtered importance sampling: a small, very bright sun (2° wide, 4,000
/// times the sky) filtered at roughness 0.4 gives a smooth highlight, each
/// texel near its neighbours' mean; reading every sample from the sky's
/// top level left a speckle of sample hits and misses.
#[test]
fn a_small_bright_sun_leaves_no_speckle_in_the_prefiltered_environment() {
    // Toward +Z, 30° up: the middle of face 4 (+Z), above its centre.
    let sun = Vec3::new(0.0, 0.5, 0.866);
    let env = Environment::from_fn(1024, 512, |w| {
        let sky = Vec3::new(0.3, 0.45, 0.8);
        if w.dot(sun) > 1f32.to_radians().cos() {
            sky + Vec3::splat(2000.0)
        } else {
            sky
        }
    });
    let level = 2u32; // roughness 0.4
    let size = (FACE >> level).max(1);
    let bytes = sync(|ctx| {
        let maps = Prefilter::new(ctx)?.maps(ctx, &env)?;
        ctx.read_image_level_bytes(&maps.prefiltered, ResourceState::SHADER_READ, 4, level)
    });
    let at = |i: u32, j: u32| {
        let k = ((j * size + i) * 16) as usize;
        f32::from_le_bytes(bytes[k + 4..k + 8].try_into().unwrap())
    };
    // The brightest texel of the face and a window around it.
    let (mut bi, mut bj, mut peak) = (0, 0, 0.0f32);
    for j in 1..size - 1 {
        for i in 1..size - 1 {
            if at(i, j) > peak {
                (bi, bj, peak) = (i, j, at(i, j));
            }
        }
    }
    assert!(peak > 1.0, "the sun's highlight is there: {peak}");
    let mut worst = 0.0f32;
    for j in bj.saturating_sub(8).max(1)..(bj + 8).min(size - 1) {
        for i in bi.saturating_sub(8).max(1)..(bi + 8).min(size - 1) {
            let mean = (at(i - 1, j) + at(i + 1, j) + at(i, j - 1) + at(i, j + 1)) / 4.0;
            worst = worst.max((at(i, j) - mean).abs() / peak);
        }
    }
    eprintln!("prefiltered sun: peak {peak:.1}, worst departure from the neighbours' mean {worst:.4} of the peak");
    // Measured: 0.058 with filtered importance sampling, 0.98 with every
    // sample read from the top level (one sample's hit made a texel 2.5x
    // its neighbours).
    assert!(worst < 0.1, "speckle: {worst}");
}

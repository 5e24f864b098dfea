//! Image-based lighting: SH projection on the GPU against the CPU, and the
//! irradiance cubemap against the analytic integrals of a constant and a
//! two-color sky/ground environment. Validation-clean with sync validation.

use lanterna::glam::Vec3;
use lanterna::Validation;
use lanterna_passes::ibl::{cube_direction, Environment, Ibl};
use lanterna_passes::lighting::equations::sh2_irradiance;
use lanterna_tests::try_with_context;

fn max_diff(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max)
}

#[test]
fn sh_of_a_constant_environment_gives_back_the_constant_on_the_cpu() {
    let c = Vec3::new(0.3, 0.5, 0.7);
    let l = Environment::constant(c).project_sh();
    assert!(
        (l[0] - c * 0.282_095 * 4.0 * std::f32::consts::PI)
            .abs()
            .max_element()
            < 2e-3,
        "{:?}",
        l[0]
    );
    assert!(l[1..].iter().all(|v| v.abs().max_element() < 2e-3), "{l:?}");
    for n in [Vec3::X, -Vec3::Y, Vec3::new(0.3, 0.6, -0.2).normalize()] {
        assert!((sh2_irradiance(&l, n) - c).abs().max_element() < 2e-3);
    }
}

#[test]
fn gpu_sh_projection_matches_the_cpu() {
    let env = Environment::sunny_sky(Vec3::new(0.4, 0.6, 0.3), Vec3::splat(20.0), 0.08);
    let cpu = env.project_sh();
    let (gpu, constant) = try_with_context(Validation::Sync, |ctx| {
        let ibl = Ibl::new(ctx)?;
        Ok((
            ibl.project_sh(ctx, &env)?,
            ibl.project_sh(ctx, &Environment::constant(Vec3::new(0.2, 0.4, 0.6)))?,
        ))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let scale = cpu
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f32::max);
    assert!(
        max_diff(&gpu, &cpu) < 1e-3 * scale.max(1.0),
        "gpu {gpu:?}\ncpu {cpu:?}"
    );
    // SH order 2 projected on the GPU from a constant environment is that constant.
    for n in [Vec3::Y, Vec3::new(-0.5, 0.1, 0.8).normalize()] {
        assert!(
            (sh2_irradiance(&constant, n) - Vec3::new(0.2, 0.4, 0.6))
                .abs()
                .max_element()
                < 2e-3
        );
    }
}

/// Every texel of the irradiance cubemap of `env`, with its direction.
fn cubemap(env: &Environment, face: u32) -> Vec<(Vec3, Vec3)> {
    try_with_context(Validation::Sync, |ctx| {
        let ibl = Ibl::new(ctx)?;
        let cube = ibl.irradiance_cubemap(ctx, env, face)?;
        let mut out = Vec::new();
        for f in 0..6 {
            let bytes = ctx.read_image_layer_bytes(&cube, Ibl::cubemap_state(), f)?;
            let floats: Vec<f32> = bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
            for y in 0..face {
                for x in 0..face {
                    let (s, t) = (
                        (x as f32 + 0.5) / face as f32 * 2.0 - 1.0,
                        (y as f32 + 0.5) / face as f32 * 2.0 - 1.0,
                    );
                    let k = ((y * face + x) * 4) as usize;
                    out.push((
                        cube_direction(f, s, t),
                        Vec3::new(floats[k], floats[k + 1], floats[k + 2]),
                    ));
                }
            }
        }
        Ok(out)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_irradiance_cubemap_of_a_constant_environment_is_that_constant() {
    let c = Vec3::new(0.25, 0.5, 1.0);
    let texels = cubemap(&Environment::constant(c), 8);
    assert_eq!(texels.len(), 6 * 64);
    let worst = texels
        .iter()
        .map(|(_, e)| ((*e - c) / c).abs().max_element())
        .fold(0.0, f32::max);
    assert!(worst < 0.01, "worst relative error {worst}");
}

#[test]
fn the_irradiance_of_sky_and_ground_matches_its_analytic_integral() {
    // E(n) = (1 + n.y)/2 sky + (1 − n.y)/2 ground for a sky above and a
    // ground below the horizon (the hemispheric model, exactly).
    let (sky, ground) = (Vec3::new(0.9, 0.95, 1.0), Vec3::new(0.3, 0.2, 0.1));
    let env = Environment::sky_ground(sky, ground);
    let texels = cubemap(&env, 8);
    let mut worst = 0.0f32;
    for (n, e) in &texels {
        let analytic = (1.0 + n.y) / 2.0 * sky + (1.0 - n.y) / 2.0 * ground;
        worst = worst.max((*e - analytic).abs().max_element());
        // The CPU's brute-force integral over the equirectangular texels agrees too.
        if n.x > 0.9 || n.y.abs() > 0.9 {
            let cpu = env.irradiance(*n);
            assert!(
                (cpu - analytic).abs().max_element() < 0.01,
                "cpu {cpu} analytic {analytic} at {n}"
            );
        }
    }
    assert!(worst < 0.02, "worst absolute error {worst}");
}

#[test]
fn face_coordinates_invert_cube_directions() {
    use lanterna_passes::ibl::face_coordinates;
    for face in 0..6 {
        for (s, t) in [(0.0, 0.0), (0.5, -0.25), (-0.9, 0.7)] {
            let (f, s2, t2) = face_coordinates(cube_direction(face, s, t));
            assert_eq!(f, face);
            assert!(
                (s - s2).abs() < 1e-5 && (t - t2).abs() < 1e-5,
                "face {face}: ({s}, {t}) -> ({s2}, {t2})"
            );
        }
    }
}

#[test]
fn six_faces_and_radiance_hdr_files_load() {
    let colors = [
        Vec3::X,
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::Z,
        Vec3::splat(0.5),
        Vec3::splat(2.0),
        Vec3::new(1.0, 1.0, 0.0),
    ];
    let faces: [image::Rgb32FImage; 6] = std::array::from_fn(|i| {
        image::Rgb32FImage::from_pixel(8, 8, image::Rgb([colors[i].x, colors[i].y, colors[i].z]))
    });
    let env = Environment::from_faces(&faces).unwrap();
    assert_eq!((env.width, env.height), (32, 16));
    let lookup = |w: Vec3| {
        // The texel whose direction is closest to w.
        let mut best = (f32::MIN, Vec3::ZERO);
        for j in 0..env.height {
            for i in 0..env.width {
                let d = lanterna_passes::ibl::texel_direction(i, j, env.width, env.height).0;
                if d.dot(w) > best.0 {
                    best = (d.dot(w), env.texels[(j * env.width + i) as usize]);
                }
            }
        }
        best.1
    };
    assert_eq!(lookup(Vec3::X), colors[0]);
    assert_eq!(lookup(-Vec3::X), colors[1]);
    assert_eq!(lookup(Vec3::Y), colors[2]);
    assert_eq!(lookup(-Vec3::Z), colors[5]);
    let bad = image::Rgb32FImage::new(4, 8);
    let mut broken = faces.clone();
    broken[3] = bad;
    assert!(Environment::from_faces(&broken)
        .unwrap_err()
        .to_string()
        .contains("six square faces"));

    // A Radiance .hdr written and loaded back (RGBE keeps ~1 % precision).
    let sky = Environment::sunny_sky(Vec3::new(0.3, 0.8, 0.2), Vec3::splat(10.0), 0.1);
    let path = std::env::temp_dir().join(format!("lanterna-sky-{}.hdr", std::process::id()));
    let pixels: Vec<image::Rgb<f32>> = sky
        .texels
        .iter()
        .map(|t| image::Rgb([t.x, t.y, t.z]))
        .collect();
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    image::codecs::hdr::HdrEncoder::new(file)
        .encode(&pixels, sky.width as usize, sky.height as usize)
        .unwrap();
    let loaded = Environment::load(&path).unwrap();
    assert_eq!((loaded.width, loaded.height), (sky.width, sky.height));
    let worst = sky
        .texels
        .iter()
        .zip(&loaded.texels)
        .map(|(a, b)| ((*a - *b).abs() / a.max(Vec3::splat(1e-3))).max_element())
        .fold(0.0, f32::max);
    assert!(worst < 0.02, "worst relative error {worst}");
    assert!(
        Environment::load(std::path::Path::new("/nonexistent/sky.hdr"))
            .unwrap_err()
            .to_string()
            .contains("/nonexistent/sky.hdr")
    );
    let _ = std::fs::remove_file(&path);
}

/// `Environment::rotated` turns about +Y: a turn by `360 / width` degrees
/// moves every column by one, exactly; a full turn gives the environment
/// back; and the turned environment's radiance along a direction is the
/// original's along that direction turned back (checked through
/// `texel_direction` for a smooth environment).
#[test]
fn rotated_environments_turn_about_y() {
    let f = |d: Vec3| Vec3::new(0.5 + 0.4 * d.x, 0.5 + 0.4 * d.z, 0.5 + 0.2 * d.y);
    let env = Environment::from_fn(64, 32, f);
    let one = env.rotated(360.0 / 64.0);
    for j in 0..32 {
        for i in 0..64 {
            let k = (j * 64 + i) as usize;
            let from = (j * 64 + (i + 63) % 64) as usize;
            assert_eq!(one.texels[k], env.texels[from]);
        }
    }
    assert!(max_diff(&env.rotated(360.0).texels, &env.texels) < 1e-6);
    // Turned by 90°: what was along +X now shows along +Z, as the Khronos
    // renderer's rotation turns it (rotateY(-90°) of each direction).
    let turned = env.rotated(90.0);
    for j in 0..32 {
        for i in 0..64 {
            let (d, _) = lanterna_passes::ibl::texel_direction(i, j, 64, 32);
            // rotateY(+90°) of d: (d.z, d.y, -d.x).
            let back = Vec3::new(d.z, d.y, -d.x);
            let got = turned.texels[(j * 64 + i) as usize];
            assert!(
                (got - f(back)).abs().max_element() < 1e-4,
                "{i},{j}: {got} vs {}",
                f(back)
            );
        }
    }
}

/// `env`'s texels repeated `sx`×`sy` times each: the same picture at a
/// size the projection needs no cells for.
fn upsampled(env: &Environment, sx: u32, sy: u32) -> Environment {
    let (w, h) = (env.width * sx, env.height * sy);
    let texels = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| env.texels[((j / sy) * env.width + i / sx) as usize])
        .collect();
    Environment {
        width: w,
        height: h,
        texels,
    }
}

#[test]
fn sh_of_a_panorama_of_one_texel_row_or_column_is_its_area_integral() {
    // Issue 34: a 1×1 or 1×N panorama under sh2 lit the scene saturated
    // white, N×1 too bright (the midpoint rule counted 2π² steradians
    // for one row, and one direction for a whole column's ring).
    let c = Vec3::new(0.2, 0.4, 0.6);
    let band = |w: u32, h: u32| {
        // Sky over ground, varying around too: columns and rows differ.
        Environment {
            width: w,
            height: h,
            texels: (0..w * h)
                .map(|k| {
                    let (i, j) = (k % w, k / w);
                    let up = (j as f32 + 0.5) / h as f32;
                    let around = (i as f32 + 0.5) / w as f32;
                    Vec3::new(1.0 - up, 0.5 + 0.4 * around, up)
                })
                .collect(),
        }
    };
    let sizes = [(1, 1), (1, 4096), (4096, 1), (1, 7), (9, 1), (64, 32)];
    let panoramas: Vec<Environment> = sizes
        .iter()
        .map(|&(w, h)| band(w, h))
        .chain(sizes.iter().map(|&(w, h)| Environment {
            width: w,
            height: h,
            texels: vec![c; (w * h) as usize],
        }))
        .collect();
    let gpu: Vec<[Vec3; 9]> = try_with_context(Validation::Sync, |ctx| {
        let ibl = Ibl::new(ctx)?;
        panoramas.iter().map(|p| ibl.project_sh(ctx, p)).collect()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    for (p, gpu) in panoramas.iter().zip(&gpu) {
        let size = (p.width, p.height);
        let cpu = p.project_sh();
        // The same picture at a size of at least 64×32 texels, where every
        // texel is integrated at its centre.
        let big = upsampled(p, 64u32.div_ceil(p.width), 32u32.div_ceil(p.height));
        let reference = big.project_sh();
        assert!(
            max_diff(&cpu, &reference) < 1e-3,
            "{size:?}: {cpu:?} {reference:?}"
        );
        assert!(
            max_diff(gpu, &cpu) < 2e-3,
            "{size:?}: gpu {gpu:?} cpu {cpu:?}"
        );
        if p.texels.iter().all(|&t| t == c) {
            for n in [
                Vec3::Y,
                -Vec3::Y,
                Vec3::X,
                Vec3::new(0.3, -0.5, 0.8).normalize(),
            ] {
                let e = sh2_irradiance(gpu, n);
                assert!((e - c).abs().max_element() < 3e-3, "{size:?} at {n}: {e}");
            }
        }
    }
}

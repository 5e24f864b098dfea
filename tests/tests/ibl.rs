//! Image-based lighting: SH projection on the GPU against the CPU, and the
//! irradiance cubemap against the analytic integrals of a constant and a
//! two-color sky/ground environment. Validation-clean with sync validation.

use lanterna::glam::Vec3;
use lanterna::Validation;
use lanterna_passes::ibl::{cube_direction, Environment, Ibl};
use lanterna_passes::lighting::spec::sh2_irradiance;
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

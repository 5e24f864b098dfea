//! The environment filtered for the metallic–roughness material's light:
//! the prefiltered levels against a CPU integration (a smooth sky, and the
//! roughest levels over a hard horizon), the sheen's Charlie-filtered levels
//! against what must hold of them, and a small bright sun filtered without
//! speckle.

use lanterna::glam::Vec3;
use lanterna::ResourceState;
use lanterna_passes::ibl::{cube_direction, Environment};
use lanterna_passes::lighting::pbr_equations::prefiltered;
use lanterna_passes::prefilter::{level_roughness, Prefilter, FACE, LEVELS, SHEEN_FACE};
use lanterna_tests::try_with_context;

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(lanterna::Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// A smooth environment: its prefiltered levels barely depend on how it
/// was resampled into the sky cube.
fn smooth(w: Vec3) -> Vec3 {
    Vec3::new(0.5 + 0.4 * w.x, 0.5 + 0.3 * w.y * w.y, 0.4 - 0.3 * w.z)
}

#[test]
fn the_prefiltered_environment_matches_a_cpu_integration_level_by_level() {
    let env = Environment::from_fn(256, 128, smooth);
    let levels = sync(|ctx| cube_levels(ctx, &Prefilter::new(ctx)?.maps(ctx, &env)?.prefiltered));
    let mut worst = 0.0f32;
    for (level, texels) in levels.iter().enumerate() {
        let size = (FACE >> level).max(1);
        let rough = level_roughness(level as u32);
        assert_eq!(texels.len(), (6 * size * size) as usize);
        for face in 0..6 {
            for (i, j) in [(0, 0), (size / 2, size / 2), (size - 1, size / 3)] {
                let got = texels[((face * size + j) * size + i) as usize];
                let s = (i as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                let t = (j as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                let n = cube_direction(face, s, t);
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
    let levels = sync(|ctx| cube_levels(ctx, &Prefilter::new(ctx)?.maps(ctx, &env)?.prefiltered));
    let mut worst = 0.0f32;
    for level in [LEVELS - 2, LEVELS - 1] {
        let size = (FACE >> level).max(1);
        let rough = level_roughness(level);
        let texels = &levels[level as usize];
        for face in 0..6 {
            for j in 0..size {
                for i in 0..size {
                    let got = texels[((face * size + j) * size + i) as usize];
                    let s = (i as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                    let t = (j as f32 + 0.5) / size as f32 * 2.0 - 1.0;
                    let n = cube_direction(face, s, t);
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

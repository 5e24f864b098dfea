//! Tone mapping on the graph against each operator's formula: a ramp of
//! linear radiance (grey from 0 to 16, and saturated colours) mapped by the
//! pass into an sRGB image, every pixel within 1/255 of the CPU twin
//! (`ToneMapping::apply`) encoded with the exact sRGB curve; and the
//! operators' own anchors (Neutral keeps colours below 0.76, ACES (Hill)
//! maps 0 near 0, everything ends at or below 1).

use lanterna::glam::Vec3;
use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{vk, ResourceState};
use lanterna_passes::tonemap::{pbr_neutral, ToneMap, ToneMapping, TonemapPass};
use lanterna_tests::raster::srgb8;
use lanterna_tests::try_with_context;

const W: u32 = 64;
const H: u32 = 4;

/// Radiance of ramp texel (i, row): grey in row 0 (0 to 16, quadratic),
/// then red, green-blue and a warm colour scaled the same way.
fn ramp(i: u32, row: u32) -> Vec3 {
    let t = i as f32 / (W - 1) as f32;
    let level = 16.0 * t * t;
    let tint = [
        Vec3::ONE,
        Vec3::new(1.0, 0.1, 0.05),
        Vec3::new(0.05, 0.6, 1.0),
        Vec3::new(1.0, 0.7, 0.3),
    ][row as usize];
    tint * level
}

#[test]
fn each_operator_maps_a_ramp_as_its_formula_does() {
    let mut bytes = Vec::new();
    for row in 0..H {
        for i in 0..W {
            let c = ramp(i, row);
            for v in [c.x, c.y, c.z, 1.0] {
                bytes.extend(v.to_le_bytes());
            }
        }
    }
    for operator in ToneMap::ALL {
        for exposure in [1.0f32, 0.5] {
            let mapping = ToneMapping { operator, exposure };
            let image = try_with_context(lanterna::Validation::Sync, |ctx| {
                let hdr =
                    ctx.upload_texels("ramp", vk::Format::R32G32B32A32_SFLOAT, W, H, &bytes)?;
                let pass = TonemapPass::new(ctx)?;
                let mut runner = GraphRunner::new(ctx)?;
                let mut g = RenderGraph::new();
                let input = g.import_image("ramp", &hdr, ResourceState::SHADER_READ);
                let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_SRGB, W, H));
                pass.declare(&mut g, input, out, mapping);
                g.output(out, Output::Readback);
                runner.run(g)?.rgba8(out)
            })
            .unwrap_or_else(|e| panic!("{e}"));
            let mut worst = 0u8;
            for row in 0..H {
                for i in 0..W {
                    let want = mapping.apply(ramp(i, row));
                    let got = image.get_pixel(i, row).0;
                    for k in 0..3 {
                        worst = worst.max(got[k].abs_diff(srgb8(want[k])));
                    }
                }
            }
            assert!(
                worst <= 1,
                "{} at exposure {exposure}: worst difference {worst}/255",
                operator.name()
            );
        }
    }
}

#[test]
fn the_operators_keep_their_anchors() {
    // Neutral: colours below 0.76 (after the small toe offset) pass as they
    // are; a highlight rolls off toward white below 1.
    let c = Vec3::new(0.5, 0.3, 0.2);
    let offset = 0.04;
    assert!(
        (pbr_neutral(c) - (c - Vec3::splat(offset)))
            .abs()
            .max_element()
            < 1e-6
    );
    let bright = pbr_neutral(Vec3::new(8.0, 4.0, 2.0));
    assert!(
        bright.max_element() < 1.0 && bright.max_element() > 0.95,
        "{bright}"
    );
    assert!(
        bright.x - bright.z < 0.5,
        "desaturated toward white: {bright}"
    );
    // ACES (Hill): black stays near black, huge values end at 1.
    let aces = ToneMapping::new(ToneMap::AcesHill);
    assert!(aces.apply(Vec3::ZERO).max_element() < 0.01);
    assert!(
        (aces.apply(Vec3::splat(1000.0)) - Vec3::ONE)
            .abs()
            .max_element()
            < 0.02
    );
    // None clamps; exposure scales before every operator.
    let none = ToneMapping {
        operator: ToneMap::None,
        exposure: 2.0,
    };
    assert_eq!(
        none.apply(Vec3::new(0.25, 0.75, -1.0)),
        Vec3::new(0.5, 1.0, 0.0)
    );
    // Names round-trip and unknown ones are named.
    for t in ToneMap::ALL {
        assert_eq!(t.name().parse::<ToneMap>(), Ok(t));
    }
    assert!("filmic".parse::<ToneMap>().unwrap_err().contains("neutral"));
}

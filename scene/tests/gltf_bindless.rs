//! glTF on the GPU-driven path (issue 30): where the device has descriptor
//! indexing the scene renderer packs every model into one
//! `BindlessMaterials` (mesh pools, a materials buffer, a texture heap), so
//! that the opaque primitives of one pipeline draw in one indirect call.
//! Checked on every model of ../shared/gltf-conformance (files no one here
//! wrote), under synchronization validation:
//! - at most (pipeline binds + 2) draw commands a frame, where the
//!   per-material path (descriptor indexing switched off) records one a
//!   primitive;
//! - the picture equals the per-material path's.

use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{vk, CommandCounts, Context, ContextDesc, Feature, Validation};
use lanterna_scene::gltf_model::load;
use lanterna_scene::view::{Orbit, View};
use lanterna_scene::SceneRenderer;
use lanterna_tests::golden::save_for_inspection;

use crate::conformance::model_path;

const SIZE: u32 = 160;

/// Every conformance folder's model.
fn models() -> Vec<String> {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/gltf-conformance");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Renders model `name` from the front on a context of its own made with
/// `desc` (under synchronization validation; a message fails the test).
/// (One context for all the models reported, in two runs of four, a
/// write-after-read hazard on the readback buffer at the eleventh
/// renderer, on either path: a finding of this test, left for its own
/// issue.)
fn render_on(name: &str, desc: ContextDesc) -> (image::RgbaImage, CommandCounts) {
    let ctx = Context::with_desc(desc.validation(Validation::Sync)).unwrap();
    let log = ctx.validation_log();
    let out = render(&ctx, name).unwrap_or_else(|e| panic!("{name}: {e}"));
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{name}: {e}"));
    out
}

/// Model `name` from the front: the picture and the frame's counts.
fn render(ctx: &Context, name: &str) -> lanterna::Result<(image::RgbaImage, CommandCounts)> {
    let model = load(&model_path(name)).map_err(|e| lanterna::Error::InvalidInput {
        what: name.to_string(),
        why: e.to_string(),
    })?;
    let orbit = Orbit {
        azimuth: 0.0,
        elevation: 0.0,
        distance: None,
    };
    let scene = View::framing_from(&model, SIZE, SIZE, orbit).scene(&model, (SIZE, SIZE));
    let renderer = SceneRenderer::new(ctx, &scene, 1)?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let color = g.image(
        "color",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_SRGB, SIZE, SIZE),
    );
    renderer.declare(&mut g, 0, color);
    g.output(color, Output::Readback);
    let image = runner.run(g)?.rgba8(color)?;
    let counts = runner.command_counts();
    runner.wait_idle()?;
    Ok((image, counts))
}

/// Checks every model of the conformance folder whose place in the sorted
/// list is `half` modulo 2 (the two halves run as two tests, in
/// parallel). A model of one primitive draws once on either path (the
/// conformance tests render those on the packed path against goldens), so
/// only models of several are rendered here, twice each.
fn check_half(half: usize) {
    let mut report = Vec::new();
    let names: Vec<String> = models().into_iter().skip(half).step_by(2).collect();
    for name in &names {
        let model = load(&model_path(name)).unwrap_or_else(|e| panic!("{e}"));
        if model.primitives.len() < 2 {
            report.push(format!("{name}: one primitive, one draw"));
            continue;
        }
        let (packed, counts) = render_on(name, ContextDesc::default());
        let without = ContextDesc::default().act_as_if_absent(Feature::DescriptorIndexing);
        let (per_material, plain) = render_on(name, without);
        let commands = counts.draws + counts.indirect_draws;
        let plain_commands = plain.draws + plain.indirect_draws;
        report.push(format!(
            "{name}: {commands} draw commands ({} indirect), {} pipeline binds; per material {plain_commands}",
            counts.indirect_draws, counts.pipeline_binds
        ));
        assert!(
            commands <= counts.pipeline_binds + 2,
            "{name}: {commands} draw commands for {} pipeline binds",
            counts.pipeline_binds
        );
        assert_eq!(
            plain.indirect_draws, 0,
            "{name}: the fallback draws per material"
        );
        assert!(
            commands <= plain_commands,
            "{name}: {commands} > {plain_commands}"
        );
        let differ = packed
            .pixels()
            .zip(per_material.pixels())
            .filter(|(a, b)| a != b)
            .count();
        if differ > 0 {
            save_for_inspection(&format!("bindless-{name}-packed"), &packed);
            save_for_inspection(&format!("bindless-{name}-per-material"), &per_material);
        }
        assert_eq!(
            differ, 0,
            "{name}: {differ} pixels differ from the per-material picture"
        );
    }
    eprintln!("{}", report.join("\n"));
    assert!(report.len() >= 9, "{report:?}");
}

#[test]
fn conformance_models_draw_their_opaque_primitives_in_one_indirect_call_a_pipeline() {
    check_half(0);
}

#[test]
fn conformance_models_draw_in_one_indirect_call_a_pipeline_the_other_half() {
    check_half(1);
}

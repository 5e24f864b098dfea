//! The render-graph compiler's rules on plain data, without a device:
//! culling keeps what outputs need, an import's last state, cycles and
//! reads of what nothing wrote refused with their names, declaration
//! errors gathered, and transients alive at once never sharing bytes. The
//! exact barrier lists are in graph_plan.rs.

use lanterna::graph::{
    compile, Access, GraphDesc, ImageInfo, LoadOp, Origin, Output, PassKind, RenderGraph,
    ResourceState, ShaderUse,
};
use lanterna::vk;
use lanterna::GraphError;

use crate::graph_plan::{image4, pass4};
use vk::AccessFlags2 as A;
use vk::ImageLayout as L;
use vk::PipelineStageFlags2 as S;

const RGBA8: vk::Format = vk::Format::R8G8B8A8_UNORM;

#[test]
fn culling_keeps_what_outputs_need_transitively_and_side_effects() {
    let mut desc = GraphDesc::default();
    let image = image4;
    desc.resources.push(image("a", Origin::Transient));
    desc.resources.push(image("b", Origin::Transient));
    desc.resources.push(image("unused", Origin::Transient));
    let history = ResourceState {
        layout: L::SHADER_READ_ONLY_OPTIMAL,
        stage: S::FRAGMENT_SHADER,
        access: A::SHADER_SAMPLED_READ,
    };
    desc.resources
        .push(image("history", Origin::Imported(history)));
    desc.resources[1].output = Some(Output::Present);
    let pass = |name: &str, uses| pass4(name, PassKind::Graphics, uses);
    desc.passes.push(pass(
        "make-a",
        vec![(0, Access::ColorAttachment(LoadOp::DontCare))],
    ));
    desc.passes.push(pass(
        "make-unused",
        vec![(2, Access::ColorAttachment(LoadOp::DontCare))],
    ));
    desc.passes.push(pass(
        "a-to-b",
        vec![
            (0, Access::Sampled(ShaderUse::Fragment)),
            (1, Access::ColorAttachment(LoadOp::DontCare)),
        ],
    ));
    // Reads the imported history, then writes it: a side effect, kept.
    desc.passes.push(pass(
        "update-history",
        vec![(3, Access::ColorAttachment(LoadOp::Load))],
    ));
    let plan = compile(&desc).unwrap();
    assert_eq!(plan.order, vec![0, 2, 3]);
    assert_eq!(plan.culled, vec![1]);
    // Present leaves b in PRESENT_SRC_KHR.
    assert_eq!(plan.final_barriers[0].new_layout, L::PRESENT_SRC_KHR);
    // The imported history starts sampled: its first barrier starts there.
    let h = plan.barriers[2][0];
    assert_eq!(
        (h.resource, h.old_layout, h.src_stage),
        (3, L::SHADER_READ_ONLY_OPTIMAL, S::FRAGMENT_SHADER)
    );
    assert!(
        plan.placements[3].is_none(),
        "imported resources are never placed"
    );
}

#[test]
fn an_image_imported_undefined_is_left_as_its_last_pass_left_it() {
    // A scratch image imported UNDEFINED (its contents not wanted before
    // or after) and not an output: no image may be transitioned to
    // UNDEFINED, so the frame ends with no barrier for it, while an
    // imported image with a defined state returns to that state.
    let mut desc = GraphDesc::default();
    let image = image4;
    desc.resources
        .push(image("scratch", Origin::Imported(ResourceState::UNDEFINED)));
    desc.resources
        .push(image("kept", Origin::Imported(ResourceState::SHADER_READ)));
    let pass = |name: &str, uses| pass4(name, PassKind::Compute, uses);
    desc.passes.push(pass(
        "fill",
        vec![(0, Access::StorageWrite(ShaderUse::Compute))],
    ));
    desc.passes.push(pass(
        "filter",
        vec![
            (0, Access::StorageRead(ShaderUse::Compute)),
            (1, Access::StorageWrite(ShaderUse::Compute)),
        ],
    ));
    let plan = compile(&desc).unwrap();
    assert_eq!(plan.order, vec![0, 1]);
    assert_eq!(plan.final_barriers.len(), 1, "{:?}", plan.final_barriers);
    let f = plan.final_barriers[0];
    assert_eq!(
        (f.resource, f.old_layout, f.new_layout),
        (1, L::GENERAL, L::SHADER_READ_ONLY_OPTIMAL)
    );
}

#[test]
fn a_cycle_is_an_error_naming_the_passes() {
    let mut g = RenderGraph::new();
    let x = g.image("x", ImageInfo::new_2d(RGBA8, 4, 4));
    let y = g.image("y", ImageInfo::new_2d(RGBA8, 4, 4));
    g.add_pass("first")
        .write_color(x, LoadOp::DontCare)
        .after("second");
    g.add_pass("second")
        .read(x)
        .write_color(y, LoadOp::DontCare);
    g.output(y, Output::Readback);
    let err = g.compile().unwrap_err();
    assert_eq!(
        err.graph_error(),
        Some(&GraphError::Cycle {
            passes: vec!["first".into(), "second".into(), "first".into()]
        }),
        "{err}"
    );
    assert!(err
        .to_string()
        .contains("the passes 'first' → 'second' → 'first' form a cycle"));
}

#[test]
fn reading_what_nothing_wrote_is_an_error_naming_pass_and_resource() {
    let mut g = RenderGraph::new();
    let x = g.image("gbuffer", ImageInfo::new_2d(RGBA8, 4, 4));
    let out = g.image("out", ImageInfo::new_2d(RGBA8, 4, 4));
    g.add_pass("lighting")
        .read(x)
        .write_color(out, LoadOp::DontCare);
    g.add_pass("geometry").write_color(x, LoadOp::DontCare);
    g.output(out, Output::Readback);
    let err = g.compile().unwrap_err();
    assert_eq!(
        err.graph_error(),
        Some(&GraphError::ReadBeforeWrite {
            pass: "lighting".into(),
            resource: "gbuffer".into(),
            written_by_later: Some("geometry".into()),
        }),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("('geometry' writes it, but is declared after)"),
        "{err}"
    );
}

#[test]
fn declaration_errors() {
    let mut other = RenderGraph::new();
    let foreign = other.image("foreign", ImageInfo::new_2d(RGBA8, 4, 4));
    let mut g = RenderGraph::new();
    let out = g.image("out", ImageInfo::new_2d(RGBA8, 4, 4));
    g.add_pass("p")
        .read(foreign)
        .write_color(out, LoadOp::DontCare);
    g.output(out, Output::Readback);
    let err = g.compile().unwrap_err();
    assert_eq!(
        err.graph_error(),
        Some(&GraphError::ForeignHandle {
            what: "pass 'p'".into()
        }),
        "{err}"
    );

    let mut g = RenderGraph::new();
    let img = g.image("img", ImageInfo::new_2d(RGBA8, 4, 4).mips(2));
    g.add_compute_pass("c").write_color(img, LoadOp::DontCare);
    g.add_pass("m")
        .read_mip(img, 0)
        .write_color_mip(img, 0, LoadOp::DontCare);
    g.add_pass("far").write_color_mip(img, 5, LoadOp::DontCare);
    let err = g.compile().unwrap_err();
    let Some(GraphError::Declaration(all)) = err.graph_error() else {
        panic!("two mistakes, both reported: {err}");
    };
    assert!(
        matches!(&all[0], GraphError::WrongAccess { pass, resource, access, .. }
            if pass == "c" && resource == "img" && access.starts_with("ColorAttachment")),
        "{all:?}"
    );
    assert!(
        matches!(&all[1], GraphError::OutsideImage { pass, image, .. } if pass == "far" && image == "img"),
        "{all:?}"
    );
    let err = err.to_string();
    assert!(
        err.contains("pass 'c' (Compute) cannot use 'img' as ColorAttachment"),
        "{err}"
    );

    let mut g = RenderGraph::new();
    let img = g.image("img", ImageInfo::new_2d(RGBA8, 4, 4));
    g.add_pass("w").write_color(img, LoadOp::DontCare);
    g.add_pass("feedback")
        .read(img)
        .write_color(img, LoadOp::Load);
    g.output(img, Output::Readback);
    let err = g.compile().unwrap_err();
    assert!(
        matches!(err.graph_error(), Some(GraphError::TwoLayouts { pass, resource, mip: 0, layer: 0, .. })
            if pass == "feedback" && resource == "img"),
        "{err}"
    );
}

/// Hundreds of transients alive at once (a fan-in) take the placement's
/// fast path: still no two of overlapping lifetime share a byte, those that
/// die early still share memory, and the gather pass has one barrier per
/// input.
#[test]
fn many_transients_alive_at_once_never_share_bytes() {
    let mut g = RenderGraph::new();
    let mut inputs = Vec::new();
    for i in 0..300 {
        // Short-lived scratch before each input: its bytes can be reused.
        let scratch = g.buffer(&format!("scratch{i}"), 4096);
        let b = g.buffer(&format!("in{i}"), 1024 + 16 * i as u64);
        g.add_compute_pass(&format!("scratch{i}"))
            .storage_write(scratch);
        g.add_compute_pass(&format!("make{i}"))
            .storage_read(scratch)
            .storage_write(b);
        inputs.push(b);
    }
    let sum = g.buffer("sum", 256);
    let mut gather = g.add_compute_pass("gather");
    for &b in &inputs {
        gather = gather.storage_read(b);
    }
    gather.storage_write(sum);
    g.output(sum, Output::Export(None));
    let plan = compile(g.desc()).unwrap();
    let placed: Vec<_> = plan
        .placements
        .iter()
        .enumerate()
        .filter_map(|(r, p)| Some((r, (*p)?, plan.lifetimes[r]?)))
        .collect();
    assert_eq!(placed.len(), 601);
    for (i, &(a, pa, la)) in placed.iter().enumerate() {
        for &(b, pb, lb) in &placed[i + 1..] {
            let live_together = la.first <= lb.last && lb.first <= la.last;
            let share = pa.group == pb.group
                && pa.offset < pb.offset + pb.size
                && pb.offset < pa.offset + pa.size;
            assert!(!(live_together && share), "resources {a} and {b} overlap");
        }
    }
    assert!(
        plan.memory.aliased_bytes < plan.memory.unaliased_bytes,
        "{:?}",
        plan.memory
    );
    // One barrier a read input, and the handover of the bytes `sum` takes
    // over from an input no longer alive.
    let gather_at = plan.order.len() - 1;
    assert_eq!(plan.barriers[gather_at].len(), 301);
    let sum_id = plan.placements.len() - 1;
    assert!(plan.barriers[gather_at]
        .iter()
        .any(|b| b.resource == sum_id && b.src_stage != vk::PipelineStageFlags2::NONE));
}

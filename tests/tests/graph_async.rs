//! The async compute lane: submissions and timeline waits (no more than
//! the transitive reduction), queue-family ownership transfers (one
//! release, one acquire, matching), the single-family plan equal to the
//! single-queue plan, the overlap bound, and on lavapipe (one queue) the
//! async lane as a second submission: the same images as one lane, zero
//! synchronization-validation messages, history images crossing too.

use lanterna::graph::{
    compile_with, memory, CompileOptions, Dispatch, GraphDesc, GraphRunner, HistoryInit, ImageInfo,
    Lane, LoadOp, Output, Plan, Queues, RenderGraph,
};
use lanterna::{vk, ComputePipeline, ShaderModule, Validation};
use lanterna_tests::try_with_context;

fn compile(desc: &GraphDesc, async_family: Option<u32>) -> Plan {
    let options = CompileOptions {
        queues: Queues {
            main_family: 0,
            async_family,
        },
        ..Default::default()
    };
    compile_with(desc, &|r| memory::estimate(&desc.resources[r]), options).unwrap()
}

/// An IBL-like frame: the sky is made on the main queue, filtered on the
/// async queue beside an unrelated raster pass, and the shading pass
/// samples both.
fn ibl_frame(asynchronous: bool) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let f = vk::Format::R16G16B16A16_SFLOAT;
    let sky = g.image("sky", ImageInfo::new_2d(f, 64, 64));
    let filtered = g.image("filtered", ImageInfo::new_2d(f, 64, 64));
    let color = g.image("color", ImageInfo::new_2d(f, 64, 64));
    let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 64, 64));
    g.add_compute_pass("sky").storage_write(sky);
    let filter = g
        .add_compute_pass("filter")
        .read(sky)
        .storage_write(filtered);
    if asynchronous {
        filter.on_async_queue();
    }
    g.add_pass("raster")
        .write_color(color, LoadOp::Clear([0.0; 4]));
    g.add_pass("shade")
        .read(filtered)
        .read(color)
        .write_color(out, LoadOp::DontCare);
    g.output(out, Output::Readback);
    g
}

#[test]
fn with_one_queue_family_and_no_async_lane_the_plan_is_the_single_queue_plan() {
    let with = ibl_frame(true);
    let without = ibl_frame(false);
    assert_eq!(compile(with.desc(), None), compile(without.desc(), None));
    let plan = compile(with.desc(), None);
    assert_eq!(plan.submissions.len(), 1);
    assert!(plan.lanes.iter().all(|&l| l == Lane::Main));
}

#[test]
fn the_async_pass_gets_its_own_submission_ordered_by_timeline_waits() {
    let g = ibl_frame(true);
    let plan = compile(g.desc(), Some(0));
    assert_eq!(
        plan.lanes,
        vec![Lane::Main, Lane::Async, Lane::Main, Lane::Main]
    );
    let subs: Vec<_> = plan
        .submissions
        .iter()
        .map(|s| (s.lane, s.passes.clone(), s.wait, s.value))
        .collect();
    assert_eq!(
        subs,
        vec![
            (Lane::Main, 0..1, None, 1),
            (Lane::Async, 1..2, Some(1), 1),
            (Lane::Main, 2..4, Some(1), 2),
        ]
    );
    // One family: no ownership transfers.
    assert!(plan.releases.iter().flatten().next().is_none());
    assert!(plan
        .barriers
        .iter()
        .flatten()
        .all(|b| b.queue_families.is_none()));
    plan.verify(g.desc()).unwrap();
}

#[test]
fn each_resource_crossing_families_gets_one_release_and_one_matching_acquire() {
    let g = ibl_frame(true);
    let plan = compile(g.desc(), Some(1));
    plan.verify(g.desc()).unwrap();
    let releases: Vec<_> = plan
        .releases
        .iter()
        .enumerate()
        .flat_map(|(pos, l)| l.iter().map(move |b| (pos, *b)))
        .collect();
    let acquires: Vec<_> = plan
        .barriers
        .iter()
        .enumerate()
        .flat_map(|(pos, l)| l.iter().map(move |b| (pos, *b)))
        .filter(|(_, b)| b.queue_families.is_some())
        .collect();
    // sky: main → async (after 'sky', before 'filter'); filtered: async →
    // main (after 'filter', before 'shade').
    let (sky, filtered) = (0, 1);
    assert_eq!(releases.len(), 2, "{releases:#?}");
    assert_eq!(acquires.len(), 2, "{acquires:#?}");
    for (resource, from, to, families) in [(sky, 0, 1, (0, 1)), (filtered, 1, 3, (1, 0))] {
        let (rp, r) = releases
            .iter()
            .find(|(_, b)| b.resource == resource)
            .unwrap();
        let (ap, a) = acquires
            .iter()
            .find(|(_, b)| b.resource == resource)
            .unwrap();
        assert_eq!((*rp, *ap), (from, to));
        assert_eq!(r.queue_families, Some(families));
        assert_eq!(a.queue_families, Some(families));
        assert_eq!(r.range, a.range);
        assert_eq!((r.old_layout, r.new_layout), (a.old_layout, a.new_layout));
        // The release waits for the source's work; the acquire makes it
        // visible to the destination's.
        assert_eq!(r.dst_stage, vk::PipelineStageFlags2::NONE);
        assert_eq!(a.src_stage, vk::PipelineStageFlags2::NONE);
        assert_ne!(a.dst_access, vk::AccessFlags2::NONE);
    }
}

#[test]
fn waits_are_the_transitive_reduction_of_the_cross_queue_dependencies() {
    // Main and async ping-pong through a chain, with extra edges a wait
    // already covers.
    for seed in 0..60 {
        let g = crate::graph_verify::random_graph_async(seed, 50);
        for family in [0, 1] {
            let plan = compile(g.desc(), Some(family));
            for (i, s) in plan.submissions.iter().enumerate() {
                let Some(_) = s.wait else { continue };
                let last_main = plan.submissions.iter().rposition(|x| x.lane == Lane::Main);
                if Some(i) == last_main {
                    // The frame's end joins the async lane.
                    continue;
                }
                let mut fewer = plan.clone();
                fewer.submissions[i].wait = None;
                assert!(
                    fewer.verify(g.desc()).is_err(),
                    "seed {seed}: the wait of submission {i} is not needed"
                );
            }
        }
    }
}

#[test]
fn the_overlap_bound_is_exact_on_a_graph_of_known_costs() {
    // a (3) → b (2) on the main queue; c (4) on the async queue beside
    // them; d (1) needs b and c.
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);
    let (x, y, z, w) = (
        g.image("x", info),
        g.image("y", info),
        g.image("z", info),
        g.image("w", info),
    );
    g.add_compute_pass("a").storage_write(x);
    g.add_compute_pass("b").storage_read(x).storage_write(y);
    g.add_compute_pass("c").storage_write(z).on_async_queue();
    g.add_compute_pass("d")
        .storage_read(y)
        .storage_read(z)
        .storage_write(w);
    g.output(w, Output::Readback);
    let cost = |p: usize| [3.0, 2.0, 4.0, 1.0][p];
    let two = compile(g.desc(), Some(0)).overlap(&cost);
    assert_eq!(two.serial, 10.0);
    assert_eq!(two.critical_path, 6.0);
    assert_eq!(two.with_lanes, 6.0);
    assert!((two.saving() - 0.4).abs() < 1e-12);
    let one = compile(g.desc(), None).overlap(&cost);
    assert_eq!((one.critical_path, one.with_lanes), (6.0, 10.0));
    // 'c' is off the critical path: a candidate when it does not ask.
    let mut g2 = RenderGraph::new();
    let (x, y, z, w) = (
        g2.image("x", info),
        g2.image("y", info),
        g2.image("z", info),
        g2.image("w", info),
    );
    g2.add_compute_pass("a").storage_write(x);
    g2.add_compute_pass("b").storage_read(x).storage_write(y);
    g2.add_compute_pass("c").storage_write(z);
    g2.add_compute_pass("d")
        .storage_read(y)
        .storage_read(z)
        .storage_write(w);
    g2.output(w, Output::Readback);
    assert_eq!(compile(g2.desc(), None).async_candidates, vec![2]);
}

#[test]
fn a_graphics_pass_cannot_ask_for_the_async_queue() {
    let mut g = RenderGraph::new();
    let c = g.image("c", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4));
    g.add_pass("draw")
        .write_color(c, LoadOp::Clear([0.0; 4]))
        .on_async_queue();
    let err = g.compile().unwrap_err();
    assert!(
        matches!(err.graph_error(), Some(lanterna::GraphError::AsyncGraphics { pass }) if pass == "draw"),
        "{err}"
    );
}

/// `dst = src · scale + previous · keep` over 16×16 rgba32f images.
const BLEND_CS: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D src;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D previous;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D dst;
layout(push_constant) uniform Push { vec4 scale; vec4 keep; } push;
void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    vec4 s = imageLoad(src, q) * push.scale;
    imageStore(dst, q, s + imageLoad(previous, q) * push.keep);
}";

const FILL_CS: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D dst;
layout(push_constant) uniform Push { vec4 value; } push;
void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    imageStore(dst, q, push.value * vec4(vec2(q) / 16.0, 1.0, 1.0));
}";

fn bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// Three frames: 'sky' fills an image on the main queue, 'filter' (async)
/// blends it with a history image, 'raster' fills another beside it, and
/// 'combine' (main) adds the two into the read-back output.
fn run_frames(ctx: &lanterna::Context, asynchronous: bool) -> lanterna::Result<Vec<Vec<u8>>> {
    let fill = ComputePipeline::new(
        ctx,
        "fill",
        &ShaderModule::from_glsl(ctx, FILL_CS, lanterna::Stage::Compute, "fill.comp")?,
    )?;
    let blend = ComputePipeline::new(
        ctx,
        "blend",
        &ShaderModule::from_glsl(ctx, BLEND_CS, lanterna::Stage::Compute, "blend.comp")?,
    )?;
    let mut runner = GraphRunner::new(ctx)?;
    runner.set_async_queue(asynchronous);
    // Pass times across both lanes (reset from the host where it can).
    let profiled = runner.set_profiling(true);
    let mut frames = Vec::new();
    for k in 0..3 {
        let mut g = RenderGraph::new();
        let info = ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, 16, 16);
        let sky = g.image("sky", info);
        let other = g.image("other", info);
        let out = g.image("out", info);
        let history = g.history_image("filtered", info, HistoryInit::Clear([0.25; 4]));
        let t = k as f32;
        g.add_compute_pass("sky").dispatch(
            Dispatch::new(&fill)
                .storage_image("dst", sky)
                .push_constants(&bytes(&[1.0 + t, 0.5, 0.25, 1.0]))
                .groups_for(16, 16),
        );
        g.add_compute_pass("filter")
            .dispatch(
                Dispatch::new(&blend)
                    .storage_image_read("src", sky)
                    .storage_image_read("previous", history.previous)
                    .storage_image("dst", history.current)
                    .push_constants(&bytes(&[0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]))
                    .groups_for(16, 16),
            )
            .on_async_queue();
        g.add_compute_pass("raster").dispatch(
            Dispatch::new(&fill)
                .storage_image("dst", other)
                .push_constants(&bytes(&[0.1, 0.2, 0.3 + t, 1.0]))
                .groups_for(16, 16),
        );
        g.add_compute_pass("combine").dispatch(
            Dispatch::new(&blend)
                .storage_image_read("src", history.current)
                .storage_image_read("previous", other)
                .storage_image("dst", out)
                .push_constants(&bytes(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]))
                .groups_for(16, 16),
        );
        g.output(out, Output::Readback);
        let plan = runner.plan(&mut g)?;
        assert_eq!(plan.submissions.len() > 1, asynchronous, "{plan:#?}");
        frames.push(runner.run(g)?.image_bytes(out).expect("read back").to_vec());
    }
    if profiled {
        let times = runner.pass_times().expect("the frames were timed");
        let names: Vec<&str> = times.iter().map(|t| t.pass.as_str()).collect();
        assert_eq!(names, ["sky", "filter", "raster", "combine"]);
    }
    Ok(frames)
}

#[test]
fn the_async_lane_as_a_second_submission_draws_what_one_lane_draws_hazard_free() {
    let (one, two) = try_with_context(Validation::Sync, |ctx| {
        Ok((run_frames(ctx, false)?, run_frames(ctx, true)?))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(one, two);
    // And the values are the blend's: frame 2, texel (4, 8), red.
    let texel = |f: &[u8], x: usize, y: usize, c: usize| {
        let at = (y * 16 + x) * 16 + 4 * c;
        f32::from_le_bytes(f[at..at + 4].try_into().unwrap())
    };
    let mut h = 0.25f32;
    for k in 0..3 {
        h = 0.5 * (1.0 + k as f32) * (4.0 / 16.0) + 0.5 * h;
    }
    let expected = h + 0.1 * (4.0 / 16.0);
    assert!((texel(&two[2], 4, 8, 0) - expected).abs() < 1e-5);
}

#[test]
fn swapchain_and_history_images_crossing_to_the_async_family_go_and_come_back() {
    use lanterna::graph::{Origin, ResourceState};
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);
    let target = g.image("swapchain", info);
    let taa = g.history_image("taa", info, HistoryInit::Invalid);
    g.add_compute_pass("post")
        .storage_read(taa.previous)
        .storage_write(taa.current)
        .storage_write(target)
        .on_async_queue();
    // As import_swapchain declares it: contents discarded, presented.
    let mut desc = g.desc().clone();
    let swapchain = target_id(&desc);
    desc.resources[swapchain].origin = Origin::Imported(ResourceState {
        layout: vk::ImageLayout::UNDEFINED,
        stage: vk::PipelineStageFlags2::ALL_COMMANDS,
        access: vk::AccessFlags2::NONE,
    });
    desc.resources[swapchain].output = Some(Output::Present);
    let plan = compile(&desc, Some(1));
    plan.verify(&desc).unwrap();
    // The main lane starts the frame (the acquire, the history's
    // making), the async lane runs the pass, the main lane presents.
    let lanes: Vec<_> = plan.submissions.iter().map(|s| (s.lane, s.wait)).collect();
    assert_eq!(
        lanes,
        vec![
            (Lane::Main, None),
            (Lane::Async, Some(1)),
            (Lane::Main, Some(1))
        ]
    );
    // Out at the start (swapchain and both history images), back after
    // the pass: one release and one acquire each way a resource.
    for r in [target_id(&desc), 1, 2] {
        let out = plan
            .start_releases
            .iter()
            .filter(|b| b.resource == r)
            .count();
        let back = plan.releases[0].iter().filter(|b| b.resource == r).count();
        let acquired = plan.barriers[0]
            .iter()
            .filter(|b| b.resource == r && b.queue_families == Some((0, 1)))
            .count();
        let returned = plan
            .final_barriers
            .iter()
            .filter(|b| b.resource == r && b.queue_families == Some((1, 0)))
            .count();
        assert_eq!(
            (out, acquired, back, returned),
            (1, 1, 1, 1),
            "resource {r}: {plan:#?}"
        );
    }
    let present = plan
        .final_barriers
        .iter()
        .find(|b| b.resource == target_id(&desc))
        .unwrap();
    assert_eq!(present.new_layout, vk::ImageLayout::PRESENT_SRC_KHR);
}

fn target_id(desc: &GraphDesc) -> usize {
    desc.resources
        .iter()
        .position(|r| r.name == "swapchain")
        .unwrap()
}

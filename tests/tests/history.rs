//! History images across frames, under synchronization validation: an
//! exponential moving average read back after every frame against its CPU
//! closed form, restarted by a resize as declared; the plan is one plan
//! every frame; invalid first frames are reported to the pass.

use lanterna::graph::{
    Dispatch, GraphRunner, History, HistoryInit, ImageHandle, ImageInfo, Output, RenderGraph,
};
use lanterna::{vk, ComputePipeline, GraphError, ShaderModule, Validation};
use lanterna_tests::try_with_context;

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// `out = mix(prev, input, 0.25)`, the input a ramp over x scaled by the
/// frame's value; `shown` is what the test reads back. With `valid` 0 the
/// history is ignored (`out = input`).
const EMA_CS: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D previous;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D current;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D shown;
layout(push_constant) uniform Push { vec4 value; float valid; } push;
void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(q, imageSize(current)))) { return; }
    vec4 input_k = push.value * (1.0 + float(q.x) / 16.0);
    vec4 prev = push.valid > 0.5 ? imageLoad(previous, q) : input_k;
    vec4 out_k = mix(prev, input_k, 0.25);
    imageStore(current, q, out_k);
    imageStore(shown, q, out_k);
}";

/// The frame's input: different every frame.
fn input(k: usize) -> [f32; 4] {
    let t = k as f32;
    [
        0.1 + 0.1 * t,
        (0.9 - 0.1 * t).abs(),
        (t * 0.7).sin().abs(),
        1.0,
    ]
}

fn push(value: [f32; 4], valid: bool) -> Vec<u8> {
    let mut v: Vec<f32> = value.to_vec();
    v.push(if valid { 1.0 } else { 0.0 });
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// One EMA frame over `width`×8; the history and the read-back image.
fn ema_graph<'a>(
    pipeline: &'a ComputePipeline,
    width: u32,
    init: HistoryInit,
    value: [f32; 4],
    valid: bool,
) -> (RenderGraph<'a>, History, ImageHandle) {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, width, 8);
    let ema = g.history_image("ema", info, init);
    let shown = g.image("shown", info);
    g.add_compute_pass("average").dispatch(
        Dispatch::new(pipeline)
            .storage_image_read("previous", ema.previous)
            .storage_image("current", ema.current)
            .storage_image("shown", shown)
            .push_constants(&push(value, valid))
            .groups_for(width, 8),
    );
    g.output(shown, Output::Readback);
    (g, ema, shown)
}

fn texel(bytes: &[u8], width: u32, x: u32, y: u32) -> [f32; 4] {
    let at = ((y * width + x) * 16) as usize;
    std::array::from_fn(|c| {
        f32::from_le_bytes(bytes[at + 4 * c..at + 4 * c + 4].try_into().unwrap())
    })
}

#[test]
fn an_exponential_moving_average_over_eight_frames_matches_its_closed_form_and_restarts_on_resize()
{
    let start = [0.2f32, 0.4, 0.6, 1.0];
    sync(|ctx| {
        let cs = ShaderModule::from_glsl(ctx, EMA_CS, lanterna::Stage::Compute, "ema.comp")?;
        let pipeline = ComputePipeline::new(ctx, "ema", &cs)?;
        let mut runner = GraphRunner::new(ctx)?;
        let init = HistoryInit::Clear(start);
        let mut plans = Vec::new();
        // Frames 0..4 at 16 wide, 4..8 at 24 wide: the resize restarts
        // the average from the declared clear.
        let mut restart = 0;
        for k in 0..8 {
            let width = if k < 4 { 16 } else { 24 };
            if k == 4 {
                restart = 4;
            }
            let (mut g, _, shown) = ema_graph(&pipeline, width, init, input(k), true);
            plans.push(runner.plan(&mut g)?);
            let out = runner.run(g)?;
            let bytes = out.image_bytes(shown).expect("read back");
            for x in [0, 5, width - 1] {
                let scale = 1.0 + x as f32 / 16.0;
                // Closed form: 0.75^n·start + Σ 0.25·0.75^(n-1-j)·input_j.
                let n = k - restart + 1;
                let expected: [f32; 4] = std::array::from_fn(|c| {
                    let mut e = 0.75f64.powi(n as i32) * start[c] as f64;
                    for j in 0..n {
                        let i = input(restart + j)[c] as f64 * scale as f64;
                        e += 0.25 * 0.75f64.powi((n - 1 - j) as i32) * i;
                    }
                    e as f32
                });
                let got = texel(bytes, width, x, 3);
                for c in 0..4 {
                    assert!(
                        (got[c] - expected[c]).abs() <= 1.0 / 255.0,
                        "frame {k}, x {x}, channel {c}: {} against {}",
                        got[c],
                        expected[c]
                    );
                }
            }
        }
        // One plan a shape, the same every frame: no UNDEFINED transition
        // of the history after the first frame (the runner initializes).
        assert!(plans[1..4].iter().all(|p| *p == plans[0]));
        assert!(plans[5..].iter().all(|p| *p == plans[4]));
        for p in &plans {
            let all = p.barriers.iter().flatten().chain(&p.final_barriers);
            assert!(all
                .filter(|b| b.resource < 2)
                .all(|b| b.old_layout != vk::ImageLayout::UNDEFINED));
        }
        Ok(())
    });
}

#[test]
fn an_invalid_history_is_reported_to_the_pass_in_its_first_frame_only() {
    sync(|ctx| {
        let cs = ShaderModule::from_glsl(ctx, EMA_CS, lanterna::Stage::Compute, "ema.comp")?;
        let pipeline = ComputePipeline::new(ctx, "ema", &cs)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut seen = Vec::new();
        for k in 0..3 {
            let width = if k < 2 { 8 } else { 16 };
            let (mut g, ema, shown) =
                ema_graph(&pipeline, width, HistoryInit::Invalid, input(k), true);
            let valid = std::rc::Rc::new(std::cell::Cell::new(false));
            let seen_here = valid.clone();
            g.add_compute_pass("probe")
                .storage_read(ema.previous)
                .storage_write(shown)
                .record(move |cx| {
                    seen_here.set(cx.history_valid(ema.previous));
                    Ok(())
                });
            runner.run(g)?;
            seen.push(valid.get());
        }
        // New, valid, new again after the resize.
        assert_eq!(seen, [false, true, false]);
        Ok(())
    });
}

#[test]
fn last_frames_image_is_read_only_and_history_images_are_not_outputs() {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4);
    let h = g.history_image("taa", info, HistoryInit::Invalid);
    g.add_compute_pass("bad").storage_write(h.previous);
    let err = g.compile().unwrap_err();
    assert!(
        matches!(err.graph_error(), Some(GraphError::HistoryWritten { pass, .. }) if pass == "bad"),
        "{err}"
    );
    let mut g = RenderGraph::new();
    let h = g.history_image("taa", info, HistoryInit::Invalid);
    g.add_compute_pass("write").storage_write(h.current);
    g.output(h.current, Output::Readback);
    let err = g.compile().unwrap_err();
    assert!(
        matches!(err.graph_error(), Some(GraphError::HistoryOutput { .. })),
        "{err}"
    );
    let mut g = RenderGraph::new();
    g.history_image("taa", info, HistoryInit::Invalid);
    g.history_image("taa", info, HistoryInit::Invalid);
    let err = g.compile().unwrap_err();
    assert!(
        matches!(err.graph_error(), Some(GraphError::DuplicateHistory { .. })),
        "{err}"
    );
}

#[test]
fn a_pass_writing_this_frames_history_is_kept_though_nothing_reads_it_this_frame() {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4);
    let h = g.history_image("taa", info, HistoryInit::Invalid);
    g.add_compute_pass("write").storage_write(h.current);
    let plan = g.compile().unwrap();
    assert_eq!(plan.order, vec![0]);
    assert!(plan.placements.iter().all(Option::is_none), "never aliased");
}

//! Random render graphs (proptest): 10–40 passes of compute and graphics
//! work over 2–8 images and buffers, compiled and executed on lavapipe under
//! synchronization validation. No hazard may be reported, and every read-back
//! value must equal a CPU simulation: each pass writes
//! (salt + the values it read) mod 256.
//!
//! `LANTERNA_GRAPH_CASES=N` runs N cases (64 by default).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

use lanterna::graph::{
    BufferHandle, GraphRunner, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph,
};
use lanterna::{
    vk, Buffer, ComputePipeline, Context, ContextDesc, GraphicsPipeline, GraphicsPipelineDesc,
    Image, ImageDesc, ResourceState, Sampler, SamplerDesc, ShaderModule, Validation, ValidationLog,
};
use lanterna_shaders::{compile_glsl, ShaderStage};

const SIZE: u32 = 4;
const FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// One pass of a random graph, as generated.
#[derive(Debug, Clone)]
pub(crate) struct RandomPass {
    /// 0: compute → image, 1: compute → buffer, 2: graphics → image.
    kind: u8,
    /// Picks the output among resources of the right kind.
    output: usize,
    /// Picks inputs among resources written before (deduplicated, at most
    /// three images and three buffers).
    inputs: Vec<usize>,
}

pub(crate) fn strategy() -> impl Strategy<Value = (usize, usize, Vec<RandomPass>)> {
    let pass = (
        0u8..3,
        any::<usize>(),
        prop::collection::vec(any::<usize>(), 0..6),
    )
        .prop_map(|(kind, output, inputs)| RandomPass {
            kind,
            output,
            inputs,
        });
    (1usize..=4, 1usize..=4, prop::collection::vec(pass, 10..=40))
}

/// A normalized pass: output resource and input resources.
pub(crate) struct Planned {
    kind: u8,
    output: usize,
    images_in: Vec<usize>,
    buffers_in: Vec<usize>,
    salt: u32,
}

/// Resources 0..n_images are images, the rest buffers. Inputs are only
/// resources written by an earlier pass.
pub(crate) fn normalize(n_images: usize, n_buffers: usize, passes: &[RandomPass]) -> Vec<Planned> {
    let mut written = vec![false; n_images + n_buffers];
    let mut out = Vec::new();
    for (i, p) in passes.iter().enumerate() {
        let output = if p.kind == 1 {
            n_images + p.output % n_buffers
        } else {
            p.output % n_images
        };
        let candidates: Vec<usize> = (0..written.len())
            .filter(|&r| written[r] && r != output)
            .collect();
        let mut images_in = Vec::new();
        let mut buffers_in = Vec::new();
        if !candidates.is_empty() {
            for pick in &p.inputs {
                let r = candidates[pick % candidates.len()];
                let list = if r < n_images {
                    &mut images_in
                } else {
                    &mut buffers_in
                };
                if !list.contains(&r) && list.len() < 3 {
                    list.push(r);
                }
            }
        }
        written[output] = true;
        out.push(Planned {
            kind: p.kind,
            output,
            images_in,
            buffers_in,
            salt: ((i * 37 + 11) % 256) as u32,
        });
    }
    out
}

/// The CPU's answer: every resource's final value (None: never written).
fn simulate(n: usize, passes: &[Planned]) -> Vec<Option<u32>> {
    let mut value: Vec<Option<u32>> = vec![None; n];
    for p in passes {
        let sum: u32 = p
            .images_in
            .iter()
            .chain(&p.buffers_in)
            .map(|&r| value[r].expect("written before"))
            .sum();
        value[p.output] = Some((sum + p.salt) % 256);
    }
    value
}

pub(crate) struct Kit {
    image_out: ComputePipeline,
    buffer_out: ComputePipeline,
    graphics: GraphicsPipeline,
    sampler: Sampler,
    dummy_image: Image,
    dummy_buffer: Buffer,
}

fn module(
    ctx: &Context,
    name: &str,
    stage: ShaderStage,
    src: &str,
) -> lanterna::Result<ShaderModule> {
    ShaderModule::new(
        ctx,
        name,
        &compile_glsl(src, stage, name).unwrap_or_else(|e| panic!("{e}")),
    )
}

impl Kit {
    pub(crate) fn new(ctx: &Context) -> lanterna::Result<Self> {
        let ci = module(
            ctx,
            "random_image.comp",
            ShaderStage::Compute,
            include_str!("../shaders/random_image.comp"),
        )?;
        let cb = module(
            ctx,
            "random_buffer.comp",
            ShaderStage::Compute,
            include_str!("../shaders/random_buffer.comp"),
        )?;
        let vs = module(
            ctx,
            "fullscreen.vert",
            ShaderStage::Vertex,
            include_str!("../../shaders/glsl/fullscreen.vert"),
        )?;
        let fs = module(
            ctx,
            "random.frag",
            ShaderStage::Fragment,
            include_str!("../shaders/random.frag"),
        )?;
        let dummy_image = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "dummy",
                FORMAT,
                SIZE,
                SIZE,
                vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::STORAGE,
            ),
        )?;
        // Put the dummy in GENERAL once; the graphs import it from there.
        ctx.submit(|rec| {
            rec.transition(&dummy_image, ResourceState::UNDEFINED, general());
            Ok(())
        })?;
        Ok(Kit {
            image_out: ComputePipeline::new(ctx, "random image", &ci)?,
            buffer_out: ComputePipeline::new(ctx, "random buffer", &cb)?,
            graphics: GraphicsPipeline::new(
                ctx,
                &GraphicsPipelineDesc::new("random draw", &vs, &fs).color(FORMAT),
            )?,
            sampler: Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?,
            dummy_image,
            dummy_buffer: ctx.upload_buffer(
                "dummy",
                &[0u8; 16],
                vk::BufferUsageFlags::STORAGE_BUFFER,
            )?,
        })
    }
}

fn general() -> ResourceState {
    ResourceState {
        layout: vk::ImageLayout::GENERAL,
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_STORAGE_READ,
    }
}

#[derive(Clone, Copy)]
enum Res {
    Image(ImageHandle),
    Buffer(BufferHandle),
}

pub(crate) fn run_case(
    ctx: &Context,
    kit: &Kit,
    n_images: usize,
    n_buffers: usize,
    passes: &[Planned],
) -> lanterna::Result<Vec<Option<u32>>> {
    run_case_with(ctx, kit, n_images, n_buffers, passes, &mut |_, _| {})
}

/// [`run_case`] with the compiled plan handed to `edit` (with the graph it
/// came from) before it runs: the verifier's tests mutate it.
pub(crate) fn run_case_with(
    ctx: &Context,
    kit: &Kit,
    n_images: usize,
    n_buffers: usize,
    passes: &[Planned],
    edit: &mut dyn FnMut(&lanterna::graph::GraphDesc, &mut lanterna::graph::Plan),
) -> lanterna::Result<Vec<Option<u32>>> {
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let mut res: Vec<Res> = Vec::new();
    for i in 0..n_images {
        res.push(Res::Image(g.image(
            &format!("image{i}"),
            ImageInfo::new_2d(FORMAT, SIZE, SIZE),
        )));
    }
    for i in 0..n_buffers {
        res.push(Res::Buffer(g.buffer(&format!("buffer{i}"), 16)));
    }
    let state = lanterna::graph::ResourceState {
        layout: vk::ImageLayout::GENERAL,
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_STORAGE_READ,
    };
    let dummy_img = g.import_image("dummy image", &kit.dummy_image, state);
    let dummy_buf = g.import_buffer(
        "dummy buffer",
        &kit.dummy_buffer,
        lanterna::graph::ResourceState::UNDEFINED,
    );
    for (i, p) in passes.iter().enumerate() {
        let name = format!("pass{i}");
        let images: Vec<ImageHandle> = (0..3)
            .map(|k| match p.images_in.get(k) {
                Some(&r) => match res[r] {
                    Res::Image(h) => h,
                    Res::Buffer(_) => unreachable!(),
                },
                None => dummy_img,
            })
            .collect();
        let buffers: Vec<BufferHandle> = (0..3)
            .map(|k| match p.buffers_in.get(k) {
                Some(&r) => match res[r] {
                    Res::Buffer(h) => h,
                    Res::Image(_) => unreachable!(),
                },
                None => dummy_buf,
            })
            .collect();
        let push: Vec<u8> = [p.images_in.len() as u32, p.buffers_in.len() as u32, p.salt]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let mut b = if p.kind == 2 {
            g.add_pass(&name)
        } else {
            g.add_compute_pass(&name)
        };
        for &h in &images {
            b = if p.kind == 2 {
                b.read(h)
            } else {
                b.storage_read(h)
            };
        }
        for &h in &buffers {
            b = b.storage_read(h);
        }
        match (p.kind, res[p.output]) {
            (0, Res::Image(out)) => b.storage_write(out).record(move |cx| {
                let mut set = kit.image_out.descriptor_set(ctx, 0);
                for (k, &h) in images.iter().enumerate() {
                    set = set.image((0, k as u32), cx.image(h)?)?;
                }
                for (k, &h) in buffers.iter().enumerate() {
                    set = set.buffer((0, 3 + k as u32), cx.buffer(h)?)?;
                }
                let set = cx.retain(set.image("outImage", cx.image(out)?)?.build()?);
                let mut c = cx.commands()?.compute(&kit.image_out);
                c.bind_descriptor_set(&set)?;
                c.push_constants(0, &push)?;
                c.dispatch(1, 1, 1);
                Ok(())
            }),
            (1, Res::Buffer(out)) => b.storage_write(out).record(move |cx| {
                let mut set = kit.buffer_out.descriptor_set(ctx, 0);
                for (k, &h) in images.iter().enumerate() {
                    set = set.image((0, k as u32), cx.image(h)?)?;
                }
                for (k, &h) in buffers.iter().enumerate() {
                    set = set.buffer((0, 3 + k as u32), cx.buffer(h)?)?;
                }
                let set = cx.retain(set.buffer("outBuffer", cx.buffer(out)?)?.build()?);
                let mut c = cx.commands()?.compute(&kit.buffer_out);
                c.bind_descriptor_set(&set)?;
                c.push_constants(0, &push)?;
                c.dispatch(1, 1, 1);
                Ok(())
            }),
            (2, Res::Image(out)) => b.write_color(out, LoadOp::DontCare).record(move |cx| {
                let mut set = kit.graphics.descriptor_set(ctx, 0);
                for (k, &h) in images.iter().enumerate() {
                    set = set.image((0, k as u32), cx.image(h)?)?;
                }
                for (k, &h) in buffers.iter().enumerate() {
                    set = set.buffer((0, 3 + k as u32), cx.buffer(h)?)?;
                }
                let set = cx.retain(set.sampler("nearest", &kit.sampler)?.build()?);
                let r = cx.rendering()?;
                r.bind_pipeline(&kit.graphics)?;
                r.bind_descriptor_set(&set)?;
                r.push_constants(0, &push)?;
                r.draw(3, 1)
            }),
            _ => unreachable!("normalize matches kinds and outputs"),
        }
    }
    let written: Vec<bool> = (0..res.len())
        .map(|r| passes.iter().any(|p| p.output == r))
        .collect();
    for (r, h) in res.iter().enumerate() {
        if written[r] {
            match *h {
                Res::Image(h) => g.output(h, Output::Readback),
                Res::Buffer(h) => g.output(h, Output::Readback),
            }
        }
    }
    let desc = g.desc().clone();
    let frame = runner.run_with_plan_edit(g, |plan| edit(&desc, plan))?;
    Ok(res
        .iter()
        .enumerate()
        .map(|(r, h)| {
            if !written[r] {
                return None;
            }
            match *h {
                Res::Image(h) => frame.image_bytes(h).map(|b| b[0] as u32),
                Res::Buffer(h) => frame
                    .buffer_bytes(h)
                    .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            }
        })
        .collect())
}

#[test]
fn random_graphs_run_hazard_free_and_match_a_cpu_simulation() {
    let cases = std::env::var("LANTERNA_GRAPH_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64);
    lanterna_tests::harness::init_logging();
    let log = std::sync::Arc::new(ValidationLog::default());
    let ctx = Context::with_log(
        ContextDesc::default().validation(Validation::Sync),
        log.clone(),
    )
    .unwrap();
    let kit = Kit::new(&ctx).unwrap();
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&strategy(), |(n_images, n_buffers, passes)| {
        let planned = normalize(n_images, n_buffers, &passes);
        let expected = simulate(n_images + n_buffers, &planned);
        let got = run_case(&ctx, &kit, n_images, n_buffers, &planned)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let messages = log.take();
        prop_assert!(
            messages.is_empty(),
            "validation: {}",
            messages
                .iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        );
        prop_assert_eq!(got, expected);
        Ok(())
    });
    drop(kit);
    let (handles, allocations) = (ctx.live_handles(), ctx.live_allocations());
    drop(ctx);
    if let Err(e) = result {
        panic!("{e}");
    }
    assert_eq!((handles, allocations), (0, 0));
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
}

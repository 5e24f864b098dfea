//! Indirect draws whose commands a compute pass writes on the device: the
//! graph orders the draw after the dispatch with the DRAW_INDIRECT barrier
//! (`PassBuilder::indirect_read`), under synchronization validation; four
//! commands with their own `firstInstance` draw the picture the direct
//! draw of four instances does, byte for byte; and the mistakes are typed
//! errors (a buffer without INDIRECT_BUFFER usage, a range past its end,
//! several commands without multi-draw indirect). With a count the pass
//! writes too (`draw_indirect_count`), that many are drawn.

use lanterna::graph::{Dispatch, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{
    vk, Buffer, BufferDesc, ComputePipeline, ContextDesc, Error, Feature, GraphicsPipeline,
    GraphicsPipelineDesc, MemoryLocation, ShaderModule, Stage, Validation,
};
use lanterna_tests::{save_for_inspection, try_with_context, try_with_desc};

/// A quad a cell of a 2 × 2 grid, chosen (and coloured) by the instance.
const QUADS_VS: &str = "#version 450
layout(location = 0) out vec3 color;
void main() {
    int v = int(gl_VertexIndex); // two triangles: (0,0) (1,0) (0,1), (1,0) (1,1) (0,1)
    vec2 corner = vec2(v == 1 || v == 3 || v == 4 ? 1.0 : 0.0, v == 2 || v == 4 || v == 5 ? 1.0 : 0.0);
    int i = int(gl_InstanceIndex);
    vec2 cell = vec2(float(i % 2), float(i / 2));
    gl_Position = vec4(cell - 0.9 + corner * 0.8, 0.0, 1.0);
    color = vec3(float(i == 0 || i == 3), float(i == 1 || i == 3), float(i >= 2));
}";

const COLOR_FS: &str = "#version 450
layout(location = 0) in vec3 color;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(color, 1.0); }";

/// Writes `VkDrawIndirectCommand` i = {6 vertices, 1 instance, first vertex
/// 0, first instance i}, and a draw count of 3.
const COMMANDS_CS: &str = "#version 450
layout(local_size_x = 4) in;
layout(set = 0, binding = 0) buffer Commands { uint words[]; };
layout(set = 0, binding = 1) buffer Count { uint drawn; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    words[i * 4u + 0u] = 6u;
    words[i * 4u + 1u] = 1u;
    words[i * 4u + 2u] = 0u;
    words[i * 4u + 3u] = i;
    if (i == 0u) { drawn = 3u; }
}";

/// How the quads are drawn.
#[derive(Clone, Copy)]
enum Mode {
    /// `draw(6, n)`: n instances directly.
    Direct(u32),
    /// Four commands a compute pass writes.
    Indirect,
    /// Up to four of them, as many as the count the pass writes (3).
    IndirectCount,
}

const SIZE: u32 = 32;

struct Shaders {
    vs: ShaderModule,
    fs: ShaderModule,
    cs: ShaderModule,
}

fn shaders(ctx: &lanterna::Context) -> lanterna::Result<Shaders> {
    Ok(Shaders {
        vs: ShaderModule::from_glsl(ctx, QUADS_VS, Stage::Vertex, "quads.vert")?,
        fs: ShaderModule::from_glsl(ctx, COLOR_FS, Stage::Fragment, "color.frag")?,
        cs: ShaderModule::from_glsl(ctx, COMMANDS_CS, Stage::Compute, "commands.comp")?,
    })
}

/// The quads' pipeline.
fn quads_pipeline(ctx: &lanterna::Context, s: &Shaders) -> lanterna::Result<GraphicsPipeline> {
    GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc::new("quads", &s.vs, &s.fs).color(vk::Format::R8G8B8A8_UNORM),
    )
}

/// The quads drawn as `mode` says.
fn draw(ctx: &lanterna::Context, mode: Mode) -> lanterna::Result<image::RgbaImage> {
    let s = shaders(ctx)?;
    let quads = quads_pipeline(ctx, &s)?;
    let commands = ComputePipeline::new(ctx, "commands", &s.cs)?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let out = g.image(
        "out",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE),
    );
    let quads = &quads;
    if let Mode::Direct(n) = mode {
        g.add_pass("draw")
            .write_color(out, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .record(move |cx| {
                let r = cx.rendering()?;
                r.bind_pipeline(quads)?;
                r.draw(6, n)
            });
    } else {
        let cmds = g.buffer("commands", 4 * 16);
        let count = g.buffer("count", 4);
        g.add_compute_pass("write commands").dispatch(
            Dispatch::new(&commands)
                .storage_buffer("Commands", cmds)
                .storage_buffer("Count", count)
                .groups(1, 1, 1),
        );
        let pass = g
            .add_pass("draw")
            .write_color(out, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .indirect_read(cmds);
        match mode {
            Mode::IndirectCount => pass.indirect_read(count).record(move |cx| {
                let (b, c) = (cx.buffer(cmds)?, cx.buffer(count)?);
                let r = cx.rendering()?;
                r.bind_pipeline(quads)?;
                r.draw_indirect_count((b, 0), (c, 0), 4, 16)
            }),
            _ => pass.record(move |cx| {
                let b = cx.buffer(cmds)?;
                let r = cx.rendering()?;
                r.bind_pipeline(quads)?;
                r.draw_indirect(b, 0, 4, 16)
            }),
        };
    }
    g.output(out, Output::Readback);
    runner.run(g)?.rgba8(out)
}

#[test]
fn commands_a_compute_pass_writes_draw_what_direct_draws_do() {
    let [indirect, direct, counted, three] = try_with_context(Validation::Sync, |ctx| {
        Ok([
            draw(ctx, Mode::Indirect)?,
            draw(ctx, Mode::Direct(4))?,
            draw(ctx, Mode::IndirectCount)?,
            draw(ctx, Mode::Direct(3))?,
        ])
    })
    .unwrap_or_else(|e| panic!("{e}"));
    // The count a GPU pass wrote (3 of 4) decides how many are drawn.
    assert!(counted == three, "the counted draws drew another picture");
    assert_eq!(
        counted.get_pixel(24, 24).0,
        [0, 0, 0, 255],
        "the fourth was drawn"
    );
    save_for_inspection("indirect-quads", &indirect);
    assert!(
        indirect == direct,
        "the indirect draws drew another picture"
    );
    // Four quads of four colours (not an empty picture twice).
    let at = |x, y| indirect.get_pixel(x, y).0;
    assert_eq!(at(8, 8), [255, 0, 0, 255]);
    assert_eq!(at(24, 8), [0, 255, 0, 255]);
    assert_eq!(at(8, 24), [0, 0, 255, 255]);
    assert_eq!(at(24, 24), [255, 255, 255, 255]);
    assert_eq!(at(16, 16), [0, 0, 0, 255]);
}

/// The error an indirect draw of `count` commands from `buffer` gives
/// (`counted`: with the draw count read from `buffer`'s last word too).
fn indirect_error(
    ctx: &lanterna::Context,
    buffer: &Buffer,
    count: u32,
    counted: bool,
) -> lanterna::Result<Error> {
    let s = shaders(ctx)?;
    let quads = quads_pipeline(ctx, &s)?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let out = g.image(
        "out",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, SIZE, SIZE),
    );
    let quads = &quads;
    g.add_pass("draw")
        .write_color(out, LoadOp::Clear([0.0; 4]))
        .record(move |cx| {
            let r = cx.rendering()?;
            r.bind_pipeline(quads)?;
            if counted {
                r.draw_indirect_count((buffer, 0), (buffer, buffer.size() - 4), count, 16)
            } else {
                r.draw_indirect(buffer, 0, count, 16)
            }
        });
    g.output(out, Output::Readback);
    Ok(runner.run(g).expect_err("the indirect draw was recorded"))
}

fn host_buffer(
    ctx: &lanterna::Context,
    size: u64,
    usage: vk::BufferUsageFlags,
) -> lanterna::Result<Buffer> {
    let mut b = Buffer::new(
        ctx,
        &BufferDesc {
            name: "commands",
            size,
            usage,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    let words: Vec<u8> = [6u32, 1, 0, 0]
        .repeat((size / 16) as usize)
        .iter()
        .flat_map(|w| w.to_le_bytes())
        .collect();
    b.write(0, &words)?;
    Ok(b)
}

#[test]
fn indirect_mistakes_are_typed_errors() {
    let errors = try_with_context(Validation::On, |ctx| {
        let no_usage = host_buffer(ctx, 64, vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let short = host_buffer(ctx, 32, vk::BufferUsageFlags::INDIRECT_BUFFER)?;
        Ok((
            indirect_error(ctx, &no_usage, 1, false)?,
            indirect_error(ctx, &short, 4, false)?,
        ))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (usage, range) = (errors.0.to_string(), errors.1.to_string());
    assert!(usage.contains("INDIRECT_BUFFER"), "{usage}");
    assert!(
        matches!(&errors.1, Error::InPass { .. } | Error::SizeMismatch { .. }),
        "{range}"
    );
    assert!(range.contains("32"), "{range}");
    // Several commands on a device without multi-draw indirect, and a
    // draw count without drawIndirectCount (each switched off): the typed
    // errors.
    for (feature, counted, name) in [
        (Feature::MultiDrawIndirect, false, "multi-draw-indirect"),
        (Feature::DrawIndirectCount, true, "draw-indirect-count"),
    ] {
        let desc = ContextDesc::default()
            .validation(Validation::On)
            .act_as_if_absent(feature);
        let missing = try_with_desc(desc, |ctx| {
            let b = host_buffer(ctx, 64, vk::BufferUsageFlags::INDIRECT_BUFFER)?;
            indirect_error(ctx, &b, 2, counted)
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(missing.to_string().contains(name), "{missing}");
    }
}

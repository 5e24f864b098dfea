//! One runner for the application's whole life: a graph borrows its
//! resources for one `run` only. Resources made, used by a frame still in
//! flight and dropped right after `run` returns, and a buffer written
//! while a frame reads it, must wait for those frames: the pictures come
//! out right, with zero validation messages (core validation reports a
//! buffer or pipeline destroyed while a command buffer in flight uses it).

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{
    vk, Buffer, BufferDesc, Context, GraphicsPipelineDesc, MemoryLocation, Mesh, ShaderModule,
    Stage, Topology,
};
use lanterna_tests::{assert_pixels, with_context_sync, Tolerance};

const TINT: &str = "#version 450
layout(set = 0, binding = 0) uniform Tint { vec4 rgba; } tint;
layout(location = 0) out vec4 color;
void main() { color = tint.rgba; }";

fn tint_buffer(ctx: &Context, rgba: [f32; 4]) -> lanterna::Result<Buffer> {
    let mut b = Buffer::new(
        ctx,
        &BufferDesc {
            name: "tint",
            size: 16,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    b.write(0, &bytes(rgba))?;
    Ok(b)
}

fn bytes(rgba: [f32; 4]) -> Vec<u8> {
    rgba.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

/// One frame: the tint drawn over a 16×16 image, kept (no wait) or read
/// back (waited for).
fn frame(
    runner: &mut GraphRunner,
    vs: &ShaderModule,
    fs: &ShaderModule,
    mesh: &Mesh,
    tint: &Buffer,
    read: bool,
) -> lanterna::Result<Option<lanterna::image::RgbaImage>> {
    let mut g = RenderGraph::new();
    let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 16, 16));
    g.add_pass("tint")
        .write_color(out, LoadOp::Clear([0.0; 4]))
        .draw(Draw::new(vs, fs, mesh).buffer("tint", tint));
    g.output(
        out,
        if read {
            Output::Readback
        } else {
            Output::Export(None)
        },
    );
    let done = runner.run(g)?;
    Ok(if read { Some(done.rgba8(out)?) } else { None })
}

#[test]
fn a_runner_outlives_the_resources_of_its_frames() {
    let last = with_context_sync(|ctx| {
        // The runner first: it borrows nothing, so everything below may be
        // made and dropped while it lives.
        let mut runner = GraphRunner::new(ctx)?;
        assert_eq!(runner.frames_in_flight(), 2);
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut last = None;
        for i in 0..8u32 {
            // Shaders, a uniform buffer and (through the runner's cache) a
            // pipeline of this frame alone, dropped as soon as `run`
            // returns, with the frame still in flight.
            let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
            let fs = ShaderModule::from_glsl(ctx, TINT, Stage::Fragment, "tint.frag")?;
            let tint = tint_buffer(ctx, [i as f32 / 8.0, 0.5, 0.25, 1.0])?;
            last = frame(&mut runner, &vs, &fs, &mesh, &tint, i == 7)?;
            drop(tint);
        }
        Ok(last.unwrap())
    });
    let unorm = |v: f32| (v * 255.0).round() as u8;
    assert_pixels(
        &last,
        |_, _| Some([unorm(7.0 / 8.0), 128, 64, 255]),
        Tolerance::EXACT,
    );
}

#[test]
fn writing_a_buffer_a_frame_in_flight_reads_waits_for_that_frame() {
    let (images, serials) = with_context_sync(|ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let fs = ShaderModule::from_glsl(ctx, TINT, Stage::Fragment, "tint.frag")?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut tint = tint_buffer(ctx, [0.0, 0.0, 0.0, 1.0])?;
        let mut images = Vec::new();
        for i in 0..6u32 {
            tint.write(0, &bytes([0.0, i as f32 / 8.0, 0.0, 1.0]))?;
            // Every other frame is read back; the others stay in flight
            // while the next write lands.
            if let Some(image) = frame(&mut runner, &vs, &fs, &mesh, &tint, i % 2 == 1)? {
                images.push((i, image));
            }
        }
        // A pipeline made for one frame and dropped at once.
        let desc = GraphicsPipelineDesc::new("tint", &vs, &fs).color(vk::Format::R8G8B8A8_UNORM);
        drop(lanterna::GraphicsPipeline::new(ctx, &desc)?);
        Ok((images, runner.frames()))
    });
    assert_eq!(serials, 6);
    for (i, image) in &images {
        let g = (*i as f32 / 8.0 * 255.0).round() as u8;
        assert_pixels(image, |_, _| Some([0, g, 0, 255]), Tolerance::EXACT);
    }
}

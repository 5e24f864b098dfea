//! Lesson: triangle strips and lists. The course notes' four triangles, as
//! a strip of 6 vertices (72 bytes at 12 bytes a vertex) and as a list of 12
//! (144 bytes) — the same picture for half the memory. Then two separate
//! strips in one indexed draw, joined by a restart index (0xFFFF).
//!
//! `cargo run -p lanterna-samples --bin strip-vs-list -- --out out/strip-vs-list.png`

use clap::Parser;
use lanterna::glam::Vec3;
use lanterna::mesh::{join_strips, strip_vertices_to_list, Indices, MeshMemory};
use lanterna::{
    vk, Context, GraphicsPipeline, GraphicsPipelineDesc, RenderTarget, ShaderModule, Topology,
    COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};

/// The seed's strip: {(0,0,0), (1,2,0), (4,0,0), (3,2,0), (7,2,0), (5,3,0)}.
const SEED_STRIP: [[f32; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [1.0, 2.0, 0.0],
    [4.0, 0.0, 0.0],
    [3.0, 2.0, 0.0],
    [7.0, 2.0, 0.0],
    [5.0, 3.0, 0.0],
];

/// The seed's coordinates mapped into clip space (y up in the picture).
fn to_clip(p: [f32; 3]) -> Vec3 {
    Vec3::new(p[0] / 7.0 * 1.6 - 0.8, -(p[1] / 3.0 * 1.2 - 0.6), 0.0)
}

fn draw(
    ctx: &Context,
    topology: Topology,
    vertices: &[Vec3],
    indices: Option<&Indices>,
    size: u32,
) -> Result<image::RgbaImage, AppError> {
    let vs = ShaderModule::new(
        ctx,
        "vf_position3.vert",
        lanterna_shaders::VF_POSITION3_VERT,
    )?;
    let fs = ShaderModule::new(ctx, "vf_color.frag", lanterna_shaders::VF_COLOR_FRAG)?;
    let desc = GraphicsPipelineDesc::new("strip-vs-list", &vs, &fs)
        .vertex::<Vec3>()
        .topology(topology)
        .color(COLOR_FORMAT)
        .depth(DEPTH_FORMAT);
    let pipeline = GraphicsPipeline::new(ctx, &desc)?;
    let vb = ctx.upload_vertices("vertices", vertices)?;
    let ib = match indices {
        Some(i) => {
            Some(ctx.upload_buffer("indices", &i.as_bytes(), vk::BufferUsageFlags::INDEX_BUFFER)?)
        }
        None => None,
    };
    let mut target = RenderTarget::new(ctx, size, size)?;
    target.render(ctx, [0.05, 0.05, 0.05, 1.0], |r| {
        r.bind_pipeline(&pipeline)?;
        r.bind_vertex_buffer(0, &vb);
        match (&ib, indices) {
            (Some(b), Some(i)) => {
                r.bind_index_buffer(b, i.index_type());
                r.draw_indexed(i.len() as u32, 1)
            }
            _ => r.draw(vertices.len() as u32, 1),
        }
    })?;
    Ok(target.read_color(ctx)?)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("strip-vs-list: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = SampleArgs::parse();
    let ctx = start(&args)?;
    let size = args.height;
    let strip: Vec<Vec3> = SEED_STRIP.iter().map(|&p| to_clip(p)).collect();
    let list = strip_vertices_to_list(&strip);
    let strip_mem = MeshMemory::of::<[f32; 3]>(strip.len(), None);
    let list_mem = MeshMemory::of::<[f32; 3]>(list.len(), None);
    println!(
        "strip: {} vertices, {} bytes",
        strip.len(),
        strip_mem.total()
    );
    println!("list:  {} vertices, {} bytes", list.len(), list_mem.total());

    // Two strips, one indexed draw: the restart index ends the first.
    let mut two = strip
        .iter()
        .map(|v| *v * 0.5 + Vec3::new(-0.45, 0.0, 0.0))
        .collect::<Vec<_>>();
    two.extend(strip.iter().map(|v| *v * 0.5 + Vec3::new(0.45, 0.0, 0.0)));
    let indices = join_strips(&[
        Indices::U16((0..6).collect()),
        Indices::U16((6..12).collect()),
    ]);
    let restart_mem = MeshMemory::of::<[f32; 3]>(two.len(), Some(&indices));
    println!(
        "two strips with restart: {} vertices + {} indices = {} bytes",
        two.len(),
        indices.len(),
        restart_mem.total()
    );

    let panels = [
        draw(&ctx, Topology::TRIANGLE_STRIP, &strip, None, size)?,
        draw(&ctx, Topology::TRIANGLE_LIST, &list, None, size)?,
        draw(
            &ctx,
            Topology::TRIANGLE_STRIP_RESTART,
            &two,
            Some(&indices),
            size,
        )?,
    ];
    let mut out = image::RgbaImage::new(size * 3, size);
    for (k, p) in panels.iter().enumerate() {
        image::imageops::replace(&mut out, p, (k as u32 * size) as i64, 0);
    }
    // Write the PNG; with --window, show the image in a window instead.
    finish_sample(&ctx, &out, None, &args, "strip-vs-list")
}

//! Lesson: triangle strips and lists. The course notes' four triangles, as
//! a strip of 6 vertices (72 bytes at 12 bytes a vertex) and as a list of 12
//! (144 bytes) — the same picture for half the memory. Then two separate
//! strips in one indexed draw, joined by a restart index (0xFFFF).
//!
//! Each panel fills every triangle in a colour of its own and draws the
//! edges in white: on the left the strip's vertex order as one line strip
//! (each new vertex makes a triangle with the two before it, so the line
//! zig-zags), in the middle every list triangle's own three edges, on the
//! right the two strips' orders, the line cut where the restart index
//! ends the first strip.
//!
//! `cargo run -p lanterna-samples --bin strip-vs-list -- --out out/strip-vs-list.png`

use clap::Parser;
use lanterna::glam::Vec3;
use lanterna::mesh::{join_strips, strip_vertices_to_list, Indices, MeshMemory};
use lanterna::{
    vk, Context, GraphicsPipeline, GraphicsPipelineDesc, Primitive, RenderTarget, Rendering,
    ShaderModule, Stage, Topology, COLOR_FORMAT, DEPTH_FORMAT,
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

/// One colour a triangle.
const PALETTE: [[f32; 4]; 4] = [
    [0.85, 0.35, 0.25, 1.0],
    [0.25, 0.6, 0.85, 1.0],
    [0.35, 0.75, 0.35, 1.0],
    [0.85, 0.7, 0.25, 1.0],
];
/// Edges: alpha 2 puts them in front of the fills (the vertex shader's
/// depth is 0.5 − 0.1 a).
const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 2.0];

/// The positions of a lesson shape, coloured by a push constant.
const VERTEX: &str = "#version 450
layout(location = 0) in vec3 inPosition;
layout(push_constant) uniform Paint { vec4 color; } paint;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition.xy, 0.5 - 0.1 * paint.color.a, 1.0); color = paint.color.rgb; }";

/// The seed's coordinates mapped into clip space (y up in the picture).
fn to_clip(p: [f32; 3]) -> Vec3 {
    Vec3::new(p[0] / 7.0 * 1.6 - 0.8, -(p[1] / 3.0 * 1.2 - 0.6), 0.0)
}

/// The three pipelines a panel draws with: filled triangles (one strip
/// triangle a draw), line strips with restart (edges in vertex order) and
/// line lists (a list's edges).
struct Pipelines {
    fill: GraphicsPipeline,
    strip_edges: GraphicsPipeline,
    list_edges: GraphicsPipeline,
}

impl Pipelines {
    fn new(ctx: &Context) -> Result<Self, AppError> {
        let vs = ShaderModule::from_glsl(ctx, VERTEX, Stage::Vertex, "paint.vert")?;
        let fs = ShaderModule::new(ctx, "vf_color.frag", lanterna_shaders::VF_COLOR_FRAG)?;
        let make = |topology: Topology| {
            let desc = GraphicsPipelineDesc::new("strip-vs-list", &vs, &fs)
                .vertex::<Vec3>()
                .topology(topology)
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT);
            GraphicsPipeline::new(ctx, &desc)
        };
        Ok(Pipelines {
            fill: make(Topology::TRIANGLE_STRIP)?,
            strip_edges: make(Topology {
                primitive: Primitive::LineStrip,
                restart: true,
            })?,
            list_edges: make(Topology {
                primitive: Primitive::LineStrip,
                restart: false,
            })?,
        })
    }
}

fn paint(r: &mut Rendering<'_, '_>, color: [f32; 4]) -> lanterna::Result<()> {
    let bytes: Vec<u8> = color.iter().flat_map(|f| f.to_le_bytes()).collect();
    r.push_constants(0, &bytes)
}

/// What one panel shows.
enum Panel<'a> {
    /// A strip: its triangles, then its vertex order.
    Strip(&'a [Vec3]),
    /// A list: its triangles, then each one's outline.
    List(&'a [Vec3]),
    /// Strips joined by restart indices: each strip's triangles, then the
    /// indexed line strip that the restart cuts.
    Restart(&'a [Vec3], &'a [usize], &'a Indices),
}

fn draw(
    ctx: &Context,
    pipelines: &Pipelines,
    panel: &Panel,
    size: u32,
) -> Result<image::RgbaImage, AppError> {
    let vertices: &[Vec3] = match panel {
        Panel::Strip(v) | Panel::List(v) | Panel::Restart(v, ..) => v,
    };
    // A list's outlines: each triangle's corners and its first again.
    let outline: Vec<Vec3> = match panel {
        Panel::List(v) => v.chunks(3).flat_map(|t| [t[0], t[1], t[2], t[0]]).collect(),
        _ => Vec::new(),
    };
    let vb = ctx.upload_vertices("vertices", vertices)?;
    let ob = if outline.is_empty() {
        None
    } else {
        Some(ctx.upload_vertices("outline", &outline)?)
    };
    let ib = match panel {
        Panel::Restart(.., i) => {
            Some(ctx.upload_buffer("indices", &i.as_bytes(), vk::BufferUsageFlags::INDEX_BUFFER)?)
        }
        _ => None,
    };
    let mut target = RenderTarget::new(ctx, size, size)?;
    target.render(ctx, [0.05, 0.05, 0.05, 1.0], |r| {
        r.bind_pipeline(&pipelines.fill)?;
        r.bind_vertex_buffer(0, &vb);
        match panel {
            Panel::Strip(v) => {
                // Triangle k of a strip is vertices k, k+1, k+2.
                for k in 0..v.len().saturating_sub(2) {
                    paint(r, PALETTE[k % PALETTE.len()])?;
                    r.draw_range(k as u32, 3)?;
                }
            }
            Panel::List(v) => {
                for k in 0..v.len() / 3 {
                    paint(r, PALETTE[k % PALETTE.len()])?;
                    r.draw_range(3 * k as u32, 3)?;
                }
            }
            Panel::Restart(_, starts, _) => {
                for (s, w) in starts.windows(2).enumerate() {
                    for k in w[0]..w[1].saturating_sub(2) {
                        paint(r, PALETTE[(k - w[0] + 2 * s) % PALETTE.len()])?;
                        r.draw_range(k as u32, 3)?;
                    }
                }
            }
        }
        match (panel, &ib, &ob) {
            (Panel::Strip(v), ..) => {
                r.bind_pipeline(&pipelines.list_edges)?;
                r.bind_vertex_buffer(0, &vb);
                paint(r, WHITE)?;
                r.draw(v.len() as u32, 1)?;
            }
            (Panel::List(_), _, Some(ob)) => {
                r.bind_pipeline(&pipelines.list_edges)?;
                r.bind_vertex_buffer(0, ob);
                paint(r, WHITE)?;
                for k in 0..outline.len() / 4 {
                    r.draw_range(4 * k as u32, 4)?;
                }
            }
            (Panel::Restart(.., i), Some(ib), _) => {
                r.bind_pipeline(&pipelines.strip_edges)?;
                r.bind_vertex_buffer(0, &vb);
                r.bind_index_buffer(ib, i.index_type());
                paint(r, WHITE)?;
                r.draw_indexed(i.len() as u32, 1)?;
            }
            _ => {}
        }
        Ok(())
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

    let pipelines = Pipelines::new(&ctx)?;
    let panels = [
        draw(&ctx, &pipelines, &Panel::Strip(&strip), size)?,
        draw(&ctx, &pipelines, &Panel::List(&list), size)?,
        draw(
            &ctx,
            &pipelines,
            &Panel::Restart(&two, &[0, 6, 12], &indices),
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

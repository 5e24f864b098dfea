//! Lesson: vertex formats. The same triangle fed four ways — vec2; vec3;
//! position + color; position, normal, tangent and uv — each with its Rust
//! vertex type. Lanterna derives each pipeline's vertex input state from the
//! vertex shader and the type (printed below); the four images are put side
//! by side.
//!
//! `cargo run -p lanterna-samples --bin vertex-formats -- --out out/vertex-formats.png`

use clap::Parser;
use lanterna::glam::{Vec2, Vec3, Vec4};
use lanterna::{
    Context, GraphicsPipeline, GraphicsPipelineDesc, RenderTarget, ShaderModule, Vertex,
    COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_app::{finish_sample, start, AppError, SampleArgs};

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct P2 {
    position: Vec2,
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct P3 {
    position: Vec3,
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct PositionColor {
    position: Vec3,
    color: Vec3,
}

/// The SPEC's glam vertex: 64 bytes, tangent at offset 32.
#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Pntu {
    position: Vec3,
    normal: Vec3,
    tangent: Vec4,
    uv: Vec2,
}

const CORNERS: [[f32; 2]; 3] = [[0.0, -0.8], [-0.8, 0.8], [0.8, 0.8]];

/// Renders one panel: `V` through `shader`, from `vertices`.
fn panel<V: Vertex>(
    ctx: &Context,
    name: &str,
    shader: &[u32],
    vertices: &[V],
    size: u32,
) -> Result<image::RgbaImage, AppError> {
    let vs = ShaderModule::new(ctx, name, shader)?;
    let fs = ShaderModule::new(ctx, "vf_color.frag", lanterna_shaders::VF_COLOR_FRAG)?;
    let pipeline = GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc::new(name, &vs, &fs)
            .vertex::<V>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT),
    )?;
    let layout = pipeline.vertex_layout();
    println!("{name}: stride {} bytes", layout.bindings[0].stride);
    for a in &layout.attributes {
        println!(
            "  location {} {:?} at offset {}",
            a.location, a.format, a.offset
        );
    }
    let buffer = ctx.upload_vertices(name, vertices)?;
    let mut target = RenderTarget::new(ctx, size, size)?;
    target.render(ctx, [0.05, 0.05, 0.05, 1.0], |r| {
        r.bind_pipeline(&pipeline)?;
        r.bind_vertex_buffer(0, &buffer);
        r.draw(vertices.len() as u32, 1)
    })?;
    Ok(target.read_color(ctx)?)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vertex-formats: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), AppError> {
    let args = SampleArgs::parse();
    let ctx = start(&args)?;
    let size = args.height;
    use lanterna_shaders as s;
    let colors = [Vec3::X, Vec3::Y, Vec3::Z];
    let panels = [
        panel(
            &ctx,
            "vf_position2.vert",
            s::VF_POSITION2_VERT,
            &CORNERS.map(|p| P2 {
                position: Vec2::from(p),
            }),
            size,
        )?,
        panel(
            &ctx,
            "vf_position3.vert",
            s::VF_POSITION3_VERT,
            &CORNERS.map(|p| P3 {
                position: Vec3::new(p[0], p[1], 0.0),
            }),
            size,
        )?,
        panel(
            &ctx,
            "vf_position_color.vert",
            s::VF_POSITION_COLOR_VERT,
            &[0, 1, 2].map(|i| PositionColor {
                position: Vec3::new(CORNERS[i][0], CORNERS[i][1], 0.0),
                color: colors[i],
            }),
            size,
        )?,
        panel(
            &ctx,
            "vf_pntu.vert",
            s::VF_PNTU_VERT,
            &[0, 1, 2].map(|i| Pntu {
                position: Vec3::new(CORNERS[i][0], CORNERS[i][1], 0.0),
                normal: Vec3::new(0.0, 0.0, 0.9),
                tangent: Vec4::new(1.0, 0.0, 0.0, if i == 0 { 1.0 } else { -1.0 }),
                uv: Vec2::new(i as f32 / 2.0, 0.0),
            }),
            size,
        )?,
    ];
    let mut out = image::RgbaImage::new(size * 4, size);
    for (k, p) in panels.iter().enumerate() {
        image::imageops::replace(&mut out, p, (k as u32 * size) as i64, 0);
    }
    // Write the PNG; with --window, show the image in a window instead.
    finish_sample(&ctx, &out, None, &args, "vertex-formats")
}

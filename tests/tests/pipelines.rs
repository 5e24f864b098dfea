//! Pipelines built by reflection, drawn on lavapipe for the seed's vertex
//! formats and checked against CPU expectations (pipeline_errors.rs has
//! every pipeline error).

use lanterna::glam::{Vec2, Vec3, Vec4};
use lanterna::mesh::{join_strips, Indices};
use lanterna::vertex::vertex_bytes;
use lanterna::vk;
use lanterna::{
    Context, GraphicsPipeline, GraphicsPipelineDesc, PipelineCache, RenderTarget, ShaderModule,
    Topology, Vertex, COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_shaders::{compile_glsl, ShaderStage};
use lanterna_tests::raster::{classify, unorm};
use lanterna_tests::{assert_pixels, save_for_inspection, with_context, Tolerance};

const W: u32 = 96;
const H: u32 = 96;
const BLACK: [u8; 4] = [0, 0, 0, 255];

pub(crate) fn module(
    ctx: &Context,
    name: &str,
    stage: ShaderStage,
    body: &str,
) -> lanterna::Result<ShaderModule> {
    let source = format!("#version 450\n{body}\n");
    let words = compile_glsl(&source, stage, name).unwrap_or_else(|e| panic!("{e}"));
    ShaderModule::new(ctx, name, &words)
}

/// Draws `vertices` (and `indices`) with `desc` into a fresh target.
fn render(
    ctx: &Context,
    desc: &GraphicsPipelineDesc<'_>,
    vertices: &[u8],
    indices: Option<&Indices>,
    count: u32,
) -> lanterna::Result<image::RgbaImage> {
    let pipeline = GraphicsPipeline::new(ctx, desc)?;
    let vb = ctx.upload_buffer("vertices", vertices, vk::BufferUsageFlags::VERTEX_BUFFER)?;
    let ib = match indices {
        Some(i) => {
            Some(ctx.upload_buffer("indices", &i.as_bytes(), vk::BufferUsageFlags::INDEX_BUFFER)?)
        }
        None => None,
    };
    let mut target = RenderTarget::new(ctx, W, H)?;
    target.render(ctx, [0.0, 0.0, 0.0, 1.0], |r| {
        r.bind_pipeline(&pipeline)?;
        r.bind_vertex_buffer(0, &vb);
        match (&ib, indices) {
            (Some(buffer), Some(i)) => {
                r.bind_index_buffer(buffer, i.index_type());
                r.draw_indexed(i.len() as u32, 1)
            }
            _ => r.draw(count, 1),
        }
    })?;
    let image = target.read_color(ctx)?;
    save_for_inspection(desc.name, &image);
    Ok(image)
}

const TRI: [[f32; 2]; 3] = [[0.0, -0.8], [-0.8, 0.8], [0.8, 0.8]];
pub(crate) const SOLID_FS: &str = "layout(location = 0) out vec4 outColor;\nvoid main() { outColor = vec4(1.0, 0.5, 0.25, 1.0); }";

fn solid_expectation(x: u32, y: u32) -> Option<[u8; 4]> {
    classify(TRI, W, H, x, y, 1.5).map(|inside| match inside {
        Some(_) => [255, 128, 64, 255],
        None => BLACK,
    })
}

#[test]
fn vec2_positions_in_2d() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct P2 {
        position: Vec2,
    }
    let image = with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        let desc = GraphicsPipelineDesc::new("vec2", &vs, &fs)
            .vertex::<P2>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let verts = TRI.map(|p| P2 {
            position: Vec2::from(p),
        });
        render(ctx, &desc, &vertex_bytes(&verts), None, 3)
    });
    assert_pixels(&image, solid_expectation, Tolerance::EXACT);
}

#[test]
fn vec3_positions_with_the_layout_from_the_shader_alone() {
    let image = with_context(|ctx| {
        let vs = module(ctx, "p3.vert", ShaderStage::Vertex, "layout(location = 0) in vec3 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        // No vertex type: tightly packed vec3, stride 12.
        let desc = GraphicsPipelineDesc::new("vec3", &vs, &fs)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let verts: Vec<[f32; 3]> = TRI.iter().map(|p| [p[0], p[1], 0.5]).collect();
        render(ctx, &desc, &vertex_bytes(&verts), None, 3)
    });
    assert_pixels(&image, solid_expectation, Tolerance::EXACT);
}

#[test]
fn position_and_color_interpolate() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct PC {
        position: [f32; 3],
        color: [f32; 3],
    }
    const COLORS: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let image = with_context(|ctx| {
        let vs = module(ctx, "pc.vert", ShaderStage::Vertex, "layout(location = 0) in vec3 inPosition;\nlayout(location = 1) in vec3 inColor;\nlayout(location = 0) out vec3 color;\nvoid main() { gl_Position = vec4(inPosition, 1.0); color = inColor; }")?;
        let fs = module(ctx, "pc.frag", ShaderStage::Fragment, "layout(location = 0) in vec3 color;\nlayout(location = 0) out vec4 outColor;\nvoid main() { outColor = vec4(color, 1.0); }")?;
        let desc = GraphicsPipelineDesc::new("pc", &vs, &fs)
            .vertex::<PC>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let verts: Vec<PC> = (0..3)
            .map(|i| PC {
                position: [TRI[i][0], TRI[i][1], 0.0],
                color: COLORS[i],
            })
            .collect();
        render(ctx, &desc, &vertex_bytes(&verts), None, 3)
    });
    assert_pixels(
        &image,
        |x, y| {
            classify(TRI, W, H, x, y, 1.5).map(|inside| match inside {
                Some(b) => {
                    let c = |k: usize| {
                        unorm(b[0] * COLORS[0][k] + b[1] * COLORS[1][k] + b[2] * COLORS[2][k])
                    };
                    [c(0), c(1), c(2), 255]
                }
                None => BLACK,
            })
        },
        Tolerance::channel(1),
    );
}

/// The SPEC's glam vertex (64 bytes, tangent at 32): every attribute is read
/// from its real offset, or the color comes out wrong.
#[test]
fn position_normal_tangent_uv_with_the_glam_struct() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Pntu {
        position: Vec3,
        normal: Vec3,
        tangent: Vec4,
        uv: Vec2,
    }
    let image = with_context(|ctx| {
        let vs = module(ctx, "pntu.vert", ShaderStage::Vertex, "layout(location = 0) in vec3 inPosition;\nlayout(location = 1) in vec3 inNormal;\nlayout(location = 2) in vec4 inTangent;\nlayout(location = 3) in vec2 inUV;\nlayout(location = 0) out vec4 v;\nvoid main() { gl_Position = vec4(inPosition, 1.0); v = vec4(inNormal.y, inTangent.z, inUV.x, inTangent.w * inUV.y); }")?;
        let fs = module(ctx, "pntu.frag", ShaderStage::Fragment, "layout(location = 0) in vec4 v;\nlayout(location = 0) out vec4 outColor;\nvoid main() { outColor = v; }")?;
        let desc = GraphicsPipelineDesc::new("pntu", &vs, &fs)
            .vertex::<Pntu>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        assert_eq!(std::mem::size_of::<Pntu>(), 64);
        let verts: Vec<Pntu> = TRI
            .iter()
            .map(|p| Pntu {
                position: Vec3::new(p[0], p[1], 0.0),
                normal: Vec3::new(0.9, 0.25, 0.9),
                tangent: Vec4::new(0.9, 0.9, 0.5, 1.0),
                uv: Vec2::new(0.75, 0.6),
            })
            .collect();
        render(ctx, &desc, &vertex_bytes(&verts), None, 3)
    });
    assert_pixels(
        &image,
        |x, y| {
            classify(TRI, W, H, x, y, 1.5).map(|inside| match inside {
                Some(_) => [unorm(0.25), unorm(0.5), unorm(0.75), unorm(0.6)],
                None => BLACK,
            })
        },
        Tolerance::EXACT,
    );
}

/// Two quads in one indexed strip, separated by a restart index: the space
/// between them stays empty. Without restart, the joining triangles fill it.
#[test]
fn a_strip_with_restart() {
    let quad = |x0: f32, x1: f32| [[x0, -0.5], [x0, 0.5], [x1, -0.5], [x1, 0.5]];
    let mut verts: Vec<[f32; 2]> = quad(-0.9, -0.3).to_vec();
    verts.extend(quad(0.3, 0.9));
    let strip = join_strips(&[
        Indices::U16(vec![0, 1, 2, 3]),
        Indices::U16(vec![4, 5, 6, 7]),
    ]);
    assert_eq!(strip, Indices::U16(vec![0, 1, 2, 3, 0xFFFF, 4, 5, 6, 7]));
    let draw = |topology: Topology| {
        with_context(|ctx| {
            let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
            let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
            let desc = GraphicsPipelineDesc::new("strip", &vs, &fs)
                .topology(topology)
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT);
            render(ctx, &desc, &vertex_bytes(&verts), Some(&strip), 0)
        })
    };
    let restarted = draw(Topology::TRIANGLE_STRIP_RESTART);
    let in_quad = |x: f32, y: f32, x0: f32, x1: f32| x > x0 && x < x1 && y > -0.5 && y < 0.5;
    assert_pixels(
        &restarted,
        |x, y| {
            let (fx, fy) = (
                (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
                (y as f32 + 0.5) / H as f32 * 2.0 - 1.0,
            );
            let near = |a: f32, b: f32| (a - b).abs() < 2.5 / W as f32 * 2.0;
            if [-0.9, -0.3, 0.3, 0.9].iter().any(|&e| near(fx, e))
                || near(fy, -0.5)
                || near(fy, 0.5)
            {
                return None;
            }
            Some(
                if in_quad(fx, fy, -0.9, -0.3) || in_quad(fx, fy, 0.3, 0.9) {
                    [255, 128, 64, 255]
                } else {
                    BLACK
                },
            )
        },
        Tolerance::EXACT,
    );
    // Restart disabled: 0xFFFF is no longer special... it is an invalid
    // vertex index, so draw the strip without the restart index instead:
    // the triangles joining the quads cover the gap.
    let joined = with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        let desc = GraphicsPipelineDesc::new("strip-joined", &vs, &fs)
            .topology(Topology::TRIANGLE_STRIP)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        render(
            ctx,
            &desc,
            &vertex_bytes(&verts),
            Some(&Indices::U16(vec![0, 1, 2, 3, 4, 5, 6, 7])),
            0,
        )
    });
    assert_eq!(restarted.get_pixel(W / 2, H / 2).0, BLACK);
    assert_ne!(joined.get_pixel(W / 2, H / 2).0, BLACK);
}

#[test]
fn push_constants_reach_the_fragment_shader() {
    let image = with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "push.frag", ShaderStage::Fragment, "layout(push_constant) uniform Push { vec4 color; } pc;\nlayout(location = 0) out vec4 outColor;\nvoid main() { outColor = pc.color; }")?;
        let desc = GraphicsPipelineDesc::new("push", &vs, &fs)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let pipeline = GraphicsPipeline::new(ctx, &desc)?;
        assert_eq!(
            pipeline.resources().push_constants,
            Some((0, 16, vk::ShaderStageFlags::FRAGMENT))
        );
        let vb = ctx.upload_buffer(
            "v",
            &vertex_bytes(&TRI),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let mut target = RenderTarget::new(ctx, W, H)?;
        let color: Vec<u8> = [0.2f32, 0.4, 0.6, 1.0]
            .iter()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        target.render(ctx, [0.0, 0.0, 0.0, 1.0], |r| {
            r.bind_pipeline(&pipeline)?;
            let err = r.push_constants(16, &color).unwrap_err().to_string();
            assert!(err.contains("0..16"), "{err}");
            r.push_constants(0, &color)?;
            r.bind_vertex_buffer(0, &vb);
            r.draw(3, 1)
        })?;
        target.read_color(ctx)
    });
    assert_pixels(
        &image,
        |x, y| {
            classify(TRI, W, H, x, y, 1.5).map(|i| {
                if i.is_some() {
                    [51, 102, 153, 255]
                } else {
                    BLACK
                }
            })
        },
        Tolerance::EXACT,
    );
}

/// Builds a pipeline from GLSL bodies and returns its interface error.
#[test]
fn the_cache_hits_on_the_second_creation_and_saves_to_a_file() {
    let path = std::env::temp_dir().join(format!(
        "lanterna-pipeline-cache-{}.bin",
        std::process::id()
    ));
    let _ = std::fs::remove_file(&path);
    with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        let desc = GraphicsPipelineDesc::new("cached", &vs, &fs).color(COLOR_FORMAT);
        let cache = PipelineCache::open(ctx, &path)?;
        let first = cache.graphics(&desc)?;
        let second = cache.graphics(&desc)?;
        assert!(std::sync::Arc::ptr_eq(&first, &second));
        assert_eq!((cache.hits(), cache.misses(), cache.len()), (1, 1, 1));
        // Another description is another pipeline.
        let strip = desc.clone().topology(Topology::TRIANGLE_STRIP);
        cache.graphics(&strip)?;
        assert_eq!((cache.misses(), cache.len()), (2, 2));
        cache.save()?;
        drop((first, second));
        drop(cache);
        let saved = std::fs::read(&path).expect("the cache file");
        assert!(saved.len() >= 32, "{} bytes", saved.len());
        // Reopened from the file, it builds again without error.
        let reopened = PipelineCache::open(ctx, &path)?;
        reopened.graphics(&desc)?;
        // A file of garbage is ignored, not trusted.
        std::fs::write(&path, b"not a pipeline cache at all, not at all").unwrap();
        PipelineCache::open(ctx, &path)?.graphics(&desc)?;
        Ok(())
    });
    let _ = std::fs::remove_file(&path);
}

/// Two instances of one triangle, offset by a per-instance binding.
#[test]
fn per_instance_bindings_offset_each_instance() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Corner {
        position: [f32; 2],
    }
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Placement {
        offset: [f32; 2],
        color: [f32; 3],
    }
    let small = [[0.0f32, -0.3], [-0.3, 0.3], [0.3, 0.3]];
    let placements = [
        Placement {
            offset: [-0.5, 0.0],
            color: [1.0, 0.0, 0.0],
        },
        Placement {
            offset: [0.5, 0.0],
            color: [0.0, 0.0, 1.0],
        },
    ];
    let image = with_context(|ctx| {
        let vs = module(ctx, "inst.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nlayout(location = 1) in vec2 inOffset;\nlayout(location = 2) in vec3 inColor;\nlayout(location = 0) out vec3 color;\nvoid main() { gl_Position = vec4(inPosition + inOffset, 0.0, 1.0); color = inColor; }")?;
        let fs = module(ctx, "inst.frag", ShaderStage::Fragment, "layout(location = 0) in vec3 color;\nlayout(location = 0) out vec4 outColor;\nvoid main() { outColor = vec4(color, 1.0); }")?;
        let desc = GraphicsPipelineDesc::new("instanced", &vs, &fs)
            .vertex::<Corner>()
            .instance::<Placement>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        let pipeline = GraphicsPipeline::new(ctx, &desc)?;
        assert_eq!(
            pipeline.vertex_layout().bindings[1].input_rate,
            vk::VertexInputRate::INSTANCE
        );
        let corners: Vec<Corner> = small.iter().map(|&p| Corner { position: p }).collect();
        let vb = ctx.upload_vertices("corners", &corners)?;
        let ib = ctx.upload_vertices("placements", &placements)?;
        let mut target = RenderTarget::new(ctx, W, H)?;
        target.render(ctx, [0.0, 0.0, 0.0, 1.0], |r| {
            r.bind_pipeline(&pipeline)?;
            r.bind_vertex_buffer(0, &vb);
            r.bind_vertex_buffer(1, &ib);
            r.draw(3, 2)
        })?;
        target.read_color(ctx)
    });
    save_for_inspection("instanced", &image);
    assert_pixels(
        &image,
        |x, y| {
            for p in &placements {
                let tri = small.map(|v| [v[0] + p.offset[0], v[1] + p.offset[1]]);
                match classify(tri, W, H, x, y, 1.5) {
                    None => return None,
                    Some(Some(_)) => {
                        return Some([unorm(p.color[0]), unorm(p.color[1]), unorm(p.color[2]), 255])
                    }
                    Some(None) => {}
                }
            }
            Some(BLACK)
        },
        Tolerance::EXACT,
    );
}

/// Restart on a list: drawn where the device has primitiveTopologyListRestart
/// (lavapipe does), an error naming the feature where it does not.
#[test]
fn restart_on_a_list_follows_the_device_feature() {
    with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        let list_restart = Topology {
            primitive: lanterna::Primitive::TriangleList,
            restart: true,
        };
        let desc = GraphicsPipelineDesc::new("list-restart", &vs, &fs)
            .topology(list_restart)
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        match GraphicsPipeline::new(ctx, &desc) {
            Ok(_) => assert!(ctx.features().contains(lanterna::Feature::ListRestart)),
            Err(e) => {
                assert!(!ctx.features().contains(lanterna::Feature::ListRestart));
                assert!(
                    e.to_string().contains("primitiveTopologyListRestart"),
                    "{e}"
                );
            }
        }
        Ok(())
    });
}

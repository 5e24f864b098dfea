//! One `Mesh` type, drawn through a `Rendering` and by a graph's `Draw`,
//! with indices from `Context::upload_indices`, and the narrow vertex
//! formats: normalized 8-bit (`#[vertex(normalized)]`), half floats and
//! 16-bit integers, checked against the shader's inputs.

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::half::f16;
use lanterna::reflect::reflect_entry;
use lanterna::vertex::{Vertex, VertexBinding, VertexLayout};
use lanterna::{
    vk, Error, GraphicsPipeline, GraphicsPipelineDesc, Indices, Mesh, Misfit, RenderTarget,
    ShaderModule, Stage, Topology, VertexLayoutError, COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_tests::with_context;

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Narrow {
    position: [f32; 2],
    #[vertex(normalized)]
    color: [u8; 4],
    #[vertex(normalized)]
    normal: [i8; 4],
    uv: [f16; 2],
    id: u16,
}

const NARROW_VS: &str = "#version 450
layout(location = 0) in vec2 inPosition;
layout(location = 1) in vec4 inColor;
layout(location = 2) in vec4 inNormal;
layout(location = 3) in vec2 inUV;
layout(location = 4) in uint inId;
layout(location = 0) flat out vec4 color;
layout(location = 1) flat out vec4 normal;
layout(location = 2) flat out vec2 uv;
layout(location = 3) flat out uint id;
void main() {
    color = inColor;
    normal = inNormal;
    uv = inUV;
    id = inId;
    gl_Position = vec4(inPosition, 0.5, 1.0);
}";

const NARROW_FS: &str = "#version 450
layout(location = 0) flat in vec4 color;
layout(location = 1) flat in vec4 normal;
layout(location = 2) flat in vec2 uv;
layout(location = 3) flat in uint id;
layout(location = 0) out vec4 outColor;
void main() {
    outColor = vec4(color.g, normal.x * 0.5 + 0.5 + normal.z * 0.25, uv.y, float(id) / 255.0);
}";

fn quad() -> (Vec<Narrow>, Indices) {
    let v = |x: f32, y: f32| Narrow {
        position: [x, y],
        color: [51, 102, 153, 255],
        normal: [-127, 0, 127, 0],
        uv: [f16::from_f32(0.25), f16::from_f32(0.75)],
        id: 7,
    };
    let vertices = vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)];
    (vertices, Indices::U16(vec![0, 1, 2, 0, 2, 3]))
}

/// color.g = 102/255; normal.x = -1 → 0, + normal.z (1) * 0.25 → 0.25
/// = 64/255 (rounded); uv.y = 0.75 → 191; id 7 → 7.
const EXPECTED: [u8; 4] = [102, 64, 191, 7];

#[test]
fn narrow_formats_are_fetched_as_the_shader_declares_them() {
    let words = lanterna_shaders::compile_glsl(
        NARROW_VS,
        lanterna_shaders::ShaderStage::Vertex,
        "narrow.vert",
    )
    .unwrap();
    let r = reflect_entry(&words, "narrow.vert").unwrap();
    let layout = VertexLayout::derive(&r, &[VertexBinding::per_vertex::<Narrow>(0)]).unwrap();
    let formats: Vec<(u32, vk::Format, u32)> = layout
        .attributes
        .iter()
        .map(|a| (a.location, a.format, a.offset))
        .collect();
    assert_eq!(
        formats,
        [
            (0, vk::Format::R32G32_SFLOAT, 0),
            (1, vk::Format::R8G8B8A8_UNORM, 8),
            (2, vk::Format::R8G8B8A8_SNORM, 12),
            (3, vk::Format::R16G16_SFLOAT, 16),
            (4, vk::Format::R16_UINT, 20),
        ]
    );
    // 22 bytes of fields, 24 with the struct's alignment: a float-only
    // vertex of the same data would take 2 + 4 + 4 + 2 + 1 = 13 floats (52).
    assert_eq!(layout.bindings[0].stride, 24);
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Plain {
    position: [f32; 2],
    color: [u8; 4],
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct NormalizedToUint {
    position: [f32; 2],
    #[vertex(normalized)]
    color: [u8; 4],
}

#[test]
fn a_small_integer_field_meets_a_float_input_only_normalized() {
    let source = |color: &str| {
        format!(
            "#version 450\nlayout(location = 0) in vec2 inPosition;\nlayout(location = 1) in {color} inColor;\nvoid main() {{ gl_Position = vec4(inPosition, 0.0, 1.0); }}\n"
        )
    };
    let shader = |color: &str| {
        let w = lanterna_shaders::compile_glsl(
            &source(color),
            lanterna_shaders::ShaderStage::Vertex,
            "c.vert",
        )
        .unwrap();
        reflect_entry(&w, "c.vert").unwrap()
    };
    // [u8; 4] without `normalized` against a vec4: the error says how.
    let err = VertexLayout::derive(&shader("vec4"), &[VertexBinding::per_vertex::<Plain>(0)])
        .unwrap_err();
    match err.vertex_layout_error() {
        Some(VertexLayoutError::Misfit { field, misfit, .. }) => {
            assert_eq!(field, "color");
            assert_eq!(*misfit, Misfit::NotNormalized { bits: 8 });
        }
        other => panic!("{other:?}: {err}"),
    }
    assert!(err.to_string().contains("#[vertex(normalized)]"), "{err}");
    // The same field feeds a uvec4 as integers.
    let ok =
        VertexLayout::derive(&shader("uvec4"), &[VertexBinding::per_vertex::<Plain>(0)]).unwrap();
    assert_eq!(ok.attributes[1].format, vk::Format::R8G8B8A8_UINT);
    // Normalized, it cannot feed a uvec4.
    let err = VertexLayout::derive(
        &shader("uvec4"),
        &[VertexBinding::per_vertex::<NormalizedToUint>(0)],
    )
    .unwrap_err();
    assert!(
        matches!(
            err.vertex_layout_error(),
            Some(VertexLayoutError::Misfit {
                misfit: Misfit::Kind { .. },
                ..
            })
        ),
        "{err}"
    );
}

#[test]
fn one_mesh_draws_through_a_rendering_and_in_a_graph() {
    let (through_rendering, in_graph) = with_context(|ctx| {
        let vs = ShaderModule::from_glsl(ctx, NARROW_VS, Stage::Vertex, "narrow.vert")?;
        let fs = ShaderModule::from_glsl(ctx, NARROW_FS, Stage::Fragment, "narrow.frag")?;
        let (vertices, indices) = quad();
        let mesh = Mesh::new(
            ctx,
            "quad",
            &vertices,
            Some(&indices),
            Topology::TRIANGLE_LIST,
        )?;
        assert_eq!(
            mesh.indices().map(|i| (i.count, i.index_type)),
            Some((6, vk::IndexType::UINT16))
        );
        // Through a rendering scope, with a pipeline built for the mesh.
        let pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("narrow", &vs, &fs)
                .vertex::<Narrow>()
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        let mut target = RenderTarget::new(ctx, 16, 16)?;
        target.render(ctx, [0.0; 4], |r| {
            r.bind_pipeline(&pipeline)?;
            r.draw_mesh(&mesh)
        })?;
        let a = target.read_color(ctx)?;
        // In a graph, the same mesh.
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 16, 16));
        g.add_pass("narrow")
            .write_color(out, LoadOp::Clear([0.0; 4]))
            .draw(Draw::new(&vs, &fs, &mesh));
        g.output(out, Output::Readback);
        let b = runner.run(g)?.rgba8(out)?;

        // A pipeline for another vertex type or topology is refused.
        let list = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("strip", &vs, &fs)
                .vertex::<Narrow>()
                .topology(Topology::TRIANGLE_STRIP)
                .color(COLOR_FORMAT)
                .depth(DEPTH_FORMAT),
        )?;
        let err = target
            .render(ctx, [0.0; 4], |r| {
                r.bind_pipeline(&list)?;
                r.draw_mesh(&mesh)
            })
            .unwrap_err();
        assert!(
            matches!(&err, Error::InvalidInput { why, .. } if why.contains("TRIANGLE") || why.contains("Strip")),
            "{err}"
        );
        let plain_mesh = Mesh::new(
            ctx,
            "plain",
            &[Plain {
                position: [0.0; 2],
                color: [0; 4],
            }],
            None,
            Topology::TRIANGLE_LIST,
        )?;
        let err = target
            .render(ctx, [0.0; 4], |r| {
                r.bind_pipeline(&pipeline)?;
                r.draw_mesh(&plain_mesh)
            })
            .unwrap_err();
        assert!(err.to_string().contains("Plain (12 bytes"), "{err}");
        Ok((a, b))
    });
    for (name, image) in [("rendering", &through_rendering), ("graph", &in_graph)] {
        for p in image.pixels() {
            assert_eq!(p.0, EXPECTED, "{name}");
        }
    }
}

#[test]
fn a_vertex_format_the_device_cannot_fetch_is_refused_before_the_driver() {
    // lavapipe fetches every format Lanterna's attributes produce; the
    // device's answer for the first attribute is faked here.
    with_context(|ctx| {
        let vs = ShaderModule::from_glsl(ctx, NARROW_VS, Stage::Vertex, "narrow.vert")?;
        let fs = ShaderModule::from_glsl(ctx, NARROW_FS, Stage::Fragment, "narrow.frag")?;
        let desc = GraphicsPipelineDesc::new("narrow", &vs, &fs)
            .vertex::<Narrow>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT);
        // Supported for real: every narrow format builds.
        GraphicsPipeline::new(ctx, &desc)?;
        ctx.inject_fault(
            lanterna::fault::FaultPoint::VertexFormat,
            2,
            vk::Result::ERROR_FORMAT_NOT_SUPPORTED,
        );
        let err = GraphicsPipeline::new(ctx, &desc).unwrap_err();
        match err.vertex_layout_error() {
            Some(VertexLayoutError::FormatUnsupported {
                pipeline,
                location,
                format,
                ..
            }) => {
                assert_eq!((pipeline.as_str(), *location), ("narrow", 1));
                assert_eq!(*format, vk::Format::R8G8B8A8_UNORM);
            }
            other => panic!("{other:?}: {err}"),
        }
        assert!(err.to_string().contains("pad the field"), "{err}");
        Ok(())
    });
}

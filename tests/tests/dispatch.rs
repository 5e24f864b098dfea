//! Declared compute dispatches on the graph, under synchronization
//! validation: bindings by name, uses registered from them (so the graph
//! places every barrier), descriptor sets kept by the runner, and the
//! dispatch sized from the shader's (specialized) workgroup size.

use lanterna::graph::{Dispatch, Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::Specialization;
use lanterna::Mesh;
use lanterna::{vk, ComputePipeline, GraphError, Sampler, SamplerDesc, ShaderModule, Validation};
use lanterna_tests::glslc::glslc;
use lanterna_tests::try_with_context;

const FULLSCREEN_VS: &str = include_str!("../../shaders/glsl/fullscreen.vert");

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

/// Writes a gradient of the texel's coordinates, and counts its
/// invocations in a storage buffer (glslc: naga's GLSL has no atomics): every texel of an image that is no
/// multiple of 8×8 must be written, by exactly one invocation in bounds.
const GRADIENT_CS: &str = "#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba8) uniform writeonly image2D field;
layout(set = 0, binding = 1) buffer Counts { uint invocations; uint in_bounds; } counts;
layout(push_constant) uniform Push { float blue; } push;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    atomicAdd(counts.invocations, 1u);
    if (any(greaterThanEqual(p, imageSize(field)))) { return; }
    atomicAdd(counts.in_bounds, 1u);
    imageStore(field, p, vec4(float(p.x) / 255.0, float(p.y) / 255.0, push.blue, 1.0));
}";

/// Copies the field through a sampled texture (a graphics pass reading
/// what the compute pass wrote).
const SHOW_FS: &str = "#version 450
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform texture2D field;
layout(set = 0, binding = 1) uniform sampler nearest;
void main() { color = texture(sampler2D(field, nearest), uv); }";

#[test]
fn compute_then_graphics_then_readback_from_declared_dispatches() {
    let (w, h) = (37u32, 21u32);
    let (image, counts, groups) = sync(|ctx| {
        let cs = ShaderModule::new(ctx, "gradient.comp", &glslc(GRADIENT_CS, "comp"))?;
        let gradient = ComputePipeline::new(ctx, "gradient", &cs)?;
        assert_eq!(gradient.workgroup_size(), [8, 8, 1]);
        let vs = ShaderModule::from_glsl(
            ctx,
            FULLSCREEN_VS,
            lanterna::Stage::Vertex,
            "fullscreen.vert",
        )?;
        let fs = ShaderModule::from_glsl(ctx, SHOW_FS, lanterna::Stage::Fragment, "show.frag")?;
        let fullscreen = Mesh::procedural(3, lanterna::Topology::TRIANGLE_LIST);
        let nearest = Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut last = None;
        // Three frames: the plan and the descriptor sets of one frame are
        // not reused wrongly by the next.
        for blue in [0.25f32, 0.5, 0.75] {
            let mut g = RenderGraph::new();
            let field = g.image("field", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
            let counts = g.buffer("counts", 8);
            let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
            // The counters start at zero: a transfer pass fills them.
            g.add_transfer_pass("zero counts")
                .copy_dst(counts)
                .record(move |cx| {
                    let b = cx.buffer(counts)?;
                    cx.commands()?.fill_buffer(b, 0);
                    Ok(())
                });
            let dispatch = Dispatch::new(&gradient)
                .storage_image("field", field)
                .storage_buffer_read_write("counts", counts)
                .push_constants(&blue.to_le_bytes())
                .groups_for(w, h);
            let groups = dispatch.group_counts();
            g.add_compute_pass("gradient").dispatch(dispatch);
            g.add_pass("show").write_color(out, LoadOp::DontCare).draw(
                Draw::new(&vs, &fs, &fullscreen)
                    .texture("field", field)
                    .sampler("nearest", &nearest),
            );
            g.output(out, Output::Readback);
            g.output(counts, Output::Readback);
            let frame = runner.run(g)?;
            let bytes = frame.buffer_bytes(counts).expect("read back").to_vec();
            let c = |k: usize| u32::from_le_bytes(bytes[k * 4..k * 4 + 4].try_into().unwrap());
            last = Some((frame.rgba8(out)?, [c(0), c(1)], groups, blue));
        }
        let (image, counts, groups, blue) = last.expect("three frames");
        assert_eq!(blue, 0.75);
        Ok((image, counts, groups))
    });
    // ceil(37 / 8) × ceil(21 / 8) workgroups of 64.
    assert_eq!(groups, [5, 3, 1]);
    assert_eq!(counts, [5 * 3 * 64, w * h], "invocations, in bounds");
    for y in 0..h {
        for x in 0..w {
            let p = image.get_pixel(x, y).0;
            assert_eq!(p, [x as u8, y as u8, 191, 255], "pixel ({x}, {y})");
        }
    }
}

/// One invocation per element, workgroup width from a specialization
/// constant (glslc: naga cannot write `local_size_x_id`).
const FILL_CS: &str = "#version 450
layout(local_size_x_id = 0) in;
layout(set = 0, binding = 0) buffer Out { uint values[]; } result;
layout(set = 0, binding = 1) uniform Params { uint count; uint add; } params;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= params.count) { return; }
    result.values[i] = i + params.add + 1000u * gl_WorkGroupSize.x;
}";

#[test]
fn the_workgroup_size_comes_from_the_shader_and_its_specialization() {
    let words = glslc(FILL_CS, "comp");
    let r = lanterna::reflect::reflect_entry(&words, "fill.comp").unwrap();
    let size = r.workgroup_size.expect("a compute shader's workgroup size");
    assert_eq!(size.size, [1, 1, 1], "local_size_x_id's default is 1");
    assert_eq!(size.spec_ids, [Some(0), None, None]);
    let n = 100u32;
    let results = sync(|ctx| {
        let cs = ShaderModule::new(ctx, "fill.comp", &words)?;
        let mut out = Vec::new();
        for width in [None, Some(16u32), Some(64)] {
            let pipeline = match width {
                None => ComputePipeline::new(ctx, "fill", &cs)?,
                Some(x) => ComputePipeline::specialized(
                    ctx,
                    "fill",
                    &cs,
                    &Specialization::new().set(0u32, x),
                )?,
            };
            let params = ctx.upload_buffer(
                "params",
                &[n, 7u32]
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect::<Vec<u8>>(),
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            )?;
            let mut runner = GraphRunner::new(ctx)?;
            let mut g = RenderGraph::new();
            let values = g.buffer("values", n as u64 * 4);
            let dispatch = Dispatch::new(&pipeline)
                .storage_buffer("result", values)
                .external_buffer("params", &params)
                .groups_for(n, 1);
            let groups = dispatch.group_counts();
            g.add_compute_pass("fill").dispatch(dispatch);
            g.output(values, Output::Readback);
            let frame = runner.run(g)?;
            let bytes = frame.buffer_bytes(values).expect("read back");
            let values: Vec<u32> = bytes
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
                .collect();
            out.push((pipeline.workgroup_size(), groups, values));
        }
        Ok(out)
    });
    for ((size, groups, values), (x, g)) in results.iter().zip([(1, 100), (16, 7), (64, 2)]) {
        assert_eq!(*size, [x, 1, 1]);
        assert_eq!(*groups, [g, 1, 1]);
        let expected: Vec<u32> = (0..n).map(|i| i + 7 + 1000 * x).collect();
        assert_eq!(values, &expected, "workgroup width {x}");
    }
}

#[test]
fn a_dispatch_names_what_its_shader_declares_as_its_shader_declares_it() {
    sync(|ctx| {
        let cs = ShaderModule::new(ctx, "gradient.comp", &glslc(GRADIENT_CS, "comp"))?;
        let gradient = ComputePipeline::new(ctx, "gradient", &cs)?;
        let mut runner = GraphRunner::new(ctx)?;
        let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);

        // A name the shader does not declare: the error lists the names.
        let mut g = RenderGraph::new();
        let field = g.image("field", info);
        g.add_compute_pass("gradient")
            .dispatch(Dispatch::new(&gradient).storage_image("feild", field));
        g.output(field, Output::Readback);
        let err = runner.run(g).unwrap_err();
        match err.graph_error() {
            Some(GraphError::UnknownBinding {
                pass,
                name,
                declared,
            }) => {
                assert_eq!((pass.as_str(), name.as_str()), ("gradient", "feild"));
                assert_eq!(declared, &["field".to_string(), "counts".to_string()]);
            }
            other => panic!("{other:?}: {err}"),
        }
        assert!(
            err.to_string().contains("they declare field, counts"),
            "{err}"
        );

        // A storage image bound as a texture.
        let mut g = RenderGraph::new();
        let field = g.image("field", info);
        g.add_compute_pass("gradient")
            .dispatch(Dispatch::new(&gradient).texture("field", field));
        let err = runner.run(g).unwrap_err();
        match err.graph_error() {
            Some(GraphError::BindingKind {
                pass,
                name,
                declared,
                given,
                ..
            }) => {
                assert_eq!((pass.as_str(), name.as_str()), ("gradient", "field"));
                assert_eq!(
                    (declared.as_str(), given.as_str()),
                    ("a storage image", "a texture")
                );
            }
            other => panic!("{other:?}: {err}"),
        }

        // A dispatch on a graphics pass.
        let mut g = RenderGraph::new();
        let field = g.image("field", info);
        g.add_pass("draw")
            .write_color(field, LoadOp::Clear([0.0; 4]))
            .dispatch(Dispatch::new(&gradient).storage_image("field", field));
        g.output(field, Output::Readback);
        let err = runner.run(g).unwrap_err();
        assert!(
            matches!(
                err.graph_error(),
                Some(GraphError::DispatchOutsideCompute { pass }) if pass == "draw"
            ),
            "{err}"
        );
        Ok(())
    });
}
